//! `hysph status`, `verify` and `clean` over a cache root `OUT/` holding `OUT/<scene>/<stage>/`, for every
//! stage of [`STAGES`].

use super::layout;
use super::manifest::Manifest;
use super::stage::{self, Kind, Stage, STAGES};
use crate::scene;
use std::path::{Path, PathBuf};

/// Scene folders under the root (those with a scene.resolved.toml), sorted by name.
fn scene_dirs(root: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root)
        .map_err(|e| anyhow::anyhow!("{}: cannot read the cache folder: {e}", root.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(layout::RESOLVED_SCENE).is_file())
        .collect();
    dirs.sort();
    Ok(dirs)
}

/// The cache key `stage` would have for `scene` now (a per-frame stage's includes its upstream's).
pub fn current_key(stage: &Stage, s: &scene::LoadedScene) -> String {
    match stage.kind {
        Kind::Import => super::import::cache_key(s),
        Kind::Sim => super::sim::cache_key(s),
        Kind::Whitewater => super::whitewater::cache_key(s),
        Kind::PerFrame(f) => {
            let upstream = stage
                .upstream
                .and_then(stage::find)
                .expect("a per-frame stage has an upstream in the table");
            super::frames::cache_key(f, s, &current_key(upstream, s))
        }
    }
}

/// One stage's state, as `status` prints it.
fn stage_state(scene_dir: &Path, stage: &Stage) -> String {
    let dir = scene_dir.join(stage.name);
    let loaded = scene::load(&scene_dir.join(layout::RESOLVED_SCENE), &[]).ok();
    let Some(m) = Manifest::load(&dir) else {
        let unused = loaded.as_ref().is_some_and(|s| match stage.kind {
            Kind::PerFrame(f) => !f.used_by(s),
            Kind::Whitewater => !super::whitewater::used_by(s),
            Kind::Import | Kind::Sim => false,
        });
        return if dir.exists() {
            "damaged (no readable manifest)".into()
        } else if unused {
            "not used by this scene".into()
        } else {
            "missing".into()
        };
    };
    let current = loaded.map(|s| current_key(stage, &s));
    let bad = m.verify(&dir);
    let what = if current.as_deref() != Some(m.key.as_str()) {
        "stale (made from another scene or tool version)".to_string()
    } else if !bad.is_empty() {
        format!(
            "damaged ({} bad files; `hysph verify` names them)",
            bad.len()
        )
    } else if m.complete {
        "cached, valid".to_string()
    } else {
        "partial, valid so far".to_string()
    };
    match stage.kind {
        Kind::Sim => format!(
            "{what}: {}/{} frames, {} checkpoints",
            m.frames.len(),
            m.frames_total,
            m.checkpoints.len()
        ),
        Kind::Import => format!("{what}: {}/{} files", m.frames.len(), m.frames_total),
        Kind::Whitewater => {
            let frames = m.frames.iter().map(|e| e.frame).max().unwrap_or(0);
            format!("{what}: {frames}/{} frames", m.frames_total)
        }
        Kind::PerFrame(_) => {
            let frames: std::collections::BTreeSet<usize> = m
                .frames
                .iter()
                .map(|e| e.frame)
                .filter(|&f| f > 0)
                .collect();
            format!("{what}: {}/{} frames", frames.len(), m.frames_total)
        }
    }
}

pub fn status(root: &Path) -> anyhow::Result<()> {
    let dirs = scene_dirs(root)?;
    if dirs.is_empty() {
        println!("{}: no scene caches", root.display());
    }
    for d in dirs {
        println!("{}", d.file_name().unwrap_or_default().to_string_lossy());
        for stage in &STAGES {
            println!("  {:<10} {}", stage.name, stage_state(&d, stage));
        }
    }
    Ok(())
}

pub fn verify(root: &Path) -> anyhow::Result<()> {
    let mut bad = 0;
    let mut files = 0;
    for d in scene_dirs(root)? {
        for stage in &STAGES {
            let dir = d.join(stage.name);
            if let Some(m) = Manifest::load(&dir) {
                files += m.file_count();
                for b in m.verify(&dir) {
                    println!("BAD {}: {}", b.path.display(), b.problem);
                    bad += 1;
                }
            } else if dir.exists() {
                println!(
                    "BAD {}: no readable {} (not JSON, or its checksum does not match its contents)",
                    dir.display(),
                    super::manifest::FILE
                );
                bad += 1;
            }
        }
    }
    if bad > 0 {
        anyhow::bail!("{bad} bad of {files} cached files under {}", root.display());
    }
    println!("{files} cached files verified under {}", root.display());
    Ok(())
}

pub fn clean(root: &Path, stage: Option<&str>) -> anyhow::Result<()> {
    if let Some(s) = stage {
        anyhow::ensure!(
            stage::find(s).is_some(),
            "unknown stage `{s}`; stages: {}",
            STAGES.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
        );
    }
    for d in scene_dirs(root)? {
        for e in std::fs::read_dir(&d)? {
            let p = e?.path();
            let name = p
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let backup = STAGES.iter().any(|s| layout::is_aside_of(&name, s.name));
            // The sampled mesh boundaries go with the import stage.
            let meshes = name == layout::MESHES && stage == Some(layout::IMPORT);
            if p.is_dir() && (backup || meshes || Some(name.as_str()) == stage) {
                std::fs::remove_dir_all(&p)?;
                println!("removed {}", p.display());
            }
        }
    }
    Ok(())
}
