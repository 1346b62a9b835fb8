//! `hysph compare`: a scene run with several turbulence models, and the comparison report
//! ([`crate::lab::compare`]).

use super::SceneArgs;
use crate::lab::compare;
use crate::pipeline::progress::LogFormat;
use std::path::PathBuf;

/// `hysph compare`'s arguments.
#[derive(clap::Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Turbulence models to compare, in order.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "none,vorticity_confinement,micropolar"
    )]
    pub turbulence: Vec<String>,
    /// Micropolar ν_t values: one micropolar run each.
    #[arg(long, value_delimiter = ',', default_value = "0.5")]
    pub transfer: Vec<f64>,
    /// Micropolar forms (adjoint, paper, smoothed, conservative): one micropolar run each per ν_t
    /// (default: the scene's form).
    #[arg(long, value_delimiter = ',')]
    pub forms: Vec<String>,
    /// Also run SPlisHSPlasH on the same scene (the bench's peer spec): plain DFSPH and its
    /// MicropolarModel_Bender2017 at the first ν_t, with their energies and fluid enstrophy
    /// (pipeline/peers/setup.sh installs it).
    #[arg(long)]
    pub peer: bool,
    /// Cache root of the runs.
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Markdown report (its section for this scene is replaced); pictures go beside it in a folder of
    /// the same name.
    #[arg(long, default_value = "docs/turbulence.md")]
    pub report: PathBuf,
    /// Time of the pictured frame, s (default: the last frame).
    #[arg(long)]
    pub picture_time: Option<f64>,
    /// Picture width and height, pixels.
    #[arg(long, value_delimiter = 'x', default_value = "320x180")]
    pub picture_size: Vec<u32>,
}

/// Checks the picture size and ν_t values, runs the variants and writes the report; prints the figure
/// lines.
pub fn run(a: &CompareArgs, log: LogFormat) -> anyhow::Result<()> {
    let size = &a.picture_size;
    anyhow::ensure!(
        size.len() == 2 && size.iter().all(|&p| (16..=8192).contains(&p)),
        "--picture-size {}: expected WIDTHxHEIGHT, each 16 to 8192",
        size.iter()
            .map(|p| p.to_string())
            .collect::<Vec<_>>()
            .join("x")
    );
    anyhow::ensure!(
        a.transfer.iter().all(|t| t.is_finite()),
        "--transfer: every ν_t must be a finite number"
    );
    let kinds = compare::parse_kinds(&a.turbulence)?;
    let forms = compare::parse_forms(&a.forms)?;
    let variants = compare::Variant::list(&kinds, &a.transfer, &forms);
    let options = compare::Options {
        scene: &a.scene.scene,
        sets: &a.scene.sets,
        variants: &variants,
        out: &a.out,
        report: &a.report,
        picture_time: a.picture_time,
        picture_size: (size[0], size[1]),
        peer: a.peer,
    };
    let (_, lines) = compare::run(&options, |label, p| {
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
    eprintln!("[compare] wrote {}", a.report.display());
    Ok(())
}
