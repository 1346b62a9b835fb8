//! Pipeline stages. Each stage is a function of the resolved scene and the upstream stage's output that
//! writes its own cache folder with a manifest (DESIGN.md). So far: the simulation stage, and the cache
//! commands status, verify and clean.

pub mod batch;
pub mod cache;
pub mod farm;
pub mod manifest;
pub mod progress;
pub mod simulate;
