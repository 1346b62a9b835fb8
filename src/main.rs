//! The `hysph` command line: one subcommand per stage, `run` for all of them, and `bench`.

use anyhow::Context;
use clap::{Parser, Subcommand};
use hysph::pipeline::frames::{self, FrameRange, FrameStage};
use hysph::pipeline::progress::{LogFormat, Reporter};
use hysph::{
    bench, pipeline::cache, pipeline::export, pipeline::reconstruct, pipeline::simulate, scene,
};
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

/// A scene, its cache root and a frame range: the arguments of every per-frame stage.
#[derive(clap::Args)]
struct StageArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Cache root folder.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Only these frames, e.g. 10-20 or 7 (frames count from 1 at t = 0); for farm tasks.
    #[arg(long, value_parser = FrameRange::parse)]
    frames: Option<FrameRange>,
}

#[derive(Subcommand)]
enum Command {
    /// Run every stage of the pipeline for a scene (import, simulate, reconstruct, export, preview) into OUT/<scene name>/.
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Cache root folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Export stage (after simulate, run or resumed first if needed): OpenVDB volumes OUT/<scene>/vdb/fluid_0001.vdb … (level set `surface`, fog `density`, `velocity`, `vorticity`).
    Export(StageArgs),
    /// Preview stage (after simulate, run or resumed first if needed): particle pictures OUT/<scene>/preview/frame_0001.png … coloured by speed, then contact_sheet.png and plots of stats.csv.
    Preview(StageArgs),
    /// Surface stage (after simulate, which it runs or resumes first if needed): water meshes OUT/<scene>/surface/surface_0001.ply … by marching cubes.
    Reconstruct(StageArgs),
    /// Import stage: the scene's particles at t = 0, OUT/<scene>/import/fluid.bin and boundary.bin (the simulation runs it too).
    Import {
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
    /// Write the generated meshes (lighthouse, hemisphere, Wigley hull, spar buoy) as OBJ files.
    Assets {
        /// Folder for the .obj files.
        #[arg(long, default_value = "assets/meshes")]
        out: PathBuf,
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
    /// Run a scene with several turbulence models (each into OUT/<scene>-<variant>/) and write the comparison
    /// (energy, enstrophy and mean |ω| plots, a picture of the same frame per variant, a table) into a report.
    Compare {
        #[command(flatten)]
        scene: SceneArgs,
        /// Turbulence models to compare, in order.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "none,vorticity_confinement,micropolar"
        )]
        turbulence: Vec<String>,
        /// Micropolar ν_t values: one micropolar run each.
        #[arg(long, value_delimiter = ',', default_value = "0.5")]
        transfer: Vec<f64>,
        /// Cache root of the runs.
        #[arg(long, default_value = "out/compare")]
        out: PathBuf,
        /// Markdown report (its section for this scene is replaced); pictures go beside it in a folder of
        /// the same name.
        #[arg(long, default_value = "docs/turbulence.md")]
        report: PathBuf,
        /// Time of the pictured frame, s (default: the last frame).
        #[arg(long)]
        picture_time: Option<f64>,
        /// Picture width and height, pixels.
        #[arg(long, value_delimiter = 'x', default_value = "320x180")]
        picture_size: Vec<u32>,
    },
    /// Benchmarks, written to docs/benchmarks.md: `solvers` (default) runs a dam break with each solver (each in a
    /// child process; --scene assets/scenes/dam_break_59k_lighthouses.toml for the paper's Figure 1d); `reconstruct`
    /// times our surface reconstruction against the splashsurf CLI on dam-break frames; `sampling` times the
    /// Poisson-disk sampling of a scene's mesh boundaries (default: the two-lighthouse dam break).
    Bench {
        /// What to benchmark.
        #[arg(value_enum, default_value = "solvers")]
        what: BenchKind,
        /// Scene to run (solvers), or scenes whose frame at --end-time is reconstructed (reconstruct; default the
        /// 59K and 205K dam breaks).
        #[arg(long)]
        scene: Vec<PathBuf>,
        /// Simulated seconds per solver (solvers), or the time of the reconstructed frame (reconstruct).
        #[arg(long, default_value_t = 0.5)]
        end_time: f64,
        /// Cache root for the simulated frames of `reconstruct`.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// Solvers to compare, in order; `SOLVER+MODEL` adds a turbulence model (e.g. hysph+micropolar).
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "dfsph,hysph,hysph+vorticity_confinement,hysph+micropolar"
        )]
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
        /// solvers: also run the scene in this peer simulator, after our solvers, and compare (boxes and static
        /// meshes only; install it with `bash pipeline/peers/setup.sh`). Its files go to OUT/peer.
        #[arg(long, value_enum)]
        peer: Option<Peer>,
    },
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Peer {
    /// SPlisHSPlasH's DFSPH with its volume-map boundaries (the PyPI package pysplishsplash).
    Splishsplash,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum BenchKind {
    Solvers,
    Reconstruct,
    Sampling,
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
        /// Frames per array task of the per-frame stages (surface).
        #[arg(long, default_value_t = 10)]
        frames_per_task: usize,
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
        Command::Import { scene, out } => {
            let loaded = scene::load(&scene.scene, &scene.sets)?;
            let i = hysph::pipeline::import::ensure(&loaded, &out)?;
            let resolved = out.join(&loaded.name).join("scene.resolved.toml");
            hysph::io::atomic::write_bytes(&resolved, loaded.resolved_toml()?.as_bytes())
                .with_context(|| format!("cannot write {}", resolved.display()))?;
            println!(
                "import: {} fluid and {} boundary particles in {} ({})",
                i.particles.fluid_x.len(),
                i.particles.boundary.x.len(),
                out.join(&loaded.name)
                    .join(hysph::pipeline::import::STAGE)
                    .display(),
                if i.cached { "from the cache" } else { "made" }
            );
            Ok(())
        }
        Command::Simulate { scene, out } => {
            let loaded = scene::load(&scene.scene, &scene.sets)?;
            print_warnings(&loaded);
            simulate_stage(&loaded, &out, log)
        }
        Command::Run { scene, out } => {
            let loaded = scene::load(&scene.scene, &scene.sets)?;
            print_warnings(&loaded);
            run_all(&loaded, &out, log)
        }
        Command::Reconstruct(a) => stage_command(&reconstruct::Surface, a, log),
        Command::Export(a) => stage_command(&export::Export, a, log),
        Command::Preview(a) => stage_command(&hysph::pipeline::preview::Preview, a, log),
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
                    frames_per_task,
                },
        } => {
            let batch = hysph::pipeline::batch::load(&jobs, out.as_deref())?;
            let scripts = scripts.unwrap_or_else(|| batch.out.join("slurm"));
            let exe = std::env::current_exe()?;
            let opt = hysph::pipeline::farm::SlurmOptions {
                cpus_per_task,
                partition,
                time_limit: time,
                frames_per_task,
            };
            for f in hysph::pipeline::farm::write_slurm(&batch, &exe, &scripts, &opt)? {
                println!("wrote {}", f.display());
            }
            Ok(())
        }
        Command::Assets { out } => {
            for p in hysph::geometry::assets::write_all(&out)
                .with_context(|| format!("cannot write the meshes into {}", out.display()))?
            {
                println!("wrote {}", p.display());
            }
            Ok(())
        }
        Command::Status { dir } => cache::status(&dir),
        Command::Verify { dir } => cache::verify(&dir),
        Command::Clean { dir, stage } => cache::clean(&dir, stage.as_deref()),
        Command::Compare {
            scene,
            turbulence,
            transfer,
            out,
            report,
            picture_time,
            picture_size,
        } => {
            anyhow::ensure!(
                picture_size.len() == 2 && picture_size.iter().all(|&p| (16..=8192).contains(&p)),
                "--picture-size {}: expected WIDTHxHEIGHT, each 16 to 8192",
                picture_size
                    .iter()
                    .map(|p| p.to_string())
                    .collect::<Vec<_>>()
                    .join("x")
            );
            anyhow::ensure!(
                transfer.iter().all(|t| t.is_finite()),
                "--transfer: every ν_t must be a finite number"
            );
            let kinds = hysph::compare::parse_kinds(&turbulence)?;
            let variants = hysph::compare::Variant::list(&kinds, &transfer);
            let options = hysph::compare::Options {
                scene: &scene.scene,
                sets: &scene.sets,
                variants: &variants,
                out: &out,
                report: &report,
                picture_time,
                picture_size: (picture_size[0], picture_size[1]),
            };
            let (_, lines) = hysph::compare::run(&options, |label, p| {
                if log == LogFormat::Text {
                    eprintln!(
                        "[compare] {label}: frame {}/{} t = {:.3} s ({:.0} s)",
                        p.frame, p.frames, p.time, p.wall_seconds
                    );
                }
            })?;
            for l in &lines {
                println!("{l}");
            }
            eprintln!("[compare] wrote {}", report.display());
            Ok(())
        }
        Command::Check { scene } => {
            let loaded = scene::load(&scene.scene, &scene.sets)?;
            loaded.check_meshes()?;
            print_warnings(&loaded);
            print!("{}", loaded.resolved_toml()?);
            Ok(())
        }
        Command::Bench {
            what,
            scene,
            end_time,
            out,
            solvers,
            report,
            sets,
            child,
            peer,
        } => {
            let first = || {
                scene
                    .first()
                    .cloned()
                    .unwrap_or_else(|| "assets/scenes/dam_break_59k.toml".into())
            };
            match (what, child) {
                (BenchKind::Solvers, true) => bench_child(&first(), end_time, &solvers, &sets),
                (BenchKind::Solvers, false) => {
                    let peer = peer.map(|Peer::Splishsplash| out.join("peer"));
                    bench_command(
                        &first(),
                        end_time,
                        &solvers,
                        &report,
                        &sets,
                        peer.as_deref(),
                    )
                }
                (BenchKind::Sampling, _) => {
                    let file = scene
                        .first()
                        .cloned()
                        .unwrap_or_else(|| "assets/scenes/dam_break_59k_lighthouses.toml".into());
                    bench_sampling(&file, &report, &sets)
                }
                (BenchKind::Reconstruct, _) => {
                    let scenes = match scene.is_empty() {
                        true => vec![
                            "assets/scenes/dam_break_59k.toml".into(),
                            "assets/scenes/dam_break_205k.toml".into(),
                        ],
                        false => scene,
                    };
                    bench_reconstruct(&scenes, end_time, &out, &report, &sets, log)
                }
            }
        }
    }
}

/// Every stage in order, each reusing what the cache holds.
fn run_all(loaded: &scene::LoadedScene, out: &Path, log: LogFormat) -> anyhow::Result<()> {
    simulate_stage(loaded, out, log)?;
    for stage in hysph::pipeline::cache::frame_stages() {
        per_frame_stage(stage, loaded, out, None, log)?;
    }
    Ok(())
}

/// The scene's warnings ([`scene::LoadedScene::warnings`]) on stderr.
fn print_warnings(loaded: &scene::LoadedScene) {
    for w in loaded.warnings() {
        eprintln!("warning: {w}");
    }
}

/// `hysph reconstruct|export|preview`.
fn stage_command(stage: &dyn FrameStage, a: StageArgs, log: LogFormat) -> anyhow::Result<()> {
    let loaded = scene::load(&a.scene.scene, &a.scene.sets)?;
    frame_stage(stage, &loaded, &a.out, a.frames, log)
}

/// A per-frame stage on `frames` (default all), after making sure the simulation is complete and valid.
fn frame_stage(
    stage: &dyn FrameStage,
    loaded: &scene::LoadedScene,
    out: &Path,
    frames: Option<FrameRange>,
    log: LogFormat,
) -> anyhow::Result<()> {
    simulate_stage(loaded, out, log)?;
    per_frame_stage(stage, loaded, out, frames, log)
}

/// A per-frame stage on `frames` of a simulation already made.
fn per_frame_stage(
    stage: &dyn FrameStage,
    loaded: &scene::LoadedScene,
    out: &Path,
    frames: Option<FrameRange>,
    log: LogFormat,
) -> anyhow::Result<()> {
    let sim_dir = out.join(&loaded.name).join(simulate::STAGE);
    let mut reporter = Reporter::new(stage.name(), log);
    let summary = frames::run(
        stage,
        loaded,
        out,
        &sim_dir,
        &simulate::cache_key(loaded),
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

/// A stage's summary line on stdout: as it is, or as `{"stage", "done"}` JSON. A closed pipe (`| head`) is
/// not an error of the run.
fn print_done(stage: &str, line: String, log: LogFormat) {
    let text = match log {
        LogFormat::Text => line,
        LogFormat::Json => serde_json::json!({ "stage": stage, "done": line }).to_string(),
    };
    let _ = writeln!(std::io::stdout(), "{text}");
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
    print_done(simulate::STAGE, line, log);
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
        if let Err(e) = run_all(&v.scene, &batch.out, log) {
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

/// The figure lines as a fenced block for the report.
fn figure_block(lines: &[String]) -> String {
    format!("\nFigure lines:\n\n```\n{}\n```\n", lines.join("\n"))
}

/// Replaces one bench's section of the report (creating the file with its heading if needed).
fn write_report_section(report: &Path, name: &str, body: &str) -> anyhow::Result<()> {
    const HEAD: &str = "# Benchmarks\n\nWritten by `hysph bench` (each section by its own bench; re-run it to refresh). Ratios are measured in\none run; absolute times on shared machines are noisy.\n\n";
    let old = std::fs::read_to_string(report).unwrap_or_else(|_| HEAD.to_string());
    let new = bench::replace_section(&old, name, body);
    if let Some(parent) = report.parent() {
        std::fs::create_dir_all(parent)?;
    }
    hysph::io::atomic::write_bytes(report, new.as_bytes())
        .with_context(|| format!("cannot write {}", report.display()))?;
    eprintln!("[bench] wrote the {name} section of {}", report.display());
    Ok(())
}

/// `hysph bench sampling`: the scene's mesh boundaries sampled five times each, without the cache.
fn bench_sampling(file: &Path, report: &Path, sets: &[String]) -> anyhow::Result<()> {
    let loaded = scene::load(file, sets)?;
    let figs = bench::sampling(&loaded, 5)?;
    let lines = bench::sampling_lines(&figs);
    for l in &lines {
        println!("{l}");
    }
    if report != Path::new("-") {
        let threads = rayon::current_num_threads();
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        let load = std::fs::read_to_string("/proc/loadavg")
            .ok()
            .and_then(|l| l.split_whitespace().next().map(str::to_string))
            .unwrap_or_else(|| "unknown".into());
        let mut md = format!(
            "## Mesh boundary sampling: {}\n\nMachine: {cores} cores, {threads} worker threads, load average {load}. Poisson-disk samples at {} × 2r with their \
             Akinci volumes,\nfrom reading the OBJ on, without the sample cache; best of 5.\n\n\
             | boundary | mesh | triangles | area m² | r m | samples | ms | deterministic |\n\
             |---|---|---|---|---|---|---|---|\n",
            file.display(),
            hysph::scene::geometry::SAMPLE_DISTANCE
        );
        for f in &figs {
            md.push_str(&format!(
                "| {} | {} | {} | {:.3} | {} | {} | {:.0} | {} |\n",
                f.key,
                f.mesh,
                f.triangles,
                f.area_m2,
                f.particle_radius,
                f.samples,
                f.best_ms,
                f.deterministic
            ));
        }
        md.push_str(&figure_block(&lines));
        write_report_section(report, "sampling", &md)?;
    }
    Ok(())
}

/// `hysph bench reconstruct`: simulate each scene to `time` (cached under `out`), then time our
/// reconstruction of that frame against splashsurf's.
fn bench_reconstruct(
    scenes: &[PathBuf],
    time: f64,
    out: &Path,
    report: &Path,
    sets: &[String],
    log: LogFormat,
) -> anyhow::Result<()> {
    let mut figs = Vec::new();
    let mut params = None;
    for path in scenes {
        let mut all = sets.to_vec();
        all.push(format!("simulation.end_time={time}"));
        all.push(format!("simulation.fps={}", 1.0 / time));
        // The same work as splashsurf's defaults: no mesh smoothing.
        all.insert(0, "surface.smoothing_iterations=0".into());
        let loaded = scene::load(path, &all)?;
        simulate_stage(&loaded, out, log)?;
        let frame = out
            .join(&loaded.name)
            .join(simulate::STAGE)
            .join(simulate::frame_name(2));
        let radius = loaded.scene.simulation.particle_radius as f32;
        let work = out.join(&loaded.name).join("bench-surface");
        eprintln!("[bench] reconstructing {} …", frame.display());
        let p = loaded.scene.surface.clone();
        figs.push(bench::reconstruct_frame(&frame, radius, &p, 3, &work)?);
        params = Some(p);
    }
    let lines = bench::surface_lines(&figs);
    for l in &lines {
        println!("{l}");
    }
    if report != Path::new("-") {
        let p = params.unwrap_or_default();
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        let mut md = format!(
            "## Surface reconstruction: ours against the splashsurf CLI\n\nMachine: {cores} cores. The dam-break frame at t = {time} s of each scene; cube size {} r, smoothing length {} r\n(kernel support {} r) for both, no mesh smoothing; iso {} for ours (our field is 1/2 at a flat surface), 0.6 for\nsplashsurf (its documented choice for its field). Times are the best of 3 and include reading the particles and writing the PLY\n(splashsurf: the whole process).\n\n| frame | particles | ours ms | ours triangles | ours deterministic | splashsurf ms | splashsurf triangles | splashsurf deterministic | ours / splashsurf |\n|---|---|---|---|---|---|---|---|---|\n",
            p.cube_size, p.smoothing_length, 2.0 * p.smoothing_length, p.iso
        );
        for f in &figs {
            let opt = |v: Option<String>| v.unwrap_or_else(|| "–".into());
            md.push_str(&format!(
                "| {} | {} | {:.0} | {} | {} | {} | {} | {} | {} |\n",
                f.frame,
                f.particles,
                f.ours_ms,
                f.ours_triangles,
                f.ours_deterministic,
                opt(f.splashsurf_ms.map(|v| format!("{v:.0}"))),
                opt(f.splashsurf_triangles.map(|v| v.to_string())),
                opt(f.splashsurf_deterministic.map(|v| v.to_string())),
                opt(f.splashsurf_ms.map(|v| format!("{:.2}", f.ours_ms / v))),
            ));
        }
        md.push_str(&figure_block(&lines));
        write_report_section(report, "reconstruct", &md)?;
    }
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
    // `hysph+micropolar`: a solver with a turbulence model.
    let (name, model) = match solver.split_once('+') {
        Some((s, m)) => (s, Some(m)),
        None => (solver.as_str(), None),
    };
    all.push(format!("simulation.solver={name}"));
    if let Some(m) = model {
        all.push(format!("simulation.turbulence={m}"));
    }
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
    let f = bench::SolverFigures {
        solver: solver.clone(),
        ..f
    };
    println!("{}", serde_json::to_string(&f)?);
    Ok(())
}

fn bench_command(
    scene: &Path,
    end_time: f64,
    solvers: &[String],
    report: &Path,
    sets: &[String],
    peer_work: Option<&Path>,
) -> anyhow::Result<()> {
    // The bench's time step is the CFL step alone, SPlisHSPlasH's default (cflMethod 1), which the issue's
    // figures use; `--set simulation.time_step=cfl_iterations` benches the scenes' default instead.
    let user_sets = sets;
    let sets = &[vec!["simulation.time_step=cfl".to_string()], sets.to_vec()].concat();
    // The peer's scene and installation are checked before any run, so a bench that cannot compare stops
    // at once.
    let peer = match peer_work {
        Some(work) => {
            let mut all = sets.to_vec();
            all.push(format!("simulation.end_time={end_time}"));
            let loaded = scene::load(scene, &all)?;
            let spec = hysph::peer::PeerSpec::of(&loaded.scene, rayon::current_num_threads())
                .with_context(|| format!("--peer with {}", scene.display()))?;
            let python = hysph::peer::python();
            let script = hysph::peer::prepare(&python, work)?;
            Some((spec, python, script, work))
        }
        None => None,
    };
    // Each solver in a child process of its own, one after the other: the same binary, scene and machine,
    // and a peak-memory figure that no earlier run inflates.
    let exe = std::env::current_exe()?;
    let mut figs = Vec::new();
    for solver in solvers {
        let mut cmd = std::process::Command::new(&exe);
        // The child runs on this process's worker count (`--threads` or RAYON_NUM_THREADS), not its own
        // default.
        cmd.args(["bench", "--child", "--scene"]).arg(scene).args([
            "--end-time",
            &end_time.to_string(),
            "--solvers",
            solver,
            "--threads",
            &rayon::current_num_threads().to_string(),
        ]);
        for s in sets {
            cmd.args(["--set", s]);
        }
        let out = cmd.stderr(std::process::Stdio::inherit()).output()?;
        anyhow::ensure!(out.status.success(), "bench run with {solver} failed");
        let f: bench::SolverFigures =
            serde_json::from_slice(&out.stdout).context("bench child output")?;
        anyhow::ensure!(
            f.threads == rayon::current_num_threads(),
            "bench run with {solver} ran on {} worker threads, not {}",
            f.threads,
            rayon::current_num_threads()
        );
        figs.push(f);
    }
    // A failed peer run still leaves our rows written (the bench then fails with its error).
    let mut peer_error = None;
    let peer_figs = match peer {
        Some((spec, python, script, work)) => {
            eprintln!(
                "[bench] {} in SPlisHSPlasH for {end_time} s …",
                scene.display()
            );
            match hysph::peer::run(&python, &script, &spec, work) {
                Ok(f) => Some(f),
                Err(e) => {
                    peer_error = Some(e);
                    None
                }
            }
        }
        None => None,
    };
    let mut lines = bench::figure_lines(&figs);
    if let Some(p) = &peer_figs {
        lines.extend(bench::peer_lines(&figs, p));
    }
    for l in &lines {
        println!("{l}");
    }
    if report != Path::new("-") {
        let cores = std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1);
        // Each child's own count was checked against this one above.
        let threads = rayon::current_num_threads();
        let mut md = String::new();
        md.push_str(&format!(
            "## Solvers: {} for {end_time} simulated seconds\n\nMachine: {cores} cores, {threads} worker threads. Settings as SPlisHSPlasH's defaults: CFL Δt = 0.4 · 0.5 · 2r / v_max\n(`time_step = \"cfl\"`), at most 5 ms; η_ρ = 0.01 %, η_div = 0.1 %; 2 to 100 iterations. Each solver runs in a child process of its own, one\nafter the other, so peak memory is its own.\n\n",
            scene.display()
        ));
        if !user_sets.is_empty() {
            let shown: Vec<String> = user_sets.iter().map(|s| format!("`--set {s}`")).collect();
            md.push_str(&format!(
                "Overrides for every run: {}.\n\n",
                shown.join(" ")
            ));
        }
        md.push_str(&bench::table(&figs));
        if let Some(p) = &peer_figs {
            md.push_str(&bench::peer_table(p));
        }
        md.push_str(&figure_block(&lines));
        // The default scene without overrides keeps the `solvers` section; another scene, or the same
        // with overrides, gets a section of its own.
        let stem = scene.file_stem().unwrap_or_default().to_string_lossy();
        let mut section = match stem.as_ref() {
            "dam_break_59k" => "solvers".to_string(),
            s => format!("solvers-{s}"),
        };
        for s in user_sets {
            section.push('+');
            section.push_str(s);
        }
        write_report_section(report, &section, &md)?;
    }
    match peer_error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
