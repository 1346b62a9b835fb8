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
    /// Worker threads the run had.
    pub threads: usize,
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
    let mut sim: Simulation = scene.build()?;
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
        threads: rayon::current_num_threads(),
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
    // Turbulence rows `SOLVER+MODEL` against the same solver without a model.
    for t in figs {
        if let Some((base, model)) = t.solver.split_once('+') {
            if let Some(b) = figs.iter().find(|f| f.solver == base) {
                let extra = b.phase_ms[3];
                lines.push(format!(
                    "overhead of {model} on {base}: {:.2} per step ({:+.1} %), forces phase {:.2} → {:.2} ms",
                    t.ms_per_step / b.ms_per_step,
                    100.0 * (t.ms_per_step / b.ms_per_step - 1.0),
                    extra,
                    t.phase_ms[3]
                ));
            }
        }
    }
    lines
}

/// The peer's figure line and its ratios against our solvers of the same run (hysph first, then dfsph).
pub fn peer_lines(figs: &[SolverFigures], p: &crate::peer::PeerFigures) -> Vec<String> {
    let mut lines = vec![format!(
        "{} dfsph: {} particles, {} steps, avg dt {:.3} ms, iterations {:.2} density + {:.2} divergence, {:.1} ms/step (neighbour search {:.1}), {:.1} s per simulated s, peak {:.0} MB (with its Python)",
        p.peer,
        p.particles,
        p.steps,
        p.avg_dt_ms,
        p.avg_density_iterations,
        p.avg_divergence_iterations,
        p.ms_per_step,
        p.neighbour_ms_per_step,
        p.s_per_simulated_second,
        p.peak_memory_mb
    )];
    for ours in ["hysph", "dfsph"] {
        if let Some(f) = figs.iter().find(|f| f.solver == ours) {
            lines.push(format!(
                "ratio {ours}/SPlisHSPlasH: {:.2} wall per simulated second, {:.2} per step",
                f.s_per_simulated_second / p.s_per_simulated_second,
                f.ms_per_step / p.ms_per_step
            ));
        }
    }
    lines
}

/// The peer's row, under the solver table.
pub fn peer_table(p: &crate::peer::PeerFigures) -> String {
    format!(
        "\nThe same scene in a peer simulator, in the same bench run ({} worker threads; its own step timer, which \
         leaves out building its volume maps; its density error is not reported):\n\n\
         | peer | particles | steps | avg Δt ms | density iters | divergence iters | neighbour search ms/step | ms/step | s per simulated s | peak MB |\n\
         |---|---|---|---|---|---|---|---|---|---|\n\
         | {} dfsph | {} | {} | {:.3} | {:.2} | {:.2} | {:.1} | {:.1} | {:.1} | {:.0} |\n",
        p.threads,
        p.peer,
        p.particles,
        p.steps,
        p.avg_dt_ms,
        p.avg_density_iterations,
        p.avg_divergence_iterations,
        p.neighbour_ms_per_step,
        p.ms_per_step,
        p.s_per_simulated_second,
        p.peak_memory_mb
    )
}

/// `hysph bench reconstruct`: one particle frame reconstructed by us and by the splashsurf CLI at equal
/// cube size and smoothing length.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SurfaceFigures {
    pub frame: String,
    pub particles: usize,
    /// Best of the repeats: read the frame, reconstruct, write the PLY, ms.
    pub ours_ms: f64,
    pub ours_triangles: usize,
    /// Every repeat wrote the same bytes.
    pub ours_deterministic: bool,
    pub ours_timings: crate::surface::Timings,
    /// Best wall time of the splashsurf process (reads, reconstructs, writes), ms; None if not installed.
    pub splashsurf_ms: Option<f64>,
    pub splashsurf_triangles: Option<usize>,
    pub splashsurf_deterministic: Option<bool>,
}

/// Times both reconstructions of `frame` (particle radius `radius`), `repeats` times each, writing into
/// `work`.
pub fn reconstruct_frame(
    frame: &std::path::Path,
    radius: f32,
    p: &crate::surface::Parameters,
    repeats: usize,
    work: &std::path::Path,
) -> anyhow::Result<SurfaceFigures> {
    use anyhow::Context;
    std::fs::create_dir_all(work)?;
    let mut best = f64::INFINITY;
    let mut hashes = Vec::new();
    let (mut triangles, mut particles, mut timings) = (0, 0, Default::default());
    for k in 0..repeats {
        let out = work.join(format!("ours_{k}.ply"));
        let t = Instant::now();
        let f = crate::io::ply::read_particles(frame)?;
        let (mesh, tm) = crate::surface::reconstruct_timed(&f.x, radius, p);
        crate::io::mesh::write_ply(&out, &mesh, "hysph bench")?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if ms < best {
            (best, timings) = (ms, tm);
        }
        (triangles, particles) = (mesh.triangles.len(), f.x.len());
        hashes.push(blake3::hash(&std::fs::read(&out)?));
    }
    let mut figs = SurfaceFigures {
        frame: frame.display().to_string(),
        particles,
        ours_ms: best,
        ours_triangles: triangles,
        ours_deterministic: hashes.windows(2).all(|w| w[0] == w[1]),
        ours_timings: timings,
        splashsurf_ms: None,
        splashsurf_triangles: None,
        splashsurf_deterministic: None,
    };
    let available = std::process::Command::new("splashsurf")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if available {
        let mut best = f64::INFINITY;
        let mut hashes = Vec::new();
        for k in 0..repeats {
            let out = work.join(format!("splashsurf_{k}.ply"));
            let t = Instant::now();
            let status = std::process::Command::new("splashsurf")
                .arg("reconstruct")
                .arg(frame)
                .args(["-r", &radius.to_string()])
                .args(["-l", &p.smoothing_length.to_string()])
                .args(["-c", &p.cube_size.to_string()])
                .args(["-t", "0.6", "-o"])
                .arg(&out)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .status()
                .context("running splashsurf")?;
            anyhow::ensure!(status.success(), "splashsurf failed on {}", frame.display());
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
            let bytes = std::fs::read(&out)?;
            figs.splashsurf_triangles = ply_face_count(&bytes);
            hashes.push(blake3::hash(&bytes));
        }
        figs.splashsurf_ms = Some(best);
        figs.splashsurf_deterministic = Some(hashes.windows(2).all(|w| w[0] == w[1]));
    }
    Ok(figs)
}

/// `element face N` from a PLY header.
fn ply_face_count(bytes: &[u8]) -> Option<usize> {
    let end = bytes.windows(10).position(|w| w == b"end_header")?;
    let header = std::str::from_utf8(&bytes[..end]).ok()?;
    header
        .lines()
        .find_map(|l| l.strip_prefix("element face "))
        .and_then(|n| n.trim().parse().ok())
}

/// One line per frame, for the terminal and the closing notes.
pub fn surface_lines(figs: &[SurfaceFigures]) -> Vec<String> {
    figs.iter()
        .map(|f| {
            let peer = match (f.splashsurf_ms, f.splashsurf_triangles) {
                (Some(ms), Some(t)) => format!(
                    "; splashsurf {ms:.0} ms, {t} triangles, deterministic {}; ratio ours/splashsurf {:.2}",
                    f.splashsurf_deterministic == Some(true),
                    f.ours_ms / ms
                ),
                _ => "; splashsurf not installed (cargo install splashsurf)".into(),
            };
            format!(
                "{}: {} particles: ours {:.0} ms (density map {:.0}, marching cubes {:.0}, merge {:.0}, normals {:.0}), {} triangles, deterministic {}{peer}",
                f.frame,
                f.particles,
                f.ours_ms,
                f.ours_timings.density_map,
                f.ours_timings.marching_cubes,
                f.ours_timings.merge,
                f.ours_timings.smoothing_and_normals,
                f.ours_triangles,
                f.ours_deterministic
            )
        })
        .collect()
}

/// `hysph bench sampling`: one mesh boundary sampled at the scene's spacing, without the cache.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SamplingFigures {
    /// The scene key, e.g. `boundaries[0]`.
    pub key: String,
    pub mesh: String,
    pub triangles: usize,
    /// Surface area after scaling, m².
    pub area_m2: f64,
    pub particle_radius: f64,
    pub samples: usize,
    /// Best of the repeats: read the OBJ, scale, Poisson-disk sample, Akinci volumes, ms.
    pub best_ms: f64,
    /// Every repeat gave the same samples and volumes.
    pub deterministic: bool,
}

/// Times the sampling of every distinct mesh boundary (file and scale) of `scene`, `repeats` times.
pub fn sampling(scene: &LoadedScene, repeats: usize) -> anyhow::Result<Vec<SamplingFigures>> {
    use crate::scene::geometry::{sample_local, SAMPLE_DISTANCE};
    let r = scene.scene.simulation.particle_radius;
    let kernel = crate::sph::kernel::CubicSpline::new(scene.sim_config()?.support);
    let mut seen = Vec::new();
    let mut figs = Vec::new();
    for m in scene.boundary_meshes()? {
        let id = (m.obj.digest, m.placement.scale.to_array().map(f64::to_bits));
        if seen.contains(&id) {
            continue;
        }
        seen.push(id);
        let (mut best, mut results) = (f64::INFINITY, Vec::new());
        for _ in 0..repeats.max(1) {
            let t = Instant::now();
            let mesh = crate::geometry::obj::load(&m.file)?
                .mesh
                .scaled(m.placement.scale);
            let s = sample_local(&mesh, SAMPLE_DISTANCE * 2.0 * r, &kernel);
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
            results.push(s);
        }
        let scaled = m.obj.mesh.scaled(m.placement.scale);
        figs.push(SamplingFigures {
            key: m.key.clone(),
            mesh: m
                .file
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned(),
            triangles: scaled.triangles.len(),
            area_m2: scaled.area(),
            particle_radius: r,
            samples: results[0].x.len(),
            best_ms: best,
            deterministic: results.windows(2).all(|w| w[0] == w[1]),
        });
    }
    Ok(figs)
}

/// One line per sampled mesh.
pub fn sampling_lines(figs: &[SamplingFigures]) -> Vec<String> {
    figs.iter()
        .map(|f| {
            format!(
                "{} {}: {} triangles, {:.3} m², r = {} m: {} samples in {:.0} ms (best), deterministic {}",
                f.key,
                f.mesh,
                f.triangles,
                f.area_m2,
                f.particle_radius,
                f.samples,
                f.best_ms,
                f.deterministic
            )
        })
        .collect()
}

/// Replaces (or appends) the section between `<!-- bench:NAME -->` and `<!-- /bench:NAME -->` of the report
/// text, so each bench refreshes its own part of docs/benchmarks.md.
pub fn replace_section(report: &str, name: &str, body: &str) -> String {
    let (open, close) = (
        format!("<!-- bench:{name} -->"),
        format!("<!-- /bench:{name} -->"),
    );
    let block = format!("{open}\n{body}{close}\n");
    match (report.find(&open), report.find(&close)) {
        (Some(a), Some(b)) if b > a => {
            format!(
                "{}{block}{}",
                &report[..a],
                report[b + close.len()..].trim_start_matches('\n')
            )
        }
        _ => {
            let mut s = report.to_string();
            if !s.is_empty() && !s.ends_with("\n\n") {
                s.push('\n');
            }
            s.push_str(&block);
            s
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_are_replaced_in_place_or_appended() {
        let r = replace_section("# B\n", "a", "one\n");
        assert_eq!(r, "# B\n\n<!-- bench:a -->\none\n<!-- /bench:a -->\n");
        let r = replace_section(&r, "b", "two\n");
        let r = replace_section(&r, "a", "uno\n");
        assert!(r.contains("uno") && !r.contains("one") && r.contains("two"));
        assert!(r.find("uno").unwrap() < r.find("two").unwrap());
    }
}
