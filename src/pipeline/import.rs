//! The import stage: `OUT/<scene>/import/fluid.bin` and `boundary.bin`, the scene's particles at t = 0, with
//! a manifest. Its key covers only what sampling reads (radius, kernel support, container, fluid blocks,
//! obstacles, mesh boundaries by their files' hashes, rigid bodies) and the tool version, so changing, say, the end time or the solver does not re-import; the
//! simulation stage's key includes this key. Mesh boundaries are sampled here; their samples are also kept
//! in `OUT/<scene>/meshes/`, keyed by the mesh file's hash and the sampling parameters, so a changed scene
//! with the same meshes does not resample them.

use super::layout::{self, IMPORT_FILES as FILES};
use super::manifest::{FileEntry, Manifest};
use crate::io::particles;
use crate::scene::{LoadedScene, Prepared};
use anyhow::Context;
use std::io::IsTerminal;
use std::path::Path;

/// Kept for the CLI until it moves to `src/cli` (the name is [`layout::IMPORT`]).
pub use super::layout::IMPORT as STAGE;

/// BLAKE3 of the tool version and the fields sampling depends on.
pub fn cache_key(scene: &LoadedScene) -> String {
    let s = &scene.keyed_scene();
    #[derive(serde::Serialize)]
    struct Sampling<'a> {
        particle_radius: f64,
        support_factor: f64,
        wall_spacing: f64,
        container: &'a crate::scene::BoxSpec,
        fluid: &'a [crate::scene::FluidBlock],
        obstacle: &'a [crate::scene::BoxSpec],
        #[serde(skip_serializing_if = "<[_]>::is_empty")]
        boundaries: &'a [crate::scene::MeshBoundary],
        /// Fluid particles inside or next to a body are left out, so the bodies shape the fluid too.
        #[serde(skip_serializing_if = "<[_]>::is_empty")]
        rigid_bodies: &'a [crate::scene::schema::RigidBodySpec],
        /// Paddles keep water out of their boxes; beaches add boundary particles.
        #[serde(skip_serializing_if = "<[_]>::is_empty")]
        wave_maker: &'a [crate::scene::schema::WaveMakerSpec],
        #[serde(skip_serializing_if = "<[_]>::is_empty")]
        beach: &'a [crate::scene::schema::BeachSpec],
        #[serde(skip_serializing_if = "<[_]>::is_empty")]
        hemisphere: &'a [crate::scene::schema::HemisphereSpec],
        /// A settled start is the solver's own resting state: every solver setting but the output's timing
        /// and HYSPH's projection (the settle takes its own).
        #[serde(skip_serializing_if = "Option::is_none")]
        settle: Option<Settled<'a>>,
    }
    #[derive(serde::Serialize)]
    struct Settled<'a> {
        settle: &'a crate::scene::SettleSettings,
        simulation: crate::scene::SimulationSettings,
    }
    let sampling = Sampling {
        particle_radius: s.simulation.particle_radius,
        support_factor: s.simulation.support_factor,
        wall_spacing: s.simulation.wall_spacing,
        container: &s.container,
        fluid: &s.fluid,
        obstacle: &s.obstacle,
        boundaries: &s.boundaries,
        rigid_bodies: &s.rigid_bodies,
        wave_maker: &s.wave_maker,
        beach: &s.beach,
        hemisphere: &s.hemisphere,
        settle: scene.settles().then(|| Settled {
            settle: &s.settle,
            simulation: crate::scene::SimulationSettings {
                end_time: 0.0,
                fps: 0.0,
                checkpoint_every: 0,
                hysph_projection: crate::scene::settle::SETTLE_PROJECTION,
                ..s.simulation.clone()
            },
        }),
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

/// Writes `OUT/<scene>/scene.resolved.toml`: the scene with every default filled in, beside the stages.
pub fn write_resolved_scene(scene: &LoadedScene, out: &Path) -> anyhow::Result<()> {
    let resolved = layout::scene_dir(out, &scene.name).join(layout::RESOLVED_SCENE);
    crate::io::atomic::write_bytes(&resolved, scene.resolved_toml()?.as_bytes())
        .with_context(|| format!("cannot write {}", resolved.display()))
}

/// The import stage's output for `scene` under `out`, made or taken from the cache (after verifying it).
pub fn ensure(scene: &LoadedScene, out: &Path) -> anyhow::Result<Imported> {
    let root = layout::scene_dir(out, &scene.name);
    let dir = root.join(STAGE);
    let fluid = dir.join(layout::FLUID_PARTICLES);
    let boundary = dir.join(layout::BOUNDARY_PARTICLES);
    let key = cache_key(scene);
    if let Some(m) = Manifest::load(&dir) {
        if m.key == key && m.complete && m.verify(&dir).is_empty() {
            if let Ok(particles) = particles::read(&fluid, &boundary).map(Prepared::from) {
                return Ok(Imported {
                    key,
                    particles,
                    cached: true,
                });
            }
        }
        layout::set_aside(&dir, &m.key)?;
    } else {
        layout::clear_unreadable(&dir)?;
    }
    let (prepared, reports) = scene.prepare_in(Some(&root.join(layout::MESHES)))?;
    for r in &reports {
        let file = r.file.file_name().unwrap_or_default().to_string_lossy();
        let how = match (r.fluid, r.cached) {
            (true, _) => "fluid particles inside".to_string(),
            (false, true) => format!("boundary particles, from the cache ({:.2} s)", r.seconds),
            (false, false) => format!("boundary particles, sampled in {:.2} s", r.seconds),
        };
        eprintln!("[{STAGE}] {} ({file}): {} {how}", r.key, r.particles);
        if r.degenerate > 0 {
            eprintln!(
                "[{STAGE}] warning: {}: {}.mesh: {}: {} degenerate triangles (zero area) skipped",
                scene.file.display(),
                r.key,
                r.file.display(),
                r.degenerate
            );
        }
    }
    let prepared = match scene.settles() {
        true => settle(scene, prepared, &root.join(layout::MESHES))?,
        false => prepared,
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    particles::write(&fluid, &boundary, prepared.files())
        .with_context(|| format!("cannot write the particles in {}", dir.display()))?;
    let files = FILES
        .iter()
        .enumerate()
        .map(|(i, f)| FileEntry::of(&dir, i + 1, f))
        .collect::<std::io::Result<Vec<_>>>()?;
    let manifest = Manifest {
        complete: true,
        frames: files,
        ..Manifest::new(STAGE, &key, FILES.len())
    };
    manifest.save(&dir)?;
    Ok(Imported {
        key,
        particles: prepared,
        cached: false,
    })
}

/// The settled start ([`LoadedScene::settle`]) with a progress bar over its time limit on a terminal, and
/// its figures on stderr.
fn settle(scene: &LoadedScene, prepared: Prepared, meshes: &Path) -> anyhow::Result<Prepared> {
    let limit = scene.scene.settle.time_limit;
    let bar = match std::io::stderr().is_terminal() {
        true => indicatif::ProgressBar::new((1e3 * limit).round() as u64),
        false => indicatif::ProgressBar::hidden(),
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template("[settle] {bar:30} {msg}")
            .expect("a valid template"),
    );
    let wall = std::time::Instant::now();
    let result = scene.settle(prepared, Some(meshes), &mut |p| {
        bar.set_position((1e3 * p.time).round() as u64);
        if let Some(sink) = p.sink_speed {
            bar.set_message(format!(
                "t = {:.3} s, sinking {:.3} mm/s",
                p.time,
                1e3 * sink
            ));
        }
    });
    bar.finish_and_clear();
    let (settled, r) = result?;
    eprintln!(
        "[{STAGE}] settled in {:.3} s simulated ({} steps, {:.1} s wall): the water sinks {:.4} mm/s, \
         a step from rest moves it at most {:.2} cm/s; {:.4} J given up; {} temporary wall particles",
        r.time,
        r.steps,
        wall.elapsed().as_secs_f64(),
        1e3 * r.sink_speed,
        1e2 * r.residual_speed,
        r.energy_released,
        r.holding_particles
    );
    Ok(settled)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(extra: &str, sets: &[String]) -> String {
        let toml = format!(
            "[container]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]\n[[fluid]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.5, 0.5, 0.5]\n{extra}"
        );
        let s = crate::scene::parse(&toml, "t.toml", Path::new("t.toml"), sets).unwrap();
        cache_key(&s)
    }

    /// The key follows what the particles depend on: a rigid body (it clears fluid around it), not the solver.
    #[test]
    fn key_follows_sampling_inputs() {
        let plain = key("", &[]);
        // A settled start is the solver's: the solver is in the key only when the scene settles.
        assert_ne!(plain, key("", &["simulation.solver=dfsph".into()]));
        let unsettled = key("", &["settle.enabled=false".into()]);
        assert_eq!(
            unsettled,
            key(
                "",
                &[
                    "settle.enabled=false".into(),
                    "simulation.solver=dfsph".into()
                ]
            )
        );
        assert_eq!(plain, key("", &["simulation.end_time=7".into()]));
        let body = "[[rigid_bodies]]\nbox = { min = [0.6, 0.1, 0.1], max = [0.8, 0.3, 0.3] }\ndensity = 500.0\n";
        assert_ne!(plain, key(body, &[]));
    }
}
