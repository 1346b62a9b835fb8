//! `hysph farm slurm jobs.toml --out DIR`: sbatch scripts for a render farm. One simulation job per scene
//! variant (requeueable: a preempted or killed job resumes from its last checkpoint when it runs again),
//! for a variant with `[whitewater]` one whitewater job (`whitewater_<name>.sbatch`, requeueable and
//! resumable likewise) behind it, one job array per per-frame stage (`surface_<name>.sbatch`,
//! `vdb_<name>.sbatch`: each array task makes a chunk of frames with `--frames A-B`, all tasks sharing one
//! cache folder), and `submit.sh`, which submits them and chains each scene's whitewater job behind its
//! simulation and its arrays behind both with `afterok` dependencies.

use super::batch::Batch;
use super::{layout, stage};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Settings of the generated jobs.
pub struct SlurmOptions {
    pub cpus_per_task: u32,
    pub partition: Option<String>,
    pub time_limit: Option<String>,
    /// Frames each array task of a per-frame stage takes.
    pub frames_per_task: usize,
}

/// A shell word, single-quoted.
fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

/// Writes `sim_<name>.sbatch`, with whitewater `whitewater_<name>.sbatch`, and an array script per used
/// per-frame stage for each variant, and `submit.sh`, into `scripts`; returns the files written.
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
        "#!/bin/bash\n# Written by `hysph farm slurm`: submits every simulation, then chains each scene's whitewater\n\
         # stage and per-frame stages behind it (afterok). Re-running it resubmits; finished stages come from the cache.\nset -euo pipefail\ncd \"$(dirname \"$0\")\"\n",
    );
    let per_task = opt.frames_per_task.max(1);
    for v in &batch.variants {
        let name = &v.scene.name;
        let command = |stage: &str| {
            let mut args = vec![
                quote(&exe.display().to_string()),
                "--log-format json".to_string(),
                stage.to_string(),
                quote(&absolute(&v.file).display().to_string()),
                "--out".to_string(),
                quote(&out.display().to_string()),
            ];
            for s in &v.sets {
                args.push("--set".into());
                args.push(quote(s));
            }
            args.join(" ")
        };
        // #SBATCH lines must come before the first command, so `extra` ones go into the header.
        let header = |job: &mut String, stage: &str, log: &str, extra: &str| -> std::fmt::Result {
            writeln!(job, "#!/bin/bash")?;
            job.push_str(extra);
            writeln!(job, "#SBATCH --job-name=hysph-{stage}-{name}")?;
            // JSON lines on stdout into .log; messages on stderr apart into .err.
            writeln!(job, "#SBATCH --output={}/{log}.log", logs.display())?;
            writeln!(job, "#SBATCH --error={}/{log}.err", logs.display())?;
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
            )
        };
        let mut job = String::new();
        let sim = stage::find(layout::SIM).expect("the table has the simulation");
        header(&mut job, sim.name, &format!("{}_{name}_%j", sim.name), "")?;
        writeln!(job, "exec {}", command(sim.name))?;
        let file = scripts.join(format!("{}_{name}.sbatch", sim.name));
        crate::io::atomic::write_bytes(&file, job.as_bytes())?;
        written.push(file);
        writeln!(
            submit,
            "sim=$(sbatch --parsable {}_{name}.sbatch)",
            sim.name
        )?;
        writeln!(submit, "echo \"{name}: simulation job $sim\"")?;
        // The whitewater stage is sequential: one job behind the simulation, and the arrays behind it too.
        let mut after = "$sim".to_string();
        if super::whitewater::used_by(&v.scene) {
            let ww = stage::find(layout::WHITEWATER).expect("the table has the whitewater stage");
            let mut job = String::new();
            header(&mut job, ww.name, &format!("{}_{name}_%j", ww.name), "")?;
            writeln!(job, "exec {}", command(ww.name))?;
            let file = scripts.join(format!("{}_{name}.sbatch", ww.name));
            crate::io::atomic::write_bytes(&file, job.as_bytes())?;
            written.push(file);
            writeln!(
                submit,
                "ww=$(sbatch --parsable --dependency=afterok:$sim {}_{name}.sbatch)",
                ww.name
            )?;
            writeln!(submit, "echo \"{name}: whitewater job $ww (after $sim)\"")?;
            after.push_str(":$ww");
        }

        // Each per-frame stage as an array: task k takes frames (k−1)·n + 1 ..= min(k·n, total).
        let s = &v.scene.scene.simulation;
        let total = layout::frame_count(s.end_time, s.fps);
        let tasks = total.div_ceil(per_task);
        let used = |f: &&stage::Stage| f.per_frame().is_some_and(|p| p.used_by(&v.scene));
        for f in stage::STAGES.iter().filter(used) {
            let stage = f.name;
            let mut job = String::new();
            let array = format!("#SBATCH --array=1-{tasks}\n");
            header(&mut job, stage, &format!("{stage}_{name}_%A_%a"), &array)?;
            writeln!(
                job,
                "first=$(( (SLURM_ARRAY_TASK_ID - 1) * {per_task} + 1 ))"
            )?;
            writeln!(job, "last=$(( SLURM_ARRAY_TASK_ID * {per_task} ))")?;
            writeln!(job, "if [ \"$last\" -gt {total} ]; then last={total}; fi")?;
            writeln!(job, "exec {} --frames \"$first-$last\"", command(f.name))?;
            let file = scripts.join(format!("{stage}_{name}.sbatch"));
            crate::io::atomic::write_bytes(&file, job.as_bytes())?;
            written.push(file);
            writeln!(
                submit,
                "arr=$(sbatch --parsable --dependency=afterok:{after} {stage}_{name}.sbatch)"
            )?;
            let after = after.replace(':', " and ");
            writeln!(
                submit,
                "echo \"{name}: {stage} array job $arr ({tasks} tasks of {per_task} frames, after {after})\""
            )?;
        }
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
