//! The `hysph` command line: one subcommand per stage, `run` for all of them, and `bench`.

use anyhow::Context;
use clap::{Parser, Subcommand};
use hysph::pipeline::progress::{LogFormat, Reporter};
use hysph::{bench, pipeline::cache, pipeline::simulate, scene};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "hysph",
    version,
    about = "Offline SPH ocean pipeline: scene files to particle, mesh and volume caches."
)]
struct Cli {
    /// Worker threads (default: RAYON_NUM_THREADS or all cores). Results are identical on any count.
    #[arg(long, global = true)]
    threads: Option<usize>,
    /// Progress output: a bar (or a line per frame off a terminal), or one JSON object per frame on stdout.
    #[arg(long, global = true, value_enum, default_value = "text")]
    log_format: LogFormat,
    #[command(subcommand)]
    command: Command,
}

/// A scene file and its overrides.
#[derive(clap::Args)]
struct SceneArgs {
    /// Scene file (TOML), e.g. assets/scenes/dam_break_12k.toml.
    scene: PathBuf,
    /// Override a scene field by its dotted path, e.g. --set simulation.end_time=0.5 --set simulation.solver=dfsph.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Run every stage of the pipeline for a scene (so far import and simulate) into OUT/<scene name>/.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Cache root folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Simulation stage (after import): frames OUT/<scene>/sim/frame_0001.ply … (frame F at t = (F−1)/fps), stats.csv, checkpoints.
    Simulate {
        #[command(flatten)]
        scene: SceneArgs,
        /// Cache root folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Per scene and stage under a cache root: cached and valid, stale (scene or tool changed), damaged or missing.
    Status {
        /// Cache root folder (the --out of run/simulate).
        dir: PathBuf,
    },
    /// Re-hash every cached file against its manifest; exits non-zero naming each bad file.
    Verify {
        /// Cache root folder.
        dir: PathBuf,
    },
    /// Remove the kept-aside previous bakes (`sim@xxxxxxxx/`); with --stage, that stage's cache too.
    Clean {
        /// Cache root folder.
        dir: PathBuf,
        /// Also remove this stage's cache (e.g. sim).
        #[arg(long)]
        stage: Option<String>,
    },
    /// Check a scene file (and overrides) without running anything; prints the resolved scene.
    Check {
        #[command(flatten)]
        scene: SceneArgs,
    },
    /// Run every scene and parameter variant of a jobs file (docs/pipeline.md), each into its own cache folder.
    Batch {
        /// Jobs file (TOML).
        jobs: PathBuf,
        /// Cache root (default: the jobs file's `out`, else "out").
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Render-farm scripts for a jobs file.
    Farm {
        #[command(subcommand)]
        farm: Farm,
    },
    /// Benchmark: run a dam break with each solver (each in a child process), print the figures, write docs/benchmarks.md.
    Bench {
        /// Scene to run.
        #[arg(long, default_value = "assets/scenes/dam_break_59k.toml")]
        scene: PathBuf,
        /// Simulated seconds per solver.
        #[arg(long, default_value_t = 0.5)]
        end_time: f64,
        /// Solvers to compare, in order.
        #[arg(long, value_delimiter = ',', default_value = "dfsph,hysph")]
        solvers: Vec<String>,
        /// Markdown report to write ("-" for none).
        #[arg(long, default_value = "docs/benchmarks.md")]
        report: PathBuf,
        /// More overrides for every run.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Run the (single) solver here and print its figures as JSON (what each child of the bench does).
        #[arg(long, hide = true)]
        child: bool,
    },
}

#[derive(Subcommand)]
enum Farm {
    /// sbatch scripts: one requeueable simulation job per variant, and submit.sh chaining the stages.
    Slurm {
        /// Jobs file (TOML), as for `hysph batch`.
        jobs: PathBuf,
        /// Cache root the jobs write to (default: the jobs file's `out`, else "out").
        #[arg(long)]
        out: Option<PathBuf>,
        /// Where the scripts go (default: OUT/slurm).
        #[arg(long)]
        scripts: Option<PathBuf>,
        #[arg(long, default_value_t = 2)]
        cpus_per_task: u32,
        #[arg(long)]
        partition: Option<String>,
        /// Slurm time limit, e.g. 12:00:00.
        #[arg(long)]
        time: Option<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(n) = cli.threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
        {
            eprintln!("error: cannot start {n} threads: {e}");
            return ExitCode::FAILURE;
        }
    }
    match run(cli.command, cli.log_format) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command, log: LogFormat) -> anyhow::Result<()> {
    match command {
        Command::Run { scene, out } | Command::Simulate { scene, out } => {
            let loaded = scene::load(&scene.scene, &scene.sets)?;
            simulate_stage(&loaded, &out, log)
        }
        Command::Batch { jobs, out } => batch_command(&jobs, out.as_deref(), log),
        Command::Farm {
            farm:
                Farm::Slurm {
                    jobs,
                    out,
                    scripts,
                    cpus_per_task,
                    partition,
                    time,
                },
        } => {
            let batch = hysph::pipeline::batch::load(&jobs, out.as_deref())?;
            let scripts = scripts.unwrap_or_else(|| batch.out.join("slurm"));
            let exe = std::env::current_exe()?;
            let opt = hysph::pipeline::farm::SlurmOptions {
                cpus_per_task,
                partition,
                time_limit: time,
            };
            for f in hysph::pipeline::farm::write_slurm(&batch, &exe, &scripts, &opt)? {
                println!("wrote {}", f.display());
            }
            Ok(())
        }
        Command::Status { dir } => cache::status(&dir),
        Command::Verify { dir } => cache::verify(&dir),
        Command::Clean { dir, stage } => cache::clean(&dir, stage.as_deref()),
        Command::Check { scene } => {
            let loaded = scene::load(&scene.scene, &scene.sets)?;
            print!("{}", loaded.resolved_toml());
            Ok(())
        }
        Command::Bench {
            scene,
            end_time,
            solvers,
            report,
            sets,
            child,
        } => match child {
            true => bench_child(&scene, end_time, &solvers, &sets),
            false => bench_command(&scene, end_time, &solvers, &report, &sets),
        },
    }
}

fn simulate_stage(loaded: &scene::LoadedScene, out: &Path, log: LogFormat) -> anyhow::Result<()> {
    let s = &loaded.scene.simulation;
    if log == LogFormat::Text {
        eprintln!(
            "[simulate] {} with {}, {} s at {} fps",
            loaded.name,
            s.solver.name(),
            s.end_time,
            s.fps
        );
    }
    let mut reporter = Reporter::new(simulate::STAGE, log);
    let summary = simulate::run(loaded, out, |p| reporter.frame(p));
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
    let text = match log {
        LogFormat::Text => line,
        LogFormat::Json => {
            serde_json::json!({ "stage": simulate::STAGE, "done": line }).to_string()
        }
    };
    // A closed pipe (`| head`) is not an error of the run.
    let _ = writeln!(std::io::stdout(), "{text}");
    Ok(())
}

fn batch_command(jobs: &Path, out: Option<&Path>, log: LogFormat) -> anyhow::Result<()> {
    let batch = hysph::pipeline::batch::load(jobs, out)?;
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
        if let Err(e) = simulate_stage(&v.scene, &batch.out, log) {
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

/// One solver's bench run in this process; prints its figures as JSON for the parent.
fn bench_child(
    scene: &Path,
    end_time: f64,
    solvers: &[String],
    sets: &[String],
) -> anyhow::Result<()> {
    anyhow::ensure!(solvers.len() == 1, "--child runs exactly one solver");
    let solver = &solvers[0];
    let mut all = sets.to_vec();
    all.push(format!("simulation.solver={solver}"));
    all.push(format!("simulation.end_time={end_time}"));
    let loaded = scene::load(scene, &all)?;
    eprintln!("[bench] {} with {solver} for {end_time} s …", loaded.name);
    let mut next = 0.1;
    let f = bench::run_solver(&loaded, |st| {
        if st.time >= next {
            eprintln!("[bench]   t = {:.2} s, {} steps", st.time, st.step);
            next += 0.1;
        }
    })
    .with_context(|| format!("bench run with {solver}"))?;
    println!("{}", serde_json::to_string(&f)?);
    Ok(())
}

fn bench_command(
    scene: &Path,
    end_time: f64,
    solvers: &[String],
    report: &Path,
    sets: &[String],
) -> anyhow::Result<()> {
    // Each solver in a child process of its own, one after the other: the same binary, scene and machine,
    // and a peak-memory figure that no earlier run inflates.
    let exe = std::env::current_exe()?;
    let mut figs = Vec::new();
    for solver in solvers {
        let mut cmd = std::process::Command::new(&exe);
        cmd.args(["bench", "--child", "--scene"]).arg(scene).args([
            "--end-time",
            &end_time.to_string(),
            "--solvers",
            solver,
        ]);
        for s in sets {
            cmd.args(["--set", s]);
        }
        let out = cmd.stderr(std::process::Stdio::inherit()).output()?;
        anyhow::ensure!(out.status.success(), "bench run with {solver} failed");
        let f: bench::SolverFigures =
            serde_json::from_slice(&out.stdout).context("bench child output")?;
        figs.push(f);
    }
    let lines = bench::figure_lines(&figs);
    for l in &lines {
        println!("{l}");
    }
    if report != Path::new("-") {
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        let threads = rayon::current_num_threads();
        let mut md = String::new();
        md.push_str("# Benchmarks\n\nWritten by `hysph bench`; re-run it to refresh. Ratios are measured in one run (each solver in a child\nprocess of its own, one after the other, so peak memory is its own); absolute times on shared machines\nare noisy.\n\n");
        md.push_str(&format!(
            "## Solvers: {} for {end_time} simulated seconds\n\nMachine: {cores} cores, {threads} worker threads. Settings as SPlisHSPlasH's defaults: CFL Δt = 0.4 · 0.5 · 2r / v_max,\nat most 5 ms; η_ρ = 0.01 %, η_div = 0.1 %; 2 to 100 iterations.\n\n",
            scene.display()
        ));
        md.push_str(&bench::table(&figs));
        md.push_str("\nFigure lines:\n\n```\n");
        for l in &lines {
            md.push_str(l);
            md.push('\n');
        }
        md.push_str("```\n");
        if let Some(parent) = report.parent() {
            std::fs::create_dir_all(parent)?;
        }
        hysph::io::atomic::write_bytes(report, md.as_bytes())
            .with_context(|| format!("cannot write {}", report.display()))?;
        eprintln!("[bench] wrote {}", report.display());
    }
    Ok(())
}
