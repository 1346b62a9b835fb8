//! The integration tests, one binary with a module per area (docs/architecture.md, "Tests"): they run the
//! `hysph` binary as a user would, read its files with outside readers (tests/helpers/) and drive the
//! library's solvers on small scenes. Shared helpers and scene fixtures are in [`common`].
//! `cargo test --release --test suite golden::` runs one area.

mod common;

mod bad_input;
mod batch;
mod bench;
mod blender;
mod boundary;
mod cli;
mod dam_break;
mod export;
mod faults;
mod golden;
mod guide;
mod hydrostatic;
mod meshes;
mod momentum;
mod ocean;
mod preview;
mod relaxation;
mod resume;
mod rigid;
mod settle;
mod sloshing;
mod slurm;
mod still_water;
mod surface;
mod time_step;
mod turbulence;
mod vdb;
mod waves;
mod whitewater;
