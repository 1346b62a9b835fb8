//! `hysph bench`: the benches of [`crate::lab`], each writing its section of docs/benchmarks.md.

use crate::lab::{ocean, sampling, solvers, surface, waves_bench, whitewater};
use crate::pipeline::progress::LogFormat;
use std::path::PathBuf;

/// `hysph bench`'s arguments.
#[derive(clap::Args)]
pub struct BenchArgs {
    /// What to benchmark.
    #[arg(value_enum, default_value = "solvers")]
    pub what: BenchKind,
    /// Scene to run (solvers), or scenes whose frame at --end-time is reconstructed (reconstruct; default
    /// the 59K dam break at 0.6 s and the still pool at 1.5 s), or the sloshing box and then the zone
    /// flume (waves; default assets/scenes/sloshing_box.toml, zone_flume.toml).
    #[arg(long)]
    pub scene: Vec<PathBuf>,
    /// Simulated seconds per solver (solvers; default 0.5; waves: of the sloshing box, default 6), or the
    /// time of every reconstructed frame (reconstruct; default each default scene's own, 0.6 s for a
    /// --scene).
    #[arg(long)]
    pub end_time: Option<f64>,
    /// Frames the ocean bench makes (ocean).
    #[arg(long, default_value_t = 30)]
    pub frames: usize,
    /// Cache root for the simulated frames of `reconstruct` (and the ocean bench's scratch files).
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// Solvers to compare, in order; `SOLVER+MODEL` adds a turbulence model (e.g. hysph+micropolar),
    /// a last `-guide` runs the scene without its `[guide]` (e.g. hysph-guide),
    /// `hysph/PROJECTION` sets HYSPH's `hysph_projection` (e.g. hysph/paper)
    /// [default: dfsph,hysph,hysph+vorticity_confinement,hysph+micropolar; waves: hysph,hysph/paper,dfsph,wcsph].
    #[arg(long, value_delimiter = ',')]
    pub solvers: Vec<String>,
    /// waves: the solvers of the zone flume.
    #[arg(long, value_delimiter = ',', default_value = "hysph,dfsph")]
    pub flume_solvers: Vec<String>,
    /// waves: leave the zone flume out (the slower part).
    #[arg(long)]
    pub no_flume: bool,
    /// waves: the window of the sloshing fit, FROM,TO in s.
    #[arg(long, value_delimiter = ',', default_values_t = waves_bench::WINDOW)]
    pub window: Vec<f64>,
    /// waves: the zone flume's probes along x, m (default: the band's inner edge, 0.5 and 1 band width
    /// on).
    #[arg(long, value_delimiter = ',')]
    pub probe: Vec<f64>,
    /// Markdown report to write ("-" for none).
    #[arg(long, default_value = "docs/benchmarks.md")]
    pub report: PathBuf,
    /// More overrides for every run.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Run the (single) solver here and print its figures as JSON (what each child of the bench does).
    #[arg(long, hide = true)]
    pub child: bool,
    /// solvers, waves: also run the (sloshing) scene in this peer simulator, after our solvers, and compare
    /// (boxes and static meshes only; install it with `bash pipeline/peers/setup.sh`). Its files go to
    /// OUT/peer.
    #[arg(long, value_enum)]
    pub peer: Option<Peer>,
}

/// The peer simulators of `--peer`.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Peer {
    /// SPlisHSPlasH's DFSPH with its volume-map boundaries (the PyPI package pysplishsplash).
    Splishsplash,
}

/// The benches.
#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchKind {
    /// A dam break with each solver, each in a child process (docs/benchmarks.md, `solvers`).
    Solvers,
    /// Our surface reconstruction, per method, against the splashsurf CLI on a splashing dam-break frame
    /// and a still pool.
    Reconstruct,
    /// The earlier name of `reconstruct`.
    #[value(hide = true)]
    Surface,
    /// The Poisson-disk sampling of a scene's mesh boundaries.
    Sampling,
    /// The `ocean` stage per frame (the cascades' surfaces, displacement maps or the far-field mesh) on a
    /// scene's [ocean] (default: the section's defaults, eight 128² cascades, around a 4 × 2 m tank).
    Ocean,
    /// The `whitewater` stage's time per frame against the simulation's, both made in one run (default:
    /// the 59K dam break, 4 s).
    Whitewater,
    /// How SPH damps waves: the sloshing box's first mode (decay per period, period) with each solver,
    /// optionally in SPlisHSPlasH too, and the zone flume's wave height at 0, 0.5 and 1 wavelength from
    /// its band (docs/waves.md, "Measuring the damping").
    Waves,
}

/// The solver bench's default solvers.
const SOLVERS: [&str; 4] = [
    "dfsph",
    "hysph",
    "hysph+vorticity_confinement",
    "hysph+micropolar",
];

/// The waves bench's default solvers.
const WAVE_SOLVERS: [&str; 4] = ["hysph", "hysph/paper", "dfsph", "wcsph"];

/// The default scene of the solver bench (and the first of the reconstruction bench).
const DAM_BREAK: &str = "assets/scenes/dam_break_59k.toml";

/// The reconstruction bench's default frames: the dam break splashing at 0.6 s (the frame of the
/// connected-components measure, docs/surface.md) and the still pool settled at 1.5 s (its flatness target).
const RECONSTRUCT: [(&str, f64); 2] = [(DAM_BREAK, 0.6), ("assets/scenes/still_pool.toml", 1.5)];

/// Runs the bench asked for, with its default scenes where none is given.
pub fn run(a: &BenchArgs, log: LogFormat) -> anyhow::Result<()> {
    let first = |default: &str| a.scene.first().cloned().unwrap_or_else(|| default.into());
    let solvers_or = |default: &[&str]| match a.solvers.is_empty() {
        true => default.iter().map(|s| s.to_string()).collect(),
        false => a.solvers.clone(),
    };
    match a.what {
        BenchKind::Solvers => {
            let scene = first(DAM_BREAK);
            let solvers = solvers_or(&SOLVERS);
            let bench = solvers::Bench {
                scene: &scene,
                end_time: a.end_time.unwrap_or(0.5),
                solvers: &solvers,
                sets: &a.sets,
            };
            if a.child {
                return bench.child();
            }
            let peer = a.peer.map(|Peer::Splishsplash| a.out.join("peer"));
            bench.run(&a.report, peer.as_deref())
        }
        BenchKind::Waves => {
            let sloshing = first(waves_bench::SLOSHING);
            let end_time = a.end_time.unwrap_or(waves_bench::END_TIME);
            let solvers = solvers_or(&WAVE_SOLVERS);
            if a.child {
                return waves_bench::child(&sloshing, end_time, &solvers, &a.sets, &a.probe);
            }
            anyhow::ensure!(
                a.window.len() == 2 && a.window[0] < a.window[1],
                "--window takes FROM,TO with FROM < TO"
            );
            let flume = a
                .scene
                .get(1)
                .cloned()
                .unwrap_or_else(|| waves_bench::FLUME.into());
            let command = std::iter::once("hysph".to_string())
                .chain(std::env::args().skip(1))
                .collect::<Vec<_>>()
                .join(" ");
            waves_bench::Bench {
                sloshing: &sloshing,
                flume: (!a.no_flume).then_some(flume.as_path()),
                end_time,
                window: [a.window[0], a.window[1]],
                solvers: &solvers,
                flume_solvers: &a.flume_solvers,
                probes: &a.probe,
                sets: &a.sets,
                command,
            }
            .run(
                &a.report,
                a.peer
                    .map(|Peer::Splishsplash| a.out.join("peer"))
                    .as_deref(),
            )
        }
        BenchKind::Ocean => ocean::bench(
            a.scene.first().map(PathBuf::as_path),
            a.frames,
            &a.out,
            &a.report,
            &a.sets,
        ),
        BenchKind::Whitewater => {
            let mut sets = a.sets.clone();
            if let Some(t) = a.end_time {
                sets.push(format!("simulation.end_time={t}"));
            }
            whitewater::bench(&first(DAM_BREAK), &a.out, &a.report, &sets)
        }
        BenchKind::Sampling => sampling::bench(
            &first("assets/scenes/dam_break_59k_lighthouses.toml"),
            &a.report,
            &a.sets,
        ),
        BenchKind::Reconstruct | BenchKind::Surface => {
            if a.what == BenchKind::Surface {
                super::renamed("bench surface", "bench reconstruct");
            }
            let case = |scene: PathBuf, time: f64| surface::Case {
                scene,
                time: a.end_time.unwrap_or(time),
            };
            let cases: Vec<surface::Case> = match a.scene.is_empty() {
                true => RECONSTRUCT
                    .iter()
                    .map(|&(s, t)| case(s.into(), t))
                    .collect(),
                false => a.scene.iter().map(|s| case(s.clone(), 0.6)).collect(),
            };
            surface::Bench {
                cases: &cases,
                out: &a.out,
                report: &a.report,
                sets: &a.sets,
            }
            .run(log)
        }
    }
}
