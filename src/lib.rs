//! hysph: an offline SPH pipeline from scene files to render caches.
//!
//! - [`sph`]: the SPH core — kernel, neighbour search, the HYSPH, DFSPH and WCSPH pressure solvers.
//! - [`rigid`]: rigid bodies (rapier) coupled two-way with the water.
//! - [`geometry`]: the one triangle mesh type, OBJ meshes, closure checks, Poisson-disk surface sampling, the generated assets.
//! - [`scene`]: TOML scenes, validation, particle sampling.
//! - [`io`]: PLY frames, stats.csv, checkpoints, VDB volumes, atomic writes.
//! - [`pipeline`]: the stages (import, sim, surface, vdb, preview), caches, batches and farm scripts.
//! - [`surface`]: surface reconstruction by marching cubes.
//! - [`whitewater`]: spray, foam and bubbles from the cached fluid (Ihmsen et al. 2012).
//! - [`ocean`]: the spectral ocean — wave spectra, Tessendorf's FFT tile, linear wave kinematics.
//! - [`preview`]: particle renders, contact sheets and plots to PNG.
//! - [`cli`]: the `hysph` subcommands' arguments and what each runs.
//! - [`lab`]: measurements about the product — `hysph bench`, `hysph compare` and the peer simulator.

pub mod cli;
pub mod geometry;
pub mod io;
pub mod lab;
pub mod ocean;
pub mod pipeline;
pub mod preview;
pub mod rigid;
pub mod scene;
pub mod sph;
pub mod surface;
pub mod whitewater;
