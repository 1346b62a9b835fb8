//! `hysph status`, `hysph verify`, `hysph clean`: the caches under a cache root.

use crate::pipeline::cache;
use std::path::PathBuf;

/// A cache root.
#[derive(clap::Args)]
pub struct DirArgs {
    /// Cache root folder (the --out of run and of the stages).
    pub dir: PathBuf,
}

/// `hysph clean`'s arguments.
#[derive(clap::Args)]
pub struct CleanArgs {
    /// Cache root folder.
    pub dir: PathBuf,
    /// Also remove this stage's cache: import, sim, surface, vdb or preview.
    #[arg(long)]
    pub stage: Option<String>,
}

/// Per scene and stage: cached and valid, stale, damaged or missing.
pub fn status(a: &DirArgs) -> anyhow::Result<()> {
    cache::status(&a.dir)
}

/// Every cached file re-hashed against its manifest.
pub fn verify(a: &DirArgs) -> anyhow::Result<()> {
    cache::verify(&a.dir)
}

/// The kept-aside previous bakes removed (and the stage's cache, with `--stage`).
pub fn clean(a: &CleanArgs) -> anyhow::Result<()> {
    cache::clean(&a.dir, a.stage.as_deref())
}
