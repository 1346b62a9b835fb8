//! The import stage: `OUT/<scene>/import/fluid.bin` and `boundary.bin`, the scene's particles at t = 0, with
//! a manifest. Its key covers only what sampling reads (radius, kernel support, container, fluid blocks,
//! obstacles) and the tool version, so changing, say, the end time or the solver does not re-import; the
//! simulation stage's key includes this key. (Mesh sampling, which is slow, lands here with the mesh issue.)

use super::manifest::{FileEntry, Manifest};
use crate::io::particles;
use crate::scene::{LoadedScene, Prepared};
use anyhow::Context;
use std::path::Path;

pub const STAGE: &str = "import";
const FILES: [&str; 2] = ["fluid.bin", "boundary.bin"];

/// BLAKE3 of the tool version and the fields sampling depends on.
pub fn cache_key(scene: &LoadedScene) -> String {
    let s = &scene.scene;
    #[derive(serde::Serialize)]
    struct Sampling<'a> {
        particle_radius: f64,
        support_factor: f64,
        container: &'a crate::scene::BoxSpec,
        fluid: &'a [crate::scene::FluidBlock],
        obstacle: &'a [crate::scene::BoxSpec],
    }
    let sampling = Sampling {
        particle_radius: s.simulation.particle_radius,
        support_factor: s.simulation.support_factor,
        container: &s.container,
        fluid: &s.fluid,
        obstacle: &s.obstacle,
    };
    let text = format!(
        "hysph {} stage {STAGE}\n{}",
        env!("CARGO_PKG_VERSION"),
        toml::to_string(&sampling).expect("serialises")
    );
    blake3::hash(text.as_bytes()).to_hex().to_string()
}

/// What the stage gives the next one.
pub struct Imported {
    pub key: String,
    pub particles: Prepared,
    /// Whether the files came from the cache.
    pub cached: bool,
}

/// The import stage's output for `scene` under `out`, made or taken from the cache (after verifying it).
pub fn ensure(scene: &LoadedScene, out: &Path) -> anyhow::Result<Imported> {
    let dir = out.join(&scene.name).join(STAGE);
    let key = cache_key(scene);
    if let Some(m) = Manifest::load(&dir) {
        if m.key == key && m.complete && m.verify(&dir).is_empty() {
            if let Ok(particles) = particles::read(&dir) {
                return Ok(Imported {
                    key,
                    particles,
                    cached: true,
                });
            }
        }
        super::simulate::set_aside(&dir, &m.key)?;
    } else if dir.exists() {
        std::fs::remove_dir_all(&dir)?;
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let prepared = scene.prepare();
    particles::write(&dir, &prepared)
        .with_context(|| format!("cannot write the particles in {}", dir.display()))?;
    let files = FILES
        .iter()
        .enumerate()
        .map(|(i, f)| FileEntry::of(&dir, i + 1, f))
        .collect::<std::io::Result<Vec<_>>>()?;
    let manifest = Manifest {
        stage: STAGE.into(),
        key: key.clone(),
        tool_version: env!("CARGO_PKG_VERSION").into(),
        frames_total: FILES.len(),
        complete: true,
        frames: files,
        checkpoints: Vec::new(),
        bodies: Vec::new(),
    };
    manifest.save(&dir)?;
    Ok(Imported {
        key,
        particles: prepared,
        cached: false,
    })
}
