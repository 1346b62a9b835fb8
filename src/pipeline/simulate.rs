//! The simulation stage: `OUT/<scene>/scene.resolved.toml`, then `OUT/<scene>/sim/frame_0001.ply …` (frame F
//! at t = (F − 1)/fps) and `stats.csv`. Every file is written atomically; stats.csv is rewritten after each
//! frame, so what a stopped run leaves is valid up to its last frame.

use crate::io::{atomic, ply, stats};
use crate::scene::LoadedScene;
use crate::sph::{SimError, Simulation, StepStats};
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    pub fluid_particles: usize,
    pub boundary_particles: usize,
    pub stats: Vec<StepStats>,
    pub wall_seconds: f64,
}

/// Number of frames from t = 0 to `end_time` inclusive at `fps`.
pub fn frame_count(end_time: f64, fps: f64) -> usize {
    (end_time * fps + 1e-9).floor() as usize + 1
}

/// `frame_0001.ply` for F = 1.
pub fn frame_name(frame: usize) -> String {
    format!("frame_{frame:04}.ply")
}

/// Runs the simulation of `scene`, writing into `out/<scene name>/`.
pub fn run(
    scene: &LoadedScene,
    out: &Path,
    mut progress: impl FnMut(&FrameProgress),
) -> anyhow::Result<RunSummary> {
    let root = out.join(&scene.name);
    let dir = root.join("sim");
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))?;
    atomic::write_bytes(
        &root.join("scene.resolved.toml"),
        scene.resolved_toml().as_bytes(),
    )
    .with_context(|| {
        format!(
            "cannot write {}",
            root.join("scene.resolved.toml").display()
        )
    })?;
    // A re-run replaces the previous frames; none of another run may stay beside the new ones.
    for entry in std::fs::read_dir(&dir)? {
        let path = entry?.path();
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.starts_with("frame_") && name.ends_with(".ply") {
            std::fs::remove_file(&path)?;
        }
    }

    let start = Instant::now();
    let mut sim = scene.build();
    let s = &scene.scene.simulation;
    let frames = frame_count(s.end_time, s.fps);
    let mut all = Vec::new();
    let mut csv = String::from(stats::HEADER);
    csv.push('\n');
    let stats_path = dir.join("stats.csv");
    for frame in 1..=frames {
        let target = (frame - 1) as f64 / s.fps;
        let first = all.len();
        while target - sim.time > 1e-9 {
            let st = match sim.step(target - sim.time) {
                Ok(st) => st,
                Err(e) => return Err(stopped(e, &stats_path, &csv, frame - 1)),
            };
            stats::write_row(&mut csv, &st);
            all.push(st);
        }
        sim.time = target;
        write_frame(&mut sim, &dir.join(frame_name(frame)), frame)?;
        atomic::write_bytes(&stats_path, csv.as_bytes())
            .with_context(|| format!("cannot write {}", stats_path.display()))?;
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
        fluid_particles: sim.fluid.len(),
        boundary_particles: sim.space.boundary.x.len(),
        stats: all,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

/// A blown-up run: keep the stats of the steps taken, say where it stopped and what stays valid.
fn stopped(e: SimError, stats_path: &Path, csv: &str, last_frame: usize) -> anyhow::Error {
    let _ = atomic::write_bytes(stats_path, csv.as_bytes());
    anyhow::anyhow!(
        "{e}\nframes 1..={last_frame} in {} are complete and valid; stats.csv has every step up to the failure",
        stats_path.parent().map(|p| p.display().to_string()).unwrap_or_default()
    )
}

fn write_frame(sim: &mut Simulation, path: &Path, frame: usize) -> anyhow::Result<()> {
    let density = sim.current_density();
    let f = &sim.fluid;
    let comment = format!(
        "hysph {} frame {frame} t={:.9} solver={}",
        env!("CARGO_PKG_VERSION"),
        sim.time,
        sim.solver_name()
    );
    ply::write_particles(
        path,
        &f.in_scene_order(&f.x),
        &f.in_scene_order(&f.v),
        &f.in_scene_order(&density),
        &comment,
    )
    .with_context(|| format!("cannot write {}", path.display()))
}
