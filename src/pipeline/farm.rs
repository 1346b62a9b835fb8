//! `hysph farm slurm jobs.toml --out DIR`: sbatch scripts for a render farm. One simulation job per scene
//! variant (requeueable: a preempted or killed job resumes from its last checkpoint when it runs again),
//! and `submit.sh`, which submits them and chains each scene's per-frame stages behind its simulation with
//! `afterok` dependencies as job arrays (the tool has no per-frame stage yet, so the chain ends at the
//! simulation; reconstruct and export join it when they exist).

use super::batch::Batch;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Settings of the generated jobs.
pub struct SlurmOptions {
    pub cpus_per_task: u32,
    pub partition: Option<String>,
    pub time_limit: Option<String>,
}

/// A shell word, single-quoted.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Writes `sim_<name>.sbatch` per variant and `submit.sh` into `scripts`; returns the files written.
pub fn write_slurm(
    batch: &Batch,
    exe: &Path,
    scripts: &Path,
    opt: &SlurmOptions,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(scripts.join("logs"))?;
    let out = absolute(&batch.out);
    let logs = absolute(&scripts.join("logs"));
    let mut written = Vec::new();
    let mut submit = String::from(
        "#!/bin/bash\n# Written by `hysph farm slurm`: submits every simulation, then chains each scene's per-frame\n\
         # stages behind it (afterok). Re-running it resubmits; finished stages come from the cache.\nset -euo pipefail\ncd \"$(dirname \"$0\")\"\n",
    );
    for v in &batch.variants {
        let name = &v.scene.name;
        let mut args = vec![
            quote(&exe.display().to_string()),
            "--log-format json".to_string(),
            "simulate".to_string(),
            quote(&absolute(&v.file).display().to_string()),
            "--out".to_string(),
            quote(&out.display().to_string()),
        ];
        for s in &v.sets {
            args.push("--set".into());
            args.push(quote(s));
        }
        let mut job = String::new();
        writeln!(job, "#!/bin/bash")?;
        writeln!(job, "#SBATCH --job-name=hysph-sim-{name}")?;
        writeln!(job, "#SBATCH --output={}/sim_{name}_%j.log", logs.display())?;
        writeln!(job, "#SBATCH --cpus-per-task={}", opt.cpus_per_task)?;
        writeln!(job, "#SBATCH --requeue")?;
        if let Some(p) = &opt.partition {
            writeln!(job, "#SBATCH --partition={p}")?;
        }
        if let Some(t) = &opt.time_limit {
            writeln!(job, "#SBATCH --time={t}")?;
        }
        writeln!(job, "set -euo pipefail")?;
        writeln!(
            job,
            "export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-1}}\""
        )?;
        writeln!(job, "exec {}", args.join(" "))?;
        let file = scripts.join(format!("sim_{name}.sbatch"));
        crate::io::atomic::write_bytes(&file, job.as_bytes())?;
        written.push(file);
        writeln!(submit, "sim=$(sbatch --parsable sim_{name}.sbatch)")?;
        writeln!(submit, "echo \"{name}: simulation job $sim\"")?;
    }
    let file = scripts.join("submit.sh");
    crate::io::atomic::write_bytes(&file, submit.as_bytes())?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o755))?;
    }
    written.push(file);
    Ok(written)
}
