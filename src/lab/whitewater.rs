//! `hysph bench whitewater`: the whitewater stage's wall time per frame against the simulation's, both
//! made in the same run (the simulation first, then the stage, into a fresh cache folder), on the 59K dam
//! break by default; written as the `whitewater` section of docs/benchmarks.md. The target (docs/whitewater.md):
//! the stage costs ≤ 25 % of the simulation's wall time per frame at 59K fluid particles with up to 200K
//! diffuse particles.

use super::report::{self, Table};
use crate::pipeline::{layout, sim, whitewater};
use crate::scene;
use std::path::Path;

/// What the bench measured.
#[derive(Clone, Debug)]
pub struct Figures {
    pub scene: String,
    pub fluid_particles: usize,
    pub frames: usize,
    /// The most diffuse particles in a frame.
    pub peak: usize,
    /// Σ over frames 2.. of the simulation's step times (timings/sim.csv `ms_step`) and of the stage's
    /// (timings/whitewater.csv `wall_ms`), s.
    pub sim_s: f64,
    pub whitewater_s: f64,
    /// The stage's time over the simulation's, frame by frame, over the frames holding at least
    /// [`HEAVY`] diffuse particles (mean of the per-frame ratios; 0 if none).
    pub heavy_ratio: f64,
    pub heavy_frames: usize,
    /// The largest per-frame ratio.
    pub worst_ratio: f64,
}

/// The frames the heavy ratio is taken over hold at least this many diffuse particles.
pub const HEAVY: usize = 150_000;

/// Sums `ms` of the rows of a CSV `text` into frames by `time` (column `time_col`): a row at time t belongs
/// to the frame that ends at or after it, frame F ending at (F − 1)/fps.
fn per_frame(text: &str, time_col: usize, ms_col: usize, fps: f64, frames: usize) -> Vec<f64> {
    let mut out = vec![0.0; frames + 1];
    for line in text.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        let (Some(t), Some(ms)) = (
            v.get(time_col).and_then(|s| s.parse::<f64>().ok()),
            v.get(ms_col).and_then(|s| s.parse::<f64>().ok()),
        ) else {
            continue;
        };
        let frame = ((t * fps - 1e-6).ceil() as usize + 1).min(frames);
        out[frame] += ms;
    }
    out
}

/// The column of `name` in a CSV header.
fn column(text: &str, name: &str) -> anyhow::Result<usize> {
    text.lines()
        .next()
        .and_then(|h| h.split(',').position(|c| c == name))
        .ok_or_else(|| anyhow::anyhow!("no column {name}"))
}

/// Runs the bench on `file` with `sets` (a `[whitewater]` section is added if the scene has none).
pub fn measure(file: &Path, out: &Path, sets: &[String]) -> anyhow::Result<Figures> {
    let mut sets = sets.to_vec();
    let loaded = scene::load(file, &sets)?;
    if loaded.scene.whitewater.is_none() {
        sets.push("whitewater.seed=0".into());
    }
    let loaded = scene::load(file, &sets)?;
    let root = layout::scene_dir(out, &loaded.name);
    for stage in [layout::SIM, layout::WHITEWATER] {
        let dir = root.join(stage);
        if dir.exists() {
            std::fs::remove_dir_all(&dir)?;
        }
    }
    let summary = sim::run(&loaded, out, |p| {
        eprintln!("[bench] sim frame {}/{}", p.frame, p.frames)
    })?;
    let ww = whitewater::run(&loaded, out, |p| {
        if p.frame % 10 == 0 {
            eprintln!("[bench] whitewater frame {}/{}", p.frame, p.frames)
        }
    })?;
    let fps = loaded.scene.simulation.fps;
    let frames = summary.frames;
    let stats = std::fs::read_to_string(layout::timings_path(&root, layout::SIM))?;
    let sim_ms = per_frame(
        &stats,
        column(&stats, "time")?,
        column(&stats, "ms_step")?,
        fps,
        frames,
    );
    let counts = std::fs::read_to_string(
        root.join(layout::WHITEWATER)
            .join(layout::WHITEWATER_COUNTS),
    )?;
    let walls = std::fs::read_to_string(layout::timings_path(&root, layout::WHITEWATER))?;
    let ww_col = column(&walls, "wall_ms")?;
    let (mut ww_ms, mut held) = (vec![0.0; frames + 1], vec![0usize; frames + 1]);
    for line in counts.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        let f: usize = v[0].parse()?;
        held[f] = (2..5).map(|k| v[k].parse::<usize>().unwrap_or(0)).sum();
    }
    for line in walls.lines().skip(1) {
        let v: Vec<&str> = line.split(',').collect();
        let f: usize = v[0].parse()?;
        ww_ms[f] = v[ww_col].parse()?;
    }
    let ratios: Vec<(usize, f64)> = (2..=frames)
        .filter(|&f| sim_ms[f] > 0.0)
        .map(|f| (f, ww_ms[f] / sim_ms[f]))
        .collect();
    let heavy: Vec<f64> = ratios
        .iter()
        .filter(|(f, _)| held[*f] >= HEAVY)
        .map(|(_, r)| *r)
        .collect();
    Ok(Figures {
        scene: loaded.file.display().to_string(),
        fluid_particles: summary.fluid_particles,
        frames,
        peak: ww.peak,
        sim_s: sim_ms[2..].iter().sum::<f64>() / 1e3,
        whitewater_s: ww_ms[2..].iter().sum::<f64>() / 1e3,
        heavy_ratio: if heavy.is_empty() {
            0.0
        } else {
            heavy.iter().sum::<f64>() / heavy.len() as f64
        },
        heavy_frames: heavy.len(),
        worst_ratio: ratios.iter().map(|r| r.1).fold(0.0, f64::max),
    })
}

/// The figure line.
pub fn line(f: &Figures) -> String {
    format!(
        "whitewater on {} ({} fluid particles, {} frames, at most {} diffuse): simulation {:.1} s, whitewater \
         {:.1} s ({:.1} % overall); per frame with ≥ {HEAVY} diffuse particles ({} frames) {:.1} % of the \
         simulation's time on average, worst frame {:.1} % (target ≤ 25 %)",
        f.scene,
        f.fluid_particles,
        f.frames,
        f.peak,
        f.sim_s,
        f.whitewater_s,
        100.0 * f.whitewater_s / f.sim_s,
        f.heavy_frames,
        100.0 * f.heavy_ratio,
        100.0 * f.worst_ratio
    )
}

/// `hysph bench whitewater`: measures, prints the line and writes the report section (unless `report` is "-").
pub fn bench(file: &Path, out: &Path, report_path: &Path, sets: &[String]) -> anyhow::Result<()> {
    let f = measure(file, out, sets)?;
    let text = line(&f);
    println!("{text}");
    if report::wanted(report_path) {
        let machine = report::Machine::now();
        let mut md = format!(
            "## Whitewater stage against the simulation, {}\n\n\
             Machine: {} cores, {} worker threads, load average {} at the end. The simulation and then the\n\
             whitewater stage, into a fresh cache, in one process; per frame, the stage's wall time\n\
             (timings/whitewater.csv `wall_ms`: reading the frame, the substeps, writing the PLY) over the simulation's\n\
             step times of that frame (timings/sim.csv `ms_step`, without frame writing). Target: ≤ 25 % per frame\n\
             at 59K fluid particles with up to 200K diffuse particles.\n\n",
            f.scene, machine.cores, machine.threads, machine.load
        );
        let mut table = Table::new(&[
            "fluid",
            "frames",
            "peak diffuse",
            "sim s",
            "whitewater s",
            "overall %",
            "heavy frames",
            "heavy %",
            "worst %",
        ]);
        table.row(&[
            f.fluid_particles.to_string(),
            f.frames.to_string(),
            f.peak.to_string(),
            format!("{:.1}", f.sim_s),
            format!("{:.1}", f.whitewater_s),
            format!("{:.1}", 100.0 * f.whitewater_s / f.sim_s),
            f.heavy_frames.to_string(),
            format!("{:.1}", 100.0 * f.heavy_ratio),
            format!("{:.1}", 100.0 * f.worst_ratio),
        ]);
        md.push_str(&table.finish());
        md.push_str(&report::figure_block(&[text]));
        report::write_bench_section(report_path, "whitewater", &md)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_times_fall_into_the_frame_that_ends_after_them() {
        let csv = "step,time,ms\n1,0.01,1\n2,0.0333333,2\n3,0.05,4\n4,0.0666667,8\n";
        // At 30 fps frame 2 ends at 1/30 s, frame 3 at 2/30 s.
        let f = per_frame(csv, 1, 2, 30.0, 3);
        assert_eq!(f, vec![0.0, 0.0, 3.0, 12.0]);
    }
}
