//! File I/O, no physics (DESIGN.md): atomic writes, PLY particle frames, the per-step stats table.

pub mod atomic;
pub mod ply;
pub mod stats;
