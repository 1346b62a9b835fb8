//! File I/O, no physics (docs/architecture.md, "Layers"): atomic writes, PLY particle frames, the per-step
//! stats table, checkpoints, whitewater frames, the import stage's particle files and cached mesh samples, VDB volumes (through
//! `openvdb-sys`), OpenEXR displacement maps (through `exr`).

pub mod atomic;
pub mod checkpoint;
pub mod diffuse;
pub mod exr;
pub mod mesh;
pub mod particles;
pub mod ply;
pub mod ply_mesh;
pub mod samples;
pub mod stats;
pub mod vdb;
