//! hysph: an offline SPH pipeline from scene files to render caches.
//!
//! - [`scene`]: TOML scenes, validation, particle sampling.
//! - [`geometry`]: the one triangle mesh type, OBJ meshes, closure checks, Poisson-disk surface sampling, the
//!   generated assets.
//! - [`sph`]: the SPH core — kernel, neighbour search, the HYSPH, DFSPH and WCSPH pressure solvers.
//! - [`io`]: PLY frames, stats.csv, atomic writes.
//! - [`pipeline`]: the stages (import, sim, surface, vdb, preview), caches, batches and farm scripts.
//! - [`surface`]: surface reconstruction by marching cubes.
//! - [`preview`]: particle renders, contact sheets and plots to PNG.
//! - [`bench`]: `hysph bench`.
//! - [`peer`]: the same scene in a peer simulator (SPlisHSPlasH), for `hysph bench --peer`.

pub mod bench;
pub mod compare;
pub mod geometry;
pub mod io;
pub mod peer;
pub mod pipeline;
pub mod preview;
pub mod rigid;
pub mod scene;
pub mod sph;
pub mod surface;
