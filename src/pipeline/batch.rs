//! `hysph batch jobs.toml`: many scenes and parameter variants run one after another, each into its own
//! cache folder, so a sweep (e.g. two solvers × two viscosities) is one command and re-running it only
//! re-makes what changed. `hysph farm slurm` turns the same file into sbatch scripts.
//!
//! ```toml
//! out = "out"                                  # cache root (default: "out", or --out)
//! [[job]]
//! scene = "assets/scenes/dam_break_12k.toml"   # relative to this file
//! set = ["simulation.end_time=1.0"]            # overrides for every variant of the job
//! [job.vary]                                   # every combination becomes a variant
//! "simulation.solver" = ["hysph", "dfsph"]
//! "simulation.viscosity" = [0.0, 0.01]
//! ```
//! A variant's cache folder is the scene name followed by `-key_value` for each varied key (the last part
//! of the key), e.g. `dam_break_12k-solver_hysph-viscosity_0.01`.

use crate::scene::{self, LoadedScene};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JobsFile {
    out: Option<PathBuf>,
    job: Vec<JobSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JobSpec {
    scene: PathBuf,
    #[serde(default)]
    set: Vec<String>,
    #[serde(default)]
    vary: BTreeMap<String, Vec<toml::Value>>,
}

/// One run of a batch: a scene with its overrides, validated.
pub struct Variant {
    pub scene: LoadedScene,
    /// The scene file and the `--set` arguments that make this variant (for farm scripts).
    pub file: PathBuf,
    pub sets: Vec<String>,
}

/// A batch: where it writes and what it runs.
pub struct Batch {
    pub out: PathBuf,
    pub variants: Vec<Variant>,
}

/// A TOML value as a `--set` value and as a folder-name part.
fn literal(v: &toml::Value) -> (String, String) {
    match v {
        toml::Value::String(s) => (format!("{s:?}"), s.clone()),
        other => (other.to_string(), other.to_string()),
    }
}

fn label(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Reads and expands a jobs file; every variant's scene is loaded and validated before anything runs.
pub fn load(path: &Path, out: Option<&Path>) -> anyhow::Result<Batch> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("{name}: cannot read the jobs file: {e}"))?;
    let jobs: JobsFile = toml::from_str(&text).map_err(|e| {
        let at = e.span().map(|s| {
            let before = &text[..s.start];
            format!(
                ":{}:{}",
                before.matches('\n').count() + 1,
                s.start - before.rfind('\n').map_or(0, |p| p + 1) + 1
            )
        });
        anyhow::anyhow!("{name}{}: {}", at.unwrap_or_default(), e.message())
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut variants = Vec::new();
    for (j, job) in jobs.job.iter().enumerate() {
        let file = base.join(&job.scene);
        // The cartesian product of the varied keys, in key order.
        let mut combos: Vec<Vec<(String, toml::Value)>> = vec![vec![]];
        for (key, values) in &job.vary {
            anyhow::ensure!(
                !values.is_empty(),
                "{name}: job[{j}].vary.\"{key}\" has no values"
            );
            combos = combos
                .into_iter()
                .flat_map(|c| {
                    values
                        .iter()
                        .map(move |v| [c.clone(), vec![(key.clone(), v.clone())]].concat())
                })
                .collect();
        }
        for combo in combos {
            let mut sets = job.set.clone();
            let mut suffix = String::new();
            for (key, value) in &combo {
                let (lit, part) = literal(value);
                sets.push(format!("{key}={lit}"));
                suffix.push_str(&format!(
                    "-{}_{}",
                    label(key.rsplit('.').next().unwrap_or(key)),
                    label(&part)
                ));
            }
            let plain =
                scene::load(&file, &sets).map_err(|e| anyhow::anyhow!("{name}: job[{j}]: {e}"))?;
            if !suffix.is_empty() {
                sets.push(format!("name={:?}", format!("{}{suffix}", plain.name)));
            }
            let scene =
                scene::load(&file, &sets).map_err(|e| anyhow::anyhow!("{name}: job[{j}]: {e}"))?;
            // Its meshes too, so a bad one stops the batch before any variant runs.
            scene
                .check_meshes()
                .map_err(|e| anyhow::anyhow!("{name}: job[{j}]: {e}"))?;
            variants.push(Variant {
                scene,
                file: file.clone(),
                sets,
            });
        }
    }
    let mut names: Vec<&str> = variants.iter().map(|v| v.scene.name.as_str()).collect();
    names.sort();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        anyhow::bail!(
            "{name}: two variants write the same cache folder `{}`; vary something or set a name",
            w[0]
        );
    }
    let out = out
        .map(Path::to_path_buf)
        .or(jobs.out.map(|o| base.join(o)))
        .unwrap_or_else(|| PathBuf::from("out"));
    Ok(Batch { out, variants })
}
