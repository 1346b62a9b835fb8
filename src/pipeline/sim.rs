//! The simulation stage: `OUT/<scene>/scene.resolved.toml`, then `OUT/<scene>/sim/frame_0001.ply …` (frame F
//! at t = (F − 1)/fps), `stats.csv` (per step), `frames.csv` (energies and vorticity per frame), full-state checkpoints in `sim/checkpoints/` and `sim/manifest.json`.
//!
//! The stage is resumable: its cache key is the BLAKE3 of the resolved scene (less the checkpoint interval)
//! and the tool version. A run finds the manifest of an earlier run with the same key, keeps the frames that
//! still hash right up to the last good checkpoint before the first bad or missing frame, restores that
//! checkpoint and goes on, so a killed or corrupted bake ends byte-identical to an uninterrupted one. A
//! different key moves the old folder aside as `sim@<first 8 hex of its key>/` (`hysph clean` removes it).
//! File names come from [`super::layout`].

use super::layout::{self, bodies_name, checkpoint_name, frame_count, frame_name, BodiesFrame};
use super::manifest::{FileEntry, Manifest};
use crate::io::{atomic, checkpoint, ply, stats};
use crate::scene::LoadedScene;
use crate::sph::forces::TurbulenceKind;
use crate::sph::{diagnostics, SimError, Simulation, StepStats};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::time::Instant;

const STAGE: &str = layout::SIM;

/// Progress of one finished frame, for the caller to print.
pub struct FrameProgress<'a> {
    pub frame: usize,
    pub frames: usize,
    pub time: f64,
    /// Steps taken since the previous frame.
    pub steps: &'a [StepStats],
    pub wall_seconds: f64,
}

/// What a finished run reports.
pub struct RunSummary {
    pub dir: PathBuf,
    pub frames: usize,
    /// Frames taken from the cache instead of simulated.
    pub cached_frames: usize,
    pub fluid_particles: usize,
    pub boundary_particles: usize,
    pub stats: Vec<StepStats>,
    pub wall_seconds: f64,
}

fn write_bodies(sim: &Simulation, path: &Path) -> anyhow::Result<()> {
    let frame = BodiesFrame {
        time: sim.time,
        bodies: sim.body_poses(),
    };
    let text = serde_json::to_string_pretty(&frame).expect("poses serialise");
    atomic::write_bytes(path, text.as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The stage's cache key: BLAKE3 of the tool version and the resolved scene without the name (a folder
/// label), the checkpoint interval (which does not change the frames) and the sections of the stages after
/// it in [`super::stage::STAGES`] (`[surface]`, `[export]`, `[preview]`, `[camera]`, `[ocean]`): only what
/// the simulation reads, so a new or changed downstream setting never re-runs a bake. `[ocean]` stays
/// when a relaxation zone's or the guide's target is the ocean, which the simulation then reads. (It covers everything
/// the import key covers.)
pub fn cache_key(scene: &LoadedScene) -> String {
    let mut s = scene.keyed_scene();
    s.simulation.checkpoint_every = 0;
    let mut table = toml::Table::try_from(&s).expect("scene serialises");
    table.remove("name");
    let follows_ocean = (s.relaxation_zone.iter())
        .any(|z| z.target == crate::scene::schema::WaveSpec::Ocean)
        || crate::scene::guide::follows_ocean(&s);
    for later in super::stage::sections_after(STAGE) {
        if !(later == "ocean" && follows_ocean) {
            table.remove(later);
        }
    }
    let text = format!(
        "hysph {} stage {STAGE}\n{}",
        env!("CARGO_PKG_VERSION"),
        toml::to_string(&table).expect("scene serialises")
    );
    blake3::hash(text.as_bytes()).to_hex().to_string()
}

/// Where a run starts: from scratch, or after a checkpointed frame with the manifest entries kept.
struct Resume {
    manifest: Manifest,
    /// Last frame already done (0: none).
    frame: usize,
    /// `stats.csv` and `frames.csv` as the manifest recorded them (empty from scratch).
    tables: [String; 2],
}

/// The tables the stage appends to, in the order of [`Resume::tables`].
const TABLES: [&str; 2] = [layout::STATS, layout::FRAMES_CSV];

/// Decides what of an earlier run in `dir` can be kept.
fn plan(dir: &Path, key: &str, frames: usize, with_bodies: bool) -> anyhow::Result<Resume> {
    let fresh = || Resume {
        manifest: Manifest::new(STAGE, key, frames),
        frame: 0,
        tables: Default::default(),
    };
    if !dir.exists() {
        return Ok(fresh());
    }
    match Manifest::load(dir) {
        Some(m) if m.key == key => {
            // The longest run of good frames from frame 1 (with their body poses, if the scene has bodies).
            let body_ok = |i: usize| {
                !with_bodies
                    || m.bodies
                        .get(i)
                        .is_some_and(|b| b.frame == i + 1 && b.check(dir).is_none())
            };
            let good = m
                .frames
                .iter()
                .enumerate()
                .take_while(|(i, e)| e.frame == i + 1 && e.check(dir).is_none() && body_ok(*i))
                .count();
            // The tables' rows up to the manifest's save; without them (damaged) only a run from the
            // start can make them again.
            let Some(tables) = TABLES
                .iter()
                .map(|t| m.table_text(dir, t))
                .collect::<Option<Vec<String>>>()
            else {
                eprintln!(
                    "[{STAGE}] {}: a table does not match the manifest; simulating from the start",
                    dir.display()
                );
                return Ok(fresh());
            };
            let tables: [String; 2] = tables.try_into().expect("two tables");
            // Cached: every frame, body pose and table as recorded (checkpoints only serve a resume).
            if m.complete && good == frames {
                return Ok(Resume {
                    frame: frames,
                    manifest: m,
                    tables,
                });
            }
            let ckpt = m
                .checkpoints
                .iter()
                .rev()
                .find(|c| c.frame <= good && c.check(dir).is_none())
                .map(|c| c.frame);
            let frame = ckpt.unwrap_or(0);
            let mut manifest = m;
            manifest.complete = false;
            manifest.frames.truncate(frame);
            manifest.bodies.truncate(frame);
            manifest.checkpoints.retain(|c| c.frame <= frame);
            Ok(Resume {
                manifest,
                frame,
                tables,
            })
        }
        other => {
            match other {
                Some(old) => layout::set_aside(dir, &old.key)?,
                // Not a cache we know (no readable manifest): nothing in it can be trusted.
                None => layout::clear_unreadable(dir)?,
            }
            Ok(fresh())
        }
    }
}

/// Runs (or resumes) the simulation of `scene`, writing into `out/<scene name>/`.
pub fn run(
    scene: &LoadedScene,
    out: &Path,
    mut progress: impl FnMut(&FrameProgress),
) -> anyhow::Result<RunSummary> {
    let root = layout::scene_dir(out, &scene.name);
    let dir = root.join(STAGE);
    let s = &scene.scene.simulation;
    let frames = frame_count(s.end_time, s.fps);
    let key = cache_key(scene);
    let with_bodies = !scene.scene.rigid_bodies.is_empty() || !scene.scene.wave_maker.is_empty();
    // One simulating process per scene folder: the others wait, then find the frames cached.
    let _lock = super::lock::StageLock::take(&root, STAGE)?;
    let Resume {
        mut manifest,
        frame: done,
        tables,
    } = plan(&dir, &key, frames, with_bodies)?;
    let timings_path = layout::timings_path(&root, STAGE);
    for d in [dir.join(layout::CHECKPOINTS), root.join(layout::TIMINGS)] {
        std::fs::create_dir_all(&d)
            .with_context(|| format!("cannot create the output folder {}", d.display()))?;
    }
    remove_temporaries(&root)?;
    super::import::write_resolved_scene(scene, out)?;

    let start = Instant::now();
    let imported = super::import::ensure(scene, out)?;
    let mesh_cache = root.join(layout::MESHES);
    let mut sim = scene.build_with(imported.particles, Some(&mesh_cache))?;
    let (fluid_particles, boundary_particles) = (sim.fluid.len(), sim.space.boundary.x.len());
    let stats_path = dir.join(layout::STATS);
    let mut csv = String::from(stats::HEADER);
    csv.push('\n');
    let frames_path = dir.join(layout::FRAMES_CSV);
    let mut frames_csv = String::from(stats::FRAMES_HEADER);
    frames_csv.push('\n');
    let mut timings = format!("{}\n", stats::TIMINGS_HEADER);
    if done > 0 {
        if done < frames {
            let ckpt = dir.join(checkpoint_name(done));
            let state = checkpoint::read(&ckpt)
                .with_context(|| format!("cannot resume from {}", ckpt.display()))?;
            // Keep the stats rows up to the checkpoint's step, and the frame rows up to its frame.
            stats::keep_rows_of(&mut csv, &tables[0], state.steps);
            stats::keep_rows_of(&mut frames_csv, &tables[1], done as u64);
            stats::keep_rows(&mut timings, &timings_path, state.steps);
            sim.restore(state);
            eprintln!(
                "[{STAGE}] resuming after frame {done} from {}",
                ckpt.display()
            );
        } else {
            eprintln!(
                "[{STAGE}] {} frames cached and verified in {}",
                frames,
                dir.display()
            );
        }
    }
    let mut all = Vec::new();
    for frame in done + 1..=frames {
        let target = (frame - 1) as f64 / s.fps;
        let first = all.len();
        while target - sim.time > 1e-9 {
            let st = match sim.step(target - sim.time) {
                Ok(st) => st,
                Err(e) => return Err(stopped(e, &stats_path, &csv, frame - 1)),
            };
            stats::write_row(&mut csv, &st);
            stats::write_timing_row(&mut timings, &st);
            all.push(st);
        }
        sim.time = target;
        let name = frame_name(frame);
        let figures = write_frame(&mut sim, &dir.join(&name), frame)?;
        stats::write_frame_row(&mut frames_csv, &figures);
        manifest.frames.push(FileEntry::of(&dir, frame, &name)?);
        if with_bodies {
            let name = bodies_name(frame);
            write_bodies(&sim, &dir.join(&name))?;
            manifest.bodies.push(FileEntry::of(&dir, frame, &name)?);
        }
        if s.checkpoint_every > 0 && frame % s.checkpoint_every as usize == 0 && frame < frames {
            let name = checkpoint_name(frame);
            checkpoint::write(&dir.join(&name), &sim.state())
                .with_context(|| format!("cannot write {name}"))?;
            manifest
                .checkpoints
                .push(FileEntry::of(&dir, frame, &name)?);
        }
        manifest.complete = frame == frames;
        atomic::write_bytes(&stats_path, csv.as_bytes())
            .with_context(|| format!("cannot write {}", stats_path.display()))?;
        atomic::write_bytes(&frames_path, frames_csv.as_bytes())
            .with_context(|| format!("cannot write {}", frames_path.display()))?;
        atomic::write_bytes(&timings_path, timings.as_bytes())
            .with_context(|| format!("cannot write {}", timings_path.display()))?;
        for t in TABLES {
            manifest.record_table(&dir, t)?;
        }
        manifest
            .save(&dir)
            .with_context(|| format!("cannot write the manifest in {}", dir.display()))?;
        progress(&FrameProgress {
            frame,
            frames,
            time: target,
            steps: &all[first..],
            wall_seconds: start.elapsed().as_secs_f64(),
        });
    }
    Ok(RunSummary {
        dir,
        frames,
        cached_frames: done,
        fluid_particles,
        boundary_particles,
        stats: all,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Removes the temporary files a killed run may have left (atomic::write_with's `*.tmp-<pid>`) in the
/// scene folder `root`: the resolved scene's, its timings table's, and every one in the simulation's
/// folders and the sampled meshes (their one writer holds the stage's lock; other stages' files, such as
/// the whitewater stage's timings, are theirs to clear).
fn remove_temporaries(root: &Path) -> std::io::Result<()> {
    atomic::remove_temporaries(root, |t| t == layout::RESOLVED_SCENE)?;
    atomic::remove_temporaries(&root.join(layout::TIMINGS), |t| {
        t == layout::timings_name(STAGE)
    })?;
    let sim = root.join(STAGE);
    for d in [
        sim.join(layout::CHECKPOINTS),
        sim,
        root.join(layout::MESHES),
    ] {
        atomic::remove_temporaries(&d, |_| true)?;
    }
    Ok(())
}

/// A blown-up run: keep the stats of the steps taken, say where it stopped and what stays valid.
fn stopped(e: SimError, stats_path: &Path, csv: &str, last_frame: usize) -> anyhow::Error {
    let _ = atomic::write_bytes(stats_path, csv.as_bytes());
    anyhow::anyhow!(
        "{e}\nframes 1..={last_frame} in {} are complete and valid; stats.csv has every step up to the failure",
        stats_path.parent().map(|p| p.display().to_string()).unwrap_or_default()
    )
}

/// Writes frame `frame` and returns its figures for `frames.csv`. The frame carries the properties the
/// run's force units name (ω with the micropolar model, |∇×v| with either turbulence model); without a
/// model it is the plain frame.
fn write_frame(
    sim: &mut Simulation,
    path: &Path,
    frame: usize,
) -> anyhow::Result<stats::FrameFigures> {
    let fields = sim.current_density_and_vorticity();
    let (density, curl) = (fields.density, fields.curl);
    let mass = sim.particle_mass();
    let figures = stats::FrameFigures {
        frame,
        time: sim.time,
        energy: sim.energies(),
        enstrophy: diagnostics::enstrophy(&curl, mass),
        enstrophy_fluid: diagnostics::enstrophy(&fields.fluid_curl, mass),
        mean_vorticity: diagnostics::mean_vorticity(&curl),
    };
    let kind = sim.config.turbulence.kind;
    let properties = sim.frame_properties(&curl);
    let extras: Vec<(&str, &[f32])> = properties.iter().map(|p| (p.name, &p.values[..])).collect();
    let f = &sim.fluid;
    let comment = format!(
        "hysph {} frame {frame} t={:.9} solver={}",
        env!("CARGO_PKG_VERSION"),
        sim.time,
        sim.solver_name()
    );
    let comment = match kind {
        TurbulenceKind::None => comment,
        k => format!("{comment} turbulence={}", k.name()),
    };
    ply::write_particles(
        path,
        &f.in_scene_order(&f.x),
        &f.in_scene_order(&f.v),
        &f.in_scene_order(&density),
        &extras,
        &comment,
    )
    .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(figures)
}
