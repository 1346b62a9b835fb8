//! `hysph bench solvers`: a scene (the dam break) run with each solver, each in a child process of its own,
//! optionally also in a peer simulator ([`super::peer`]); figures printed and written to docs/benchmarks.md.
//! Speed is compared as ratios measured in one run (absolute times on shared 2-core machines are noisy).

use super::peer::{self, PeerFigures};
use super::report::{self, Table};
use crate::scene::{self, LoadedScene};
use crate::sph::{Simulation, StepStats};
use anyhow::Context;
use std::path::Path;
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
    /// The actual average density error, the mean over steps 2..N of the error of the densities at the
    /// step's start (what solves 1..N−1 left), percent; SPlisHSPlasH's row is measured the same way.
    pub avg_density_error_pct: f64,
    /// Mean over steps of the solver's own estimate when it stopped (`PressureReport::estimate`), percent.
    pub solver_density_error_pct: f64,
    pub avg_divergence_error_pct: f64,
    /// Mean over steps of the fluid and boundary neighbours of a fluid particle (itself not counted).
    pub avg_neighbours: f64,
    /// The same, fluid neighbours alone.
    pub avg_fluid_neighbours: f64,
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
    progress: impl FnMut(&StepStats),
) -> anyhow::Result<SolverFigures> {
    run_solver_sampled(scene, progress, None, |_| {})
}

/// [`run_solver`] that also calls `sample` at t = 0 and at every frame time k/fps up to the end time, the
/// steps ending on them as the sim stage's do (the sampling's time is in the wall time).
pub fn run_solver_frames(
    scene: &LoadedScene,
    progress: impl FnMut(&StepStats),
    sample: impl FnMut(&Simulation),
) -> anyhow::Result<SolverFigures> {
    run_solver_sampled(scene, progress, Some(scene.scene.simulation.fps), sample)
}

fn run_solver_sampled(
    scene: &LoadedScene,
    mut progress: impl FnMut(&StepStats),
    fps: Option<f64>,
    mut sample: impl FnMut(&Simulation),
) -> anyhow::Result<SolverFigures> {
    reset_peak_memory();
    let start = Instant::now();
    let mut sim: Simulation = scene.build()?;
    let end = scene.scene.simulation.end_time;
    let mut stats = Vec::new();
    // The next frame time (k/fps); the end time when there are no frames.
    let mut frame = 0u32;
    let mut next = fps.map_or(end, |_| 0.0);
    loop {
        if let Some(fps) = fps {
            if sim.time >= next - 1e-9 {
                sample(&sim);
                frame += 1;
                next = f64::from(frame) / fps;
            }
        }
        if end - sim.time <= 1e-9 {
            break;
        }
        let st = sim.step(next.min(end) - sim.time)?;
        progress(&st);
        stats.push(st);
    }
    let wall = start.elapsed().as_secs_f64();
    let solved = &stats[1.min(stats.len())..];
    let actual =
        solved.iter().map(|s| s.density_error.avg).sum::<f64>() / solved.len().max(1) as f64;
    let n = stats.len().max(1) as f64;
    let fluid = sim.fluid.len().max(1) as f64;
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
        avg_density_error_pct: 100.0 * actual,
        solver_density_error_pct: mean(&|s| 100.0 * s.pressure.estimate.avg),
        avg_divergence_error_pct: mean(&|s| 100.0 * s.divergence.estimate.avg),
        avg_neighbours: mean(&|s| s.neighbours as f64) / fluid,
        avg_fluid_neighbours: mean(&|s| s.fluid_neighbours as f64) / fluid,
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

/// The figure table in Markdown, one row per solver, then the mean time of each phase per step.
pub fn table(figs: &[SolverFigures]) -> String {
    let mut t = Table::new(&[
        "solver",
        "particles",
        "steps",
        "avg Δt ms",
        "density iters",
        "divergence iters",
        "neighbours (fluid)",
        "avg density error % (actual)",
        "solver's own estimate %",
        "ms/step",
        "s per simulated s",
        "peak MB",
    ]);
    for f in figs {
        t.row(&[
            f.solver.clone(),
            f.particles.to_string(),
            f.steps.to_string(),
            format!("{:.3}", f.avg_dt_ms),
            format!("{:.2}", f.avg_density_iterations),
            format!("{:.2}", f.avg_divergence_iterations),
            format!("{:.1} ({:.1})", f.avg_neighbours, f.avg_fluid_neighbours),
            format!("{:.4}", f.avg_density_error_pct),
            format!("{:.4}", f.solver_density_error_pct),
            format!("{:.1}", f.ms_per_step),
            format!("{:.1}", f.s_per_simulated_second),
            format!("{:.0}", f.peak_memory_mb),
        ]);
    }
    let mut phases = Table::new(&[
        "solver",
        "neighbours",
        "density + α",
        "divergence-free",
        "forces + Δt",
        "pressure",
    ]);
    for f in figs {
        let mut row = vec![f.solver.clone()];
        row.extend(f.phase_ms.iter().map(|ms| format!("{ms:.2}")));
        phases.row(&row);
    }
    format!(
        "{}\nMean ms per step by phase:\n\n{}",
        t.finish(),
        phases.finish()
    )
}

/// The plain-text figure lines `hysph bench` prints (and that closing notes quote).
pub fn figure_lines(figs: &[SolverFigures]) -> Vec<String> {
    let mut lines: Vec<String> = figs
        .iter()
        .map(|f| {
            format!(
                "{}: {} particles, {} steps, avg dt {:.3} ms, \
                 iterations {:.2} density + {:.2} divergence, \
                 {:.1} neighbours ({:.1} fluid), avg density error {:.4} % (solver's estimate {:.4} %), \
                 {:.1} ms/step, {:.1} s per simulated s, peak {:.0} MB",
                f.solver,
                f.particles,
                f.steps,
                f.avg_dt_ms,
                f.avg_density_iterations,
                f.avg_divergence_iterations,
                f.avg_neighbours,
                f.avg_fluid_neighbours,
                f.avg_density_error_pct,
                f.solver_density_error_pct,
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
    // Guided rows against the same solver without the scene's guide (`SOLVER-guide`).
    for u in figs {
        if let Some(g) =
            (u.solver.strip_suffix(UNGUIDED)).and_then(|b| figs.iter().find(|f| f.solver == b))
        {
            lines.push(format!(
                "overhead of the guide on {}: {:.2} per step ({:+.1} %), forces phase {:.2} → {:.2} ms",
                g.solver,
                g.ms_per_step / u.ms_per_step,
                100.0 * (g.ms_per_step / u.ms_per_step - 1.0),
                u.phase_ms[3],
                g.phase_ms[3]
            ));
        }
    }
    // Turbulence rows `SOLVER+MODEL` against the same solver without a model.
    for t in figs {
        if let Some((base, model)) = t.solver.split_once('+') {
            if let Some(b) = figs.iter().find(|f| f.solver == base) {
                let extra = b.phase_ms[3];
                lines.push(format!(
                    "overhead of {model} on {base}: {:.2} per step ({:+.1} %), \
                     forces phase {:.2} → {:.2} ms",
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
pub fn peer_lines(figs: &[SolverFigures], p: &PeerFigures) -> Vec<String> {
    let mut lines = vec![format!(
        "{} dfsph: {} particles, {} steps, avg dt {:.3} ms, \
         iterations {:.2} density + {:.2} divergence, {:.1} fluid neighbours, \
         avg density error {:.4} % (actual), {:.1} ms/step (neighbour search {:.1}), \
         {:.1} s per simulated s, peak {:.0} MB (with its Python)",
        p.peer,
        p.particles,
        p.steps,
        p.avg_dt_ms,
        p.avg_density_iterations,
        p.avg_divergence_iterations,
        p.avg_fluid_neighbours,
        p.avg_density_error_pct,
        p.ms_per_step,
        p.neighbour_ms_per_step,
        p.s_per_simulated_second,
        p.peak_memory_mb
    )];
    for ours in ["hysph", "dfsph"] {
        if let Some(f) = figs.iter().find(|f| f.solver == ours) {
            lines.push(format!(
                "ratio {ours}/SPlisHSPlasH: {:.2} wall per simulated second, {:.2} per step, \
                 {:.2} actual density error, {:.2} fluid neighbours",
                f.s_per_simulated_second / p.s_per_simulated_second,
                f.ms_per_step / p.ms_per_step,
                f.avg_density_error_pct / p.avg_density_error_pct,
                f.avg_fluid_neighbours / p.avg_fluid_neighbours
            ));
        }
    }
    lines
}

/// The peer's row, under the solver table.
pub fn peer_table(p: &PeerFigures) -> String {
    let mut t = Table::new(&[
        "peer",
        "particles",
        "steps",
        "avg Δt ms",
        "density iters",
        "divergence iters",
        "fluid neighbours",
        "avg density error % (actual)",
        "neighbour search ms/step",
        "ms/step",
        "s per simulated s",
        "peak MB",
    ]);
    t.row(&[
        format!("{} dfsph", p.peer),
        p.particles.to_string(),
        p.steps.to_string(),
        format!("{:.3}", p.avg_dt_ms),
        format!("{:.2}", p.avg_density_iterations),
        format!("{:.2}", p.avg_divergence_iterations),
        format!("{:.1}", p.avg_fluid_neighbours),
        format!("{:.4}", p.avg_density_error_pct),
        format!("{:.1}", p.neighbour_ms_per_step),
        format!("{:.1}", p.ms_per_step),
        format!("{:.1}", p.s_per_simulated_second),
        format!("{:.0}", p.peak_memory_mb),
    ]);
    format!(
        "\nThe same scene in a peer simulator, in the same bench run ({} worker threads; its own step timer, \
         which leaves out building its volume maps; its density error on our measure, from its density field \
         after each step; its fluid particle volume {:.4} (2r)³, with volume-map boundaries, so its \
         neighbours are fluid ones):\n\n{}",
        p.threads,
        p.particle_volume / (8.0 * p.particle_radius.powi(3)),
        t.finish()
    )
}

/// What `hysph bench solvers` runs: the scene, for how long, with which solvers and overrides.
pub struct Bench<'a> {
    pub scene: &'a Path,
    /// Simulated seconds per solver.
    pub end_time: f64,
    /// Solvers in order; `SOLVER+MODEL` adds a turbulence model (e.g. `hysph+micropolar`).
    pub solvers: &'a [String],
    /// Overrides for every run.
    pub sets: &'a [String],
}

impl Bench<'_> {
    /// One solver's run in this process (what each child of the bench does); prints its figures as JSON
    /// for the parent.
    pub fn child(&self) -> anyhow::Result<()> {
        let (loaded, solver) = child_scene(self.scene, self.end_time, self.solvers, self.sets)?;
        let f = run_solver(&loaded, child_progress())
            .with_context(|| format!("bench run with {solver}"))?;
        let f = SolverFigures { solver, ..f };
        println!("{}", serde_json::to_string(&f)?);
        Ok(())
    }

    /// Runs each solver in a child process of its own, one after the other (the same binary, scene and
    /// machine, and a peak-memory figure that no earlier run inflates), then the peer if `peer_work` (its
    /// files' folder) is given; prints the figure lines and writes the report section (unless `report` is
    /// "-").
    pub fn run(&self, report: &Path, peer_work: Option<&Path>) -> anyhow::Result<()> {
        let (scene, end_time) = (self.scene, self.end_time);
        let sets = &bench_sets(self.sets);
        // The peer's scene and installation are checked before any run, so a bench that cannot compare
        // stops at once.
        let peer = match peer_work {
            Some(work) => Some(peer::PeerRun::prepare(scene, sets, end_time, work)?),
            None => None,
        };
        let exe = std::env::current_exe()?;
        let mut figs = Vec::new();
        for solver in self.solvers {
            figs.push(self.child_run(&exe, solver, sets)?);
        }
        // A failed peer run still leaves our rows written (the bench then fails with its error).
        let mut peer_error = None;
        let peer_figs = match peer {
            Some(p) => match p.run() {
                Ok(f) => Some(f),
                Err(e) => {
                    peer_error = Some(e);
                    None
                }
            },
            None => None,
        };
        let mut lines = figure_lines(&figs);
        if let Some(p) = &peer_figs {
            lines.extend(peer_lines(&figs, p));
        }
        for l in &lines {
            println!("{l}");
        }
        if report::wanted(report) {
            let md = self.section(&report::Machine::now(), &figs, peer_figs.as_ref(), &lines);
            report::write_bench_section(report, &self.section_name(), &md)?;
        }
        match peer_error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// One solver in a child process (`exe bench solvers --child`) with the overrides `sets`.
    fn child_run(
        &self,
        exe: &Path,
        solver: &str,
        sets: &[String],
    ) -> anyhow::Result<SolverFigures> {
        let child = Child {
            exe,
            bench: "solvers",
            scene: self.scene,
            end_time: self.end_time,
            solver,
            sets,
            args: &[],
        };
        let f: SolverFigures = child.run()?;
        check_threads(&f)?;
        Ok(f)
    }

    /// The report section: the settings, the solver table, the peer's row, the figure lines.
    fn section(
        &self,
        machine: &report::Machine,
        figs: &[SolverFigures],
        peer: Option<&PeerFigures>,
        lines: &[String],
    ) -> String {
        // Each child's own thread count was checked against this process's.
        let mut md = format!(
            "## Solvers: {} for {} simulated seconds\n\n\
             Machine: {} cores, {} worker threads. \
             Settings as SPlisHSPlasH's defaults: CFL Δt = 0.4 · 0.5 · 2r / v_max\n\
             (`time_step = \"cfl\"`), at most 5 ms; η_ρ = 0.01 %, η_div = 0.1 %; 2 to 100 iterations. \
             Each solver runs in a child process of its own, one\n\
             after the other, so peak memory is its own.\n\n",
            self.scene.display(),
            self.end_time,
            machine.cores,
            machine.threads
        );
        md.push_str(&report::overrides(self.sets));
        md.push_str(&table(figs));
        if let Some(p) = peer {
            md.push_str(&peer_table(p));
        }
        md.push_str(&report::figure_block(lines));
        md
    }

    /// The report section's name: the default scene without overrides keeps the `solvers` section;
    /// another scene, or the same with overrides, gets a section of its own.
    fn section_name(&self) -> String {
        let stem = self.scene.file_stem().unwrap_or_default().to_string_lossy();
        let base = match stem.as_ref() {
            "dam_break_59k" => "solvers".to_string(),
            s => format!("solvers-{s}"),
        };
        report::section_name(&base, self.sets)
    }
}

/// The overrides every bench run takes before the user's: the CFL step alone, SPlisHSPlasH's default
/// (cflMethod 1), which the figures use; `--set simulation.time_step=cfl_iterations` benches the
/// scenes' default instead.
pub fn bench_sets(sets: &[String]) -> Vec<String> {
    [vec!["simulation.time_step=cfl".to_string()], sets.to_vec()].concat()
}

/// The suffix of a bench solver that runs the scene without its `[guide]` (e.g. `hysph-guide`).
pub const UNGUIDED: &str = "-guide";

/// What a bench child runs: `scene` with the one solver of `solvers` (`SOLVER+MODEL` adds a turbulence
/// model, e.g. `hysph+micropolar`; `hysph/PROJECTION` sets `hysph_projection`, e.g. `hysph/paper`; a
/// last `-guide` leaves the scene's `[guide]` out, e.g. `hysph-guide`) until `end_time`, with `sets`;
/// and that solver's name.
pub fn child_scene(
    scene: &Path,
    end_time: f64,
    solvers: &[String],
    sets: &[String],
) -> anyhow::Result<(LoadedScene, String)> {
    anyhow::ensure!(solvers.len() == 1, "--child runs exactly one solver");
    let solver = &solvers[0];
    let mut all = sets.to_vec();
    let (name, unguided) = match solver.strip_suffix(UNGUIDED) {
        Some(s) => (s, true),
        None => (solver.as_str(), false),
    };
    let (name, model) = match name.split_once('+') {
        Some((s, m)) => (s, Some(m)),
        None => (name, None),
    };
    let name = match name.split_once('/') {
        Some((s, projection)) => {
            all.push(format!("simulation.hysph_projection=\"{projection}\""));
            s
        }
        None => name,
    };
    all.push(format!("simulation.solver={name}"));
    if let Some(m) = model {
        all.push(format!("simulation.turbulence={m}"));
    }
    all.push(format!("simulation.end_time={end_time}"));
    let mut loaded = scene::load(scene, &all)?;
    if unguided {
        anyhow::ensure!(
            loaded.scene.guide.is_some(),
            "{solver}: {} has no [guide] to leave out",
            scene.display()
        );
        loaded.scene.guide = None;
    }
    eprintln!("[bench] {} with {solver} for {end_time} s …", loaded.name);
    Ok((loaded, solver.clone()))
}

/// A bench child's progress on stderr, a line every 0.1 simulated s.
pub fn child_progress() -> impl FnMut(&StepStats) {
    let mut next = 0.1;
    move |st| {
        if st.time >= next {
            eprintln!("[bench]   t = {:.2} s, {} steps", st.time, st.step);
            next += 0.1;
        }
    }
}

/// One bench run in a child process: `exe bench BENCH --child` on `scene` with one solver, on this
/// process's worker count (`--threads` or RAYON_NUM_THREADS, not the child's own default), its stderr
/// passed through and its stdout one JSON value.
pub struct Child<'a> {
    pub exe: &'a Path,
    /// The bench's name on the command line (`solvers`, `waves`).
    pub bench: &'a str,
    pub scene: &'a Path,
    pub end_time: f64,
    pub solver: &'a str,
    pub sets: &'a [String],
    /// More arguments of the bench.
    pub args: &'a [String],
}

impl Child<'_> {
    /// Runs the child and reads its JSON.
    pub fn run<T: serde::de::DeserializeOwned>(&self) -> anyhow::Result<T> {
        let mut cmd = std::process::Command::new(self.exe);
        cmd.args(["bench", self.bench, "--child", "--scene"])
            .arg(self.scene)
            .args([
                "--end-time",
                &self.end_time.to_string(),
                "--solvers",
                self.solver,
                "--threads",
                &rayon::current_num_threads().to_string(),
            ])
            .args(self.args);
        for s in self.sets {
            cmd.args(["--set", s]);
        }
        let out = cmd.stderr(std::process::Stdio::inherit()).output()?;
        anyhow::ensure!(
            out.status.success(),
            "bench run with {} failed",
            self.solver
        );
        serde_json::from_slice(&out.stdout).context("bench child output")
    }
}

/// A child's figures were made on this process's worker count.
pub fn check_threads(f: &SolverFigures) -> anyhow::Result<()> {
    anyhow::ensure!(
        f.threads == rayon::current_num_threads(),
        "bench run with {} ran on {} worker threads, not {}",
        f.solver,
        f.threads,
        rayon::current_num_threads()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figs() -> Vec<SolverFigures> {
        let f = |solver: &str, k: f64| SolverFigures {
            solver: solver.into(),
            particles: 12167,
            boundary_particles: 5000,
            threads: 2,
            steps: 101,
            simulated_seconds: 0.5,
            wall_seconds: 12.345 * k,
            avg_dt_ms: 0.7123 * k,
            avg_density_iterations: 2.071 * k,
            avg_divergence_iterations: 1.0345 * k,
            avg_density_error_pct: 0.00413 * k,
            solver_density_error_pct: 0.003312 * k,
            avg_divergence_error_pct: 0.01,
            avg_neighbours: 38.61 * k,
            avg_fluid_neighbours: 30.12 * k,
            ms_per_step: 34.56 * k,
            s_per_simulated_second: 49.71 * k,
            peak_memory_mb: 42.4 * k,
            phase_ms: [8.581 * k, 5.76, 7.104, 0.2345, 12.79 * k],
        };
        vec![f("dfsph", 1.0), f("hysph", 1.1), f("hysph+micropolar", 1.3)]
    }

    /// A child's solver spec: `SOLVER/PROJECTION+MODEL` sets the solver, HYSPH's projection and the
    /// turbulence model of the scene it loads, and keeps the spec as the row's name.
    #[test]
    fn a_child_spec_sets_solver_projection_and_model() {
        use crate::sph::pressure::hysph::Projection;
        let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("assets/scenes/sloshing_box.toml");
        let (loaded, name) =
            child_scene(&scene, 0.1, &["hysph/paper+micropolar".into()], &[]).unwrap();
        let s = &loaded.scene.simulation;
        assert_eq!(name, "hysph/paper+micropolar");
        assert_eq!(s.solver, crate::sph::pressure::SolverKind::Hysph);
        assert_eq!(s.hysph_projection, Projection::Paper);
        assert_eq!(s.turbulence, crate::sph::forces::TurbulenceKind::Micropolar);
        // Without a projection the scene's (the default) stays.
        let (loaded, _) = child_scene(&scene, 0.1, &["dfsph".into()], &[]).unwrap();
        assert_eq!(loaded.scene.simulation.hysph_projection, Projection::Start);
        assert!(child_scene(&scene, 0.1, &["hysph/sideways".into()], &[]).is_err());
    }

    /// docs/benchmarks.md keeps its format: the section of fixed figures, as the bench wrote it before the
    /// lab had a table writer.
    #[test]
    fn the_report_section_keeps_its_format() {
        let peer = PeerFigures {
            peer: "SPlisHSPlasH 2.19.0 (pysplishsplash)".into(),
            particles: 59319,
            threads: 2,
            steps: 631,
            simulated_seconds: 0.5,
            avg_dt_ms: 0.7861,
            avg_density_iterations: 6.801,
            avg_divergence_iterations: 1.0234,
            ms_per_step: 109.12,
            neighbour_ms_per_step: 52.03,
            s_per_simulated_second: 138.8,
            peak_memory_mb: 95.2,
            avg_density_error_pct: 0.00612,
            avg_fluid_neighbours: 31.04,
            particle_volume: 1.5625e-5,
            particle_radius: 0.0125,
        };
        let figs = figs();
        let lines = figure_lines(&figs);
        let sets = ["simulation.solver=x".to_string(), "a=b".into()];
        let bench = Bench {
            scene: Path::new("assets/scenes/dam_break_12k.toml"),
            end_time: 0.05,
            solvers: &[],
            sets: &sets,
        };
        let machine = report::Machine {
            cores: 2,
            threads: 1,
            load: "0.50".into(),
        };
        assert_eq!(
            bench.section(&machine, &figs, Some(&peer), &lines),
            include_str!("testdata/solvers_section.md")
        );
        assert_eq!(
            bench.section_name(),
            "solvers-dam_break_12k+simulation.solver=x+a=b"
        );
    }
}
