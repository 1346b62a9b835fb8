//! Triangle-mesh geometry, below the crate's other modules (it writes no files): the one triangle mesh type
//! ([`mesh::Mesh`]: placement, area, volume, closure and orientation checks, the parry3d bridge, vertex
//! normals and Taubin smoothing), OBJ reading ([`obj`]), Poisson-disk surface sampling ([`sampling`]) and the
//! generated assets of `assets/meshes/` ([`assets`]). Used by the scene (boundaries, fluid meshes, rigid
//! bodies), the surface reconstruction (marching-cubes output) and the mesh exports (`io::mesh`). No SPH
//! here: boundary volumes are `sph::boundary`'s, caches the pipeline's.

pub mod assets;
pub mod mesh;
pub mod obj;
pub mod sampling;

pub use mesh::{check_closed, Mesh, NotClosed, Placement};
