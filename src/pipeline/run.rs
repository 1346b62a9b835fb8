//! Stages run as the command line runs them: with progress on stderr (or JSON lines on stdout) and a summary
//! line per stage. The simulation first, then the whitewater stage (scenes with `[whitewater]`), then each
//! per-frame stage on a finished simulation; the whole
//! pipeline ([`all`]) and a batch of scene variants ([`batch`]) are those in order.

use super::batch::Batch;
use super::frames::{self, FrameRange, FrameStage};
use super::progress::{LogFormat, Reporter};
use super::{layout, sim};
use crate::scene::LoadedScene;
use std::io::Write;
use std::path::Path;

/// A stage's summary line on stdout: as it is, or as `{"stage", "done"}` JSON. A closed pipe (`| head`) is
/// not an error of the run.
pub fn print_done(stage: &str, line: String, log: LogFormat) {
    let text = match log {
        LogFormat::Text => line,
        LogFormat::Json => serde_json::json!({ "stage": stage, "done": line }).to_string(),
    };
    let _ = writeln!(std::io::stdout(), "{text}");
}

/// The simulation stage (and its upstream, import), made or resumed until complete.
pub fn simulation(loaded: &LoadedScene, out: &Path, log: LogFormat) -> anyhow::Result<()> {
    let s = &loaded.scene.simulation;
    if log == LogFormat::Text {
        eprintln!(
            "[{}] {} with {}, {} s at {} fps",
            layout::SIM,
            loaded.name,
            s.solver.name(),
            s.end_time,
            s.fps
        );
    }
    let mut reporter = Reporter::new(layout::SIM, log);
    let summary = sim::run(loaded, out, |p| reporter.frame(p));
    reporter.finish();
    let summary = summary?;
    let line = format!(
        "{} fluid and {} boundary particles, {} steps, {} frames ({} from the cache) in {} ({:.1} s)",
        summary.fluid_particles,
        summary.boundary_particles,
        summary.stats.len(),
        summary.frames,
        summary.cached_frames,
        summary.dir.display(),
        summary.wall_seconds
    );
    print_done(layout::SIM, line, log);
    Ok(())
}

/// The whitewater stage on a finished simulation (which it runs or resumes first).
pub fn whitewater(loaded: &LoadedScene, out: &Path, log: LogFormat) -> anyhow::Result<()> {
    anyhow::ensure!(
        super::whitewater::used_by(loaded),
        "{}: the scene {} has nothing for the `whitewater` stage (add a [whitewater] section)",
        loaded.file.display(),
        loaded.name
    );
    simulation(loaded, out, log)?;
    let mut reporter = Reporter::new(layout::WHITEWATER, log);
    let summary = super::whitewater::run(loaded, out, |p| reporter.whitewater_frame(p));
    reporter.finish();
    let s = summary?;
    let line = format!(
        "whitewater: {} frames ({} from the cache), at most {} diffuse particles, in {} ({:.1} s)",
        s.frames,
        s.cached_frames,
        s.peak,
        s.dir.display(),
        s.wall_seconds
    );
    print_done(layout::WHITEWATER, line, log);
    Ok(())
}

/// A per-frame stage on `frames` (default all) of a simulation already made.
pub fn frame_stage(
    stage: &dyn FrameStage,
    loaded: &LoadedScene,
    out: &Path,
    frames: Option<FrameRange>,
    log: LogFormat,
) -> anyhow::Result<()> {
    let sim_dir = layout::stage_dir(out, &loaded.name, layout::SIM);
    let mut reporter = Reporter::new(stage.name(), log);
    let summary = frames::run(
        stage,
        loaded,
        out,
        &sim_dir,
        &sim::cache_key(loaded),
        frames,
        |p| reporter.stage_frame(p),
    );
    reporter.finish();
    let s = summary?;
    let line = format!(
        "{}: frames {}-{} ({} made, {} from the cache) in {} ({:.1} s)",
        stage.name(),
        s.range.first,
        s.range.last,
        s.made,
        s.cached,
        s.dir.display(),
        s.wall_seconds
    );
    print_done(stage.name(), line, log);
    Ok(())
}

/// A per-frame stage on `frames` (default all), after making sure the simulation (and, for the preview of
/// a scene with `[whitewater]`, the whitewater stage) is complete and valid.
pub fn after_simulation(
    stage: &dyn FrameStage,
    loaded: &LoadedScene,
    out: &Path,
    frames: Option<FrameRange>,
    log: LogFormat,
) -> anyhow::Result<()> {
    anyhow::ensure!(
        stage.used_by(loaded),
        "{}: the scene {} has nothing for the `{}` stage{}",
        loaded.file.display(),
        loaded.name,
        stage.name(),
        if stage.name() == layout::OCEAN {
            " (add an [ocean] section)"
        } else {
            ""
        }
    );
    // A range past the scene's last frame is refused before the simulation runs (and writes anything).
    let s = &loaded.scene.simulation;
    FrameRange::within(frames, layout::frame_count(s.end_time, s.fps))?;
    // The preview draws the diffuse particles, so their stage comes first (it runs the simulation).
    if stage.name() == layout::PREVIEW && super::whitewater::used_by(loaded) {
        whitewater(loaded, out, log)?;
    } else {
        simulation(loaded, out, log)?;
    }
    frame_stage(stage, loaded, out, frames, log)
}

/// Every stage in order, each reusing what the cache holds.
pub fn all(loaded: &LoadedScene, out: &Path, log: LogFormat) -> anyhow::Result<()> {
    simulation(loaded, out, log)?;
    if super::whitewater::used_by(loaded) {
        whitewater(loaded, out, log)?;
    }
    for stage in super::stage::frame_stages().filter(|s| s.used_by(loaded)) {
        frame_stage(stage, loaded, out, None, log)?;
    }
    Ok(())
}

/// Every variant of the batch through every stage, into the batch's cache root. A failed variant does not
/// stop the others; the batch then fails naming each.
pub fn batch(batch: &Batch, log: LogFormat) -> anyhow::Result<()> {
    let n = batch.variants.len();
    let mut failed = Vec::new();
    for (k, v) in batch.variants.iter().enumerate() {
        if log == LogFormat::Text {
            eprintln!(
                "[batch] {}/{n}: {} ({} {})",
                k + 1,
                v.scene.name,
                v.file.display(),
                v.sets.join(" ")
            );
        }
        if let Err(e) = all(&v.scene, &batch.out, log) {
            eprintln!("[batch] {} failed: {e:#}", v.scene.name);
            failed.push(v.scene.name.clone());
        }
    }
    anyhow::ensure!(
        failed.is_empty(),
        "{} of {n} variants failed: {}",
        failed.len(),
        failed.join(", ")
    );
    eprintln!("[batch] {n} variants done in {}", batch.out.display());
    Ok(())
}
