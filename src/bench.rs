//! `hysph bench`: the dam break run with each solver in one process, figures printed and written to
//! docs/benchmarks.md. Speed is compared as ratios measured in one run (absolute times on shared 2-core
//! machines are noisy).

use crate::scene::LoadedScene;
use crate::sph::{Simulation, StepStats};
use std::fmt::Write;
use std::time::Instant;

/// The figures of one solver's run.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct SolverFigures {
    pub solver: String,
    pub particles: usize,
    pub boundary_particles: usize,
    pub steps: usize,
    pub simulated_seconds: f64,
    pub wall_seconds: f64,
    pub avg_dt_ms: f64,
    pub avg_density_iterations: f64,
    pub avg_divergence_iterations: f64,
    /// Mean over steps of the solver's average density error after its solve, percent.
    pub avg_density_error_pct: f64,
    /// Mean over steps of the average density error measured at the start of each step, percent.
    pub avg_start_density_error_pct: f64,
    pub avg_divergence_error_pct: f64,
    pub ms_per_step: f64,
    pub s_per_simulated_second: f64,
    pub peak_memory_mb: f64,
    /// Mean ms per step of each phase: neighbours, density+α, divergence, forces, pressure.
    pub phase_ms: [f64; 5],
}

/// Peak resident memory of this process (VmHWM), MB; None where /proc is not there.
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// Resets the peak-memory mark (Linux: `5` into /proc/self/clear_refs). `hysph bench` runs each solver in
/// a child process of its own, so memory the allocator kept from an earlier run does not count.
fn reset_peak_memory() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

/// Runs `scene` (no frame output) until its end time and gathers the figures.
pub fn run_solver(
    scene: &LoadedScene,
    mut progress: impl FnMut(&StepStats),
) -> anyhow::Result<SolverFigures> {
    reset_peak_memory();
    let start = Instant::now();
    let mut sim: Simulation = scene.build();
    let end = scene.scene.simulation.end_time;
    let mut stats = Vec::new();
    while end - sim.time > 1e-9 {
        let st = sim.step(end - sim.time)?;
        progress(&st);
        stats.push(st);
    }
    let wall = start.elapsed().as_secs_f64();
    let n = stats.len().max(1) as f64;
    let mean = |f: &dyn Fn(&StepStats) -> f64| stats.iter().map(f).sum::<f64>() / n;
    let step_wall: f64 = stats
        .iter()
        .map(|s| {
            s.ms_neighbours + s.ms_density_alpha + s.ms_divergence + s.ms_forces + s.ms_pressure
        })
        .sum();
    Ok(SolverFigures {
        solver: sim.solver_name().to_string(),
        particles: sim.fluid.len(),
        boundary_particles: sim.space.boundary.x.len(),
        steps: stats.len(),
        simulated_seconds: sim.time,
        wall_seconds: wall,
        avg_dt_ms: 1e3 * sim.time / n,
        avg_density_iterations: mean(&|s| s.pressure.iterations as f64),
        avg_divergence_iterations: mean(&|s| s.divergence.iterations as f64),
        avg_density_error_pct: mean(&|s| 100.0 * s.pressure.avg_density_error),
        avg_start_density_error_pct: mean(&|s| 100.0 * s.start_density_error),
        avg_divergence_error_pct: mean(&|s| 100.0 * s.divergence.avg_density_error),
        ms_per_step: step_wall / n,
        s_per_simulated_second: wall / sim.time.max(1e-12),
        peak_memory_mb: peak_memory_mb().unwrap_or(f64::NAN),
        phase_ms: [
            mean(&|s| s.ms_neighbours),
            mean(&|s| s.ms_density_alpha),
            mean(&|s| s.ms_divergence),
            mean(&|s| s.ms_forces),
            mean(&|s| s.ms_pressure),
        ],
    })
}

/// The figure table in Markdown, one row per solver, plus the ratios against the first row.
pub fn table(figs: &[SolverFigures]) -> String {
    let mut t = String::new();
    t.push_str("| solver | particles | steps | avg Δt ms | density iters | divergence iters | avg density error % (after solve) | avg density error % (step start) | ms/step | s per simulated s | peak MB |\n");
    t.push_str("|---|---|---|---|---|---|---|---|---|---|---|\n");
    for f in figs {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {:.3} | {:.2} | {:.2} | {:.4} | {:.4} | {:.1} | {:.1} | {:.0} |",
            f.solver,
            f.particles,
            f.steps,
            f.avg_dt_ms,
            f.avg_density_iterations,
            f.avg_divergence_iterations,
            f.avg_density_error_pct,
            f.avg_start_density_error_pct,
            f.ms_per_step,
            f.s_per_simulated_second,
            f.peak_memory_mb
        );
    }
    t.push_str("\nMean ms per step by phase:\n\n| solver | neighbours | density + α | divergence-free | forces + Δt | pressure |\n|---|---|---|---|---|---|\n");
    for f in figs {
        let p = f.phase_ms;
        let _ = writeln!(
            t,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            f.solver, p[0], p[1], p[2], p[3], p[4]
        );
    }
    t
}

/// The plain-text figure lines `hysph bench` prints (and that closing notes quote).
pub fn figure_lines(figs: &[SolverFigures]) -> Vec<String> {
    let mut lines: Vec<String> = figs
        .iter()
        .map(|f| {
            format!(
                "{}: {} particles, {} steps, avg dt {:.3} ms, iterations {:.2} density + {:.2} divergence, avg density error {:.4} % (step start {:.4} %), {:.1} ms/step, {:.1} s per simulated s, peak {:.0} MB",
                f.solver,
                f.particles,
                f.steps,
                f.avg_dt_ms,
                f.avg_density_iterations,
                f.avg_divergence_iterations,
                f.avg_density_error_pct,
                f.avg_start_density_error_pct,
                f.ms_per_step,
                f.s_per_simulated_second,
                f.peak_memory_mb
            )
        })
        .collect();
    if let (Some(d), Some(h)) = (
        figs.iter().find(|f| f.solver == "dfsph"),
        figs.iter().find(|f| f.solver == "hysph"),
    ) {
        lines.push(format!(
            "ratio hysph/dfsph: {:.2} wall per simulated second, {:.2} per step",
            h.s_per_simulated_second / d.s_per_simulated_second,
            h.ms_per_step / d.ms_per_step
        ));
    }
    lines
}
