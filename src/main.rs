//! The `hysph` command line: one subcommand per stage, `run` for all of them, the cache commands, batches,
//! farm scripts, and the lab's `bench` and `compare`. Arguments are parsed here and each command runs in
//! its module of [`hysph::cli`].

use clap::{Parser, Subcommand};
use hysph::cli::{self, CacheArgs, FramesArgs, SceneArgs};
use hysph::pipeline::progress::LogFormat;
use hysph::pipeline::{ocean, preview, surface, vdb};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "hysph",
    version,
    about = "Offline SPH ocean pipeline: scene files to particle, mesh and volume caches."
)]
struct Cli {
    /// Worker threads (default: RAYON_NUM_THREADS or all cores). Results are identical on any count.
    #[arg(long, global = true, value_parser = thread_count)]
    threads: Option<usize>,
    /// Progress output: a bar (or a line per frame off a terminal), or one JSON object per frame on stdout.
    #[arg(long, global = true, value_enum, default_value = "text")]
    log_format: LogFormat,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run every stage of the pipeline for a scene (import, sim, whitewater, surface, vdb, preview, ocean) into
    /// OUT/<scene name>/.
    Run(CacheArgs),
    /// Import stage: the scene's particles at t = 0, OUT/<scene>/import/fluid.bin and boundary.bin (the
    /// simulation runs it too).
    Import(CacheArgs),
    /// Simulation stage (after import): frames OUT/<scene>/sim/frame_0001.ply … (frame F at t = (F−1)/fps),
    /// stats.csv, checkpoints.
    Sim(CacheArgs),
    /// Whitewater stage (after sim, run or resumed first if needed; scenes with a [whitewater] only): spray,
    /// foam and bubbles OUT/<scene>/whitewater/whitewater_0001.ply … and counts.csv.
    Whitewater(CacheArgs),
    /// Surface stage (after sim, which it runs or resumes first if needed): water meshes
    /// OUT/<scene>/surface/surface_0001.ply … by marching cubes.
    Surface(FramesArgs),
    /// VDB stage (after sim, run or resumed first if needed): OpenVDB volumes OUT/<scene>/vdb/fluid_0001.vdb …
    /// (level set `surface`, fog `density`, `velocity`, `vorticity`).
    Vdb(FramesArgs),
    /// Preview stage (after sim, run or resumed first if needed): particle pictures
    /// OUT/<scene>/preview/frame_0001.png … coloured by speed, then contact_sheet.png and plots of stats.csv.
    Preview(FramesArgs),
    /// Ocean stage (after sim, run or resumed first if needed; scenes with an [ocean] only): the far-field
    /// sea's displacement maps OUT/<scene>/ocean/ocean_c0_0001.exr … per cascade and cascades.json, or with
    /// ocean.output = "ply" meshes ocean_0001.ply … with a hole over the tank.
    Ocean(FramesArgs),
    /// The earlier name of `sim`.
    #[command(hide = true)]
    Simulate(CacheArgs),
    /// The earlier name of `surface`.
    #[command(hide = true)]
    Reconstruct(FramesArgs),
    /// The earlier name of `vdb`.
    #[command(hide = true)]
    Export(FramesArgs),
    /// Per scene and stage under a cache root: cached and valid, stale (scene or tool changed), damaged or
    /// missing.
    Status(cli::cache::DirArgs),
    /// Re-hash every cached file against its manifest; exits non-zero naming each bad file.
    Verify(cli::cache::DirArgs),
    /// Remove the kept-aside previous bakes (`sim@xxxxxxxx/`); with --stage, that stage's cache too.
    Clean(cli::cache::CleanArgs),
    /// Check a scene file (and overrides) without running anything; prints the resolved scene.
    Check(SceneArgs),
    /// Write the generated meshes (lighthouse, hemisphere, Wigley hull, spar buoy) as OBJ files.
    Assets(cli::assets::AssetsArgs),
    /// Run every scene and parameter variant of a jobs file (docs/pipeline.md), each into its own cache
    /// folder.
    Batch(cli::batch::BatchArgs),
    /// Render-farm scripts for a jobs file.
    #[command(subcommand)]
    Farm(cli::farm::Farm),
    /// Run a scene with several turbulence models (each into OUT/<scene>-<variant>/) and write the
    /// comparison (energy, enstrophy and mean |ω| plots, a picture of the same frame per variant, a table)
    /// into a report.
    Compare(cli::compare::CompareArgs),
    /// Benchmarks, written to docs/benchmarks.md: `solvers` (default) runs a dam break with each solver
    /// (each in a child process; --scene assets/scenes/dam_break_59k_lighthouses.toml for the paper's
    /// Figure 1d); `reconstruct` measures our surface reconstruction (per method) against the splashsurf
    /// CLI on a splashing dam-break frame and a still pool; `sampling` times the Poisson-disk sampling of a scene's mesh boundaries (default: the
    /// two-lighthouse dam break); `waves` measures how each solver damps the sloshing box's first mode and
    /// the zone flume's waves.
    Bench(cli::bench::BenchArgs),
    /// Wave probes on a run's frames (OUT/<scene>): elevation time series, zero-down-crossing H and T,
    /// spectral Hs and Tp, Goda–Suzuki reflection, the still water before the paddle.
    Waves(cli::waves::WavesArgs),
}

/// A `--threads` value: a whole number ≥ 1 (0 would leave the count to the thread pool's default).
fn thread_count(text: &str) -> Result<usize, String> {
    text.parse::<usize>()
        .ok()
        .filter(|&n| n >= 1)
        .ok_or_else(|| {
            format!("`{text}` is not a thread count: give a whole number ≥ 1, or leave --threads out for all cores")
        })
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
    use cli::stage;
    match command {
        Command::Run(a) => cli::run::run(&a, log),
        Command::Import(a) => stage::import(&a),
        Command::Sim(a) => stage::sim(&a, log),
        Command::Whitewater(a) => stage::whitewater(&a, log),
        Command::Surface(a) => stage::frames(&surface::Surface, &a, log),
        Command::Vdb(a) => stage::frames(&vdb::Vdb, &a, log),
        Command::Preview(a) => stage::frames(&preview::Preview, &a, log),
        Command::Ocean(a) => stage::frames(&ocean::Ocean, &a, log),
        Command::Simulate(a) => {
            cli::renamed("simulate", "sim");
            stage::sim(&a, log)
        }
        Command::Reconstruct(a) => {
            cli::renamed("reconstruct", "surface");
            stage::frames(&surface::Surface, &a, log)
        }
        Command::Export(a) => {
            cli::renamed("export", "vdb");
            stage::frames(&vdb::Vdb, &a, log)
        }
        Command::Status(a) => cli::cache::status(&a),
        Command::Verify(a) => cli::cache::verify(&a),
        Command::Clean(a) => cli::cache::clean(&a),
        Command::Check(a) => cli::check::run(&a),
        Command::Assets(a) => cli::assets::run(&a),
        Command::Batch(a) => cli::batch::run(&a, log),
        Command::Farm(f) => cli::farm::run(f),
        Command::Compare(a) => cli::compare::run(&a, log),
        Command::Bench(a) => cli::bench::run(&a, log),
        Command::Waves(a) => cli::waves::run(&a),
    }
}
