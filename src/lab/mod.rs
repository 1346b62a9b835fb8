//! Measurements about the product, not part of it: `hysph bench` ([`solvers`], [`surface`], [`sampling`],
//! [`ocean`], [`waves_bench`] with the sloshing measure of [`sloshing`]), `hysph compare` ([`compare`]), `hysph waves` ([`waves`]), the peer simulator the solver
//! bench compares against ([`peer`]), and the
//! Markdown they write ([`report`]: docs/benchmarks.md, docs/turbulence.md).

pub mod compare;
pub mod ocean;
pub mod peer;
pub mod report;
pub mod sampling;
pub mod sloshing;
pub mod solvers;
pub mod surface;
pub mod waves;
pub mod waves_bench;
pub mod whitewater;
