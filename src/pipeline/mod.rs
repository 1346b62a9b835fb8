//! The pipeline: stages, each a function of the resolved scene and its upstream stage's output that writes
//! its own cache folder `OUT/<scene>/<stage>/` with a manifest (`docs/architecture.md`). The stages, in the
//! order of [`stage::STAGES`]: [`import`] (particles at t = 0), [`sim`] (frames, stats, checkpoints;
//! resumable), and the per-frame stages ([`frames`]) [`surface`] (meshes), [`vdb`] (OpenVDB volumes),
//! [`preview`] (pictures) and [`ocean`] (the far-field sea, for scenes with an `[ocean]`). [`layout`]
//! names every folder and file; [`lock`] keeps one writer per stage. `hysph run` runs them in order, each first
//! making sure its upstream is valid; [`cache`] is `status`, `verify` and `clean`; [`batch`] runs many scenes
//! locally and [`farm`] writes Slurm scripts for them; [`progress`] reports frames to people and farms.

pub mod batch;
pub mod cache;
pub mod farm;
pub mod frames;
pub mod import;
pub mod layout;
pub mod lock;
pub mod manifest;
pub mod ocean;
pub mod preview;
pub mod progress;
pub mod run;
pub mod sim;
pub mod stage;
pub mod surface;
pub mod vdb;
pub mod whitewater;
