//! File I/O, no physics (docs/architecture.md, "Layers"): atomic writes, PLY particle frames, the per-step
//! stats table, checkpoints, whitewater frames, the import stage's particle files and cached mesh samples, VDB volumes (through
//! `openvdb-sys`).

pub mod atomic;
pub mod checkpoint;
pub mod diffuse;
pub mod mesh;
pub mod particles;
pub mod ply;
pub mod ply_mesh;
pub mod samples;
pub mod stats;
pub mod vdb;
