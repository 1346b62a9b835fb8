//! `hysph status`, `verify` and `clean` over a cache root `OUT/` holding `OUT/<scene>/<stage>/`.

use super::manifest::Manifest;
use super::simulate;
use crate::scene;
use std::path::{Path, PathBuf};

/// Scene folders under the root (those with a scene.resolved.toml), sorted by name.
fn scene_dirs(root: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root)
        .map_err(|e| anyhow::anyhow!("{}: cannot read the cache folder: {e}", root.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("scene.resolved.toml").is_file())
        .collect();
    dirs.sort();
    Ok(dirs)
}

/// The stages the tool has, in pipeline order.
pub const STAGES: [&str; 5] = [
    super::import::STAGE,
    simulate::STAGE,
    super::reconstruct::STAGE,
    super::export::STAGE,
    super::preview::STAGE,
];

/// The per-frame stages, in the order `hysph run` runs them (each reads only the simulation).
pub fn frame_stages() -> [&'static dyn super::frames::FrameStage; 3] {
    [
        &super::reconstruct::Surface,
        &super::export::Export,
        &super::preview::Preview,
    ]
}

/// The cache key `stage` would have for `scene` now.
pub fn current_key(stage: &str, s: &scene::LoadedScene) -> String {
    match stage {
        simulate::STAGE => simulate::cache_key(s),
        super::import::STAGE => super::import::cache_key(s),
        _ => match frame_stages().into_iter().find(|f| f.name() == stage) {
            Some(f) => super::frames::cache_key(f, s, &simulate::cache_key(s)),
            None => String::new(),
        },
    }
}

/// One stage's state, as `status` prints it.
fn stage_state(scene_dir: &Path, stage: &str) -> String {
    let dir = scene_dir.join(stage);
    let Some(m) = Manifest::load(&dir) else {
        return if dir.exists() {
            "damaged (no readable manifest)".into()
        } else {
            "missing".into()
        };
    };
    let current = scene::load(&scene_dir.join("scene.resolved.toml"), &[])
        .map(|s| current_key(stage, &s))
        .ok();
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
    if stage == simulate::STAGE {
        format!(
            "{what}: {}/{} frames, {} checkpoints",
            m.frames.len(),
            m.frames_total,
            m.checkpoints.len()
        )
    } else if stage == super::import::STAGE {
        format!("{what}: {}/{} files", m.frames.len(), m.frames_total)
    } else {
        let frames: std::collections::BTreeSet<usize> = m
            .frames
            .iter()
            .map(|e| e.frame)
            .filter(|&f| f > 0)
            .collect();
        format!("{what}: {}/{} frames", frames.len(), m.frames_total)
    }
}

pub fn status(root: &Path) -> anyhow::Result<()> {
    let dirs = scene_dirs(root)?;
    if dirs.is_empty() {
        println!("{}: no scene caches", root.display());
    }
    for d in dirs {
        println!("{}", d.file_name().unwrap_or_default().to_string_lossy());
        for stage in STAGES {
            println!("  {stage:<10} {}", stage_state(&d, stage));
        }
    }
    Ok(())
}

pub fn verify(root: &Path) -> anyhow::Result<()> {
    let mut bad = 0;
    let mut files = 0;
    for d in scene_dirs(root)? {
        for stage in STAGES {
            let dir = d.join(stage);
            if let Some(m) = Manifest::load(&dir) {
                files += m.frames.len() + m.checkpoints.len() + m.bodies.len();
                for b in m.verify(&dir) {
                    println!("BAD {}: {}", b.path.display(), b.problem);
                    bad += 1;
                }
            } else if dir.exists() {
                println!(
                    "BAD {}: no readable {}",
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
            STAGES.contains(&s),
            "unknown stage `{s}`; stages: {}",
            STAGES.join(", ")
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
            let backup = STAGES.iter().any(|s| name.starts_with(&format!("{s}@")));
            // The sampled mesh boundaries go with the import stage.
            let meshes = name == super::import::MESHES && stage == Some(super::import::STAGE);
            if p.is_dir() && (backup || meshes || Some(name.as_str()) == stage) {
                std::fs::remove_dir_all(&p)?;
                println!("removed {}", p.display());
            }
        }
    }
    Ok(())
}
