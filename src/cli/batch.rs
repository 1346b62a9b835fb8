//! `hysph batch`: every scene and parameter variant of a jobs file (docs/pipeline.md), each into its own
//! cache folder.

use crate::pipeline::progress::LogFormat;
use std::path::PathBuf;

/// `hysph batch`'s arguments.
#[derive(clap::Args)]
pub struct BatchArgs {
    /// Jobs file (TOML).
    pub jobs: PathBuf,
    /// Cache root (default: the jobs file's `out`, else "out").
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Loads the jobs file and runs every variant through every stage.
pub fn run(a: &BatchArgs, log: LogFormat) -> anyhow::Result<()> {
    let batch = crate::pipeline::batch::load(&a.jobs, a.out.as_deref())?;
    crate::pipeline::run::batch(&batch, log)
}
