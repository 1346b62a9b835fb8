//! File I/O, no physics (DESIGN.md): atomic writes, PLY particle frames, the per-step stats table,
//! checkpoints.

pub mod atomic;
pub mod checkpoint;
pub mod ply;
pub mod stats;
