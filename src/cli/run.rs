//! `hysph run`: every stage of the pipeline for a scene, each reusing what the cache holds.

use super::{print_warnings, CacheArgs};
use crate::pipeline::progress::LogFormat;

/// Runs import, sim, surface, vdb and preview in order into `OUT/<scene name>/`.
pub fn run(a: &CacheArgs, log: LogFormat) -> anyhow::Result<()> {
    let loaded = a.load()?;
    print_warnings(&loaded);
    crate::pipeline::run::all(&loaded, &a.out, log)
}
