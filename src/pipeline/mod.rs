//! Pipeline stages. Each stage is a function of the resolved scene and the upstream stage's output that
//! writes its own cache folder with a manifest (DESIGN.md). So far: import and simulate (`hysph run` runs
//! them in order; each stage first makes sure its upstream is valid), the cache commands status, verify and
//! clean, local batches and Slurm scripts.

pub mod batch;
pub mod cache;
pub mod export;
pub mod farm;
pub mod frames;
pub mod import;
pub mod manifest;
pub mod preview;
pub mod progress;
pub mod reconstruct;
pub mod run;
pub mod simulate;
