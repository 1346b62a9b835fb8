//! `hysph farm`: render-farm scripts for a jobs file.

use crate::pipeline::{batch, farm};
use std::path::PathBuf;

/// The farms scripts can be written for.
#[derive(clap::Subcommand)]
pub enum Farm {
    /// sbatch scripts: one requeueable simulation job per variant, and submit.sh chaining the stages.
    Slurm(SlurmArgs),
}

/// `hysph farm slurm`'s arguments.
#[derive(clap::Args)]
pub struct SlurmArgs {
    /// Jobs file (TOML), as for `hysph batch`.
    pub jobs: PathBuf,
    /// Cache root the jobs write to (default: the jobs file's `out`, else "out").
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Where the scripts go (default: OUT/slurm).
    #[arg(long)]
    pub scripts: Option<PathBuf>,
    #[arg(long, default_value_t = 2)]
    pub cpus_per_task: u32,
    #[arg(long)]
    pub partition: Option<String>,
    /// Slurm time limit, e.g. 12:00:00.
    #[arg(long)]
    pub time: Option<String>,
    /// Frames per array task of the per-frame stages (surface, vdb, preview).
    #[arg(long, default_value_t = 10)]
    pub frames_per_task: usize,
}

/// Writes the scripts, naming each file written.
pub fn run(farm: Farm) -> anyhow::Result<()> {
    let Farm::Slurm(a) = farm;
    let batch = batch::load(&a.jobs, a.out.as_deref())?;
    let scripts = a.scripts.unwrap_or_else(|| batch.out.join("slurm"));
    let exe = std::env::current_exe()?;
    let opt = farm::SlurmOptions {
        cpus_per_task: a.cpus_per_task,
        partition: a.partition,
        time_limit: a.time,
        frames_per_task: a.frames_per_task,
    };
    for f in farm::write_slurm(&batch, &exe, &scripts, &opt)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}
