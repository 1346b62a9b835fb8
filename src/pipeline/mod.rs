//! Pipeline stages. Each stage is a function of the resolved scene and the upstream stage's output that
//! writes its own cache folder (DESIGN.md). So far: the simulation stage.

pub mod simulate;
