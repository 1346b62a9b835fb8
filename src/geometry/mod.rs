//! Triangle-mesh geometry for scenes and rigid bodies: OBJ reading ([`obj`]), placement, closure and
//! orientation checks and the parry3d bridge ([`mesh`]), Poisson-disk surface sampling ([`sampling`]) and
//! the generated assets of `assets/meshes/` ([`assets`]). No SPH here: boundary volumes are
//! `sph::boundary`'s, caches the pipeline's.

pub mod assets;
pub mod mesh;
pub mod obj;
pub mod sampling;

pub use mesh::{check_closed, Mesh, NotClosed, Placement};
