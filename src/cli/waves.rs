//! `hysph waves`: wave probes on a run's frames ([`crate::lab::waves`]).

use crate::lab::waves;
use std::path::PathBuf;

/// `hysph waves`'s arguments.
#[derive(clap::Args)]
pub struct WavesArgs {
    /// The scene's cache folder, OUT/<scene> (holds scene.resolved.toml and sim/).
    pub dir: PathBuf,
    /// Probe positions along the first wave maker's axis, m (consecutive probes also make a
    /// Goda–Suzuki pair).
    #[arg(
        long = "probe",
        value_delimiter = ',',
        required_unless_present_any = ["seam", "follow", "runup"]
    )]
    pub probes: Vec<f64>,
    /// Measure the seam instead: the SPH surface against the `[ocean]` along the inner edges of the
    /// bands that follow it.
    #[arg(long)]
    pub seam: bool,
    /// Measure how the SPH surface follows the `[ocean]` at X,Z (repeatable): RMS(η_SPH − η_ocean) from
    /// the target's start + ramp on.
    #[arg(long, value_name = "X,Z", value_parser = parse_point)]
    pub follow: Vec<[f64; 2]>,
    /// Measure the run-up on the guide's solids (all static solids without a guide) from --from s on
    /// (default: the start of the record).
    #[arg(long)]
    pub runup: bool,
    /// Start of the analysis window, s (default: paddle start + ramp + group travel to the farthest probe).
    #[arg(long)]
    pub from: Option<f64>,
    /// End of the analysis window, s (default: the last frame).
    #[arg(long)]
    pub to: Option<f64>,
    /// Probe half width along the axis, × particle radius.
    #[arg(long, default_value_t = 2.0)]
    pub half_width: f64,
    /// Time-series CSV (default OUT/<scene>/waves.csv).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// Measures and prints the figures.
pub fn run(a: &WavesArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        a.half_width.is_finite() && a.half_width > 0.0,
        "--half-width must be > 0"
    );
    if a.seam || !a.follow.is_empty() || a.runup {
        if a.seam {
            print!("{}", waves::seam(&a.dir, a.to)?);
        }
        if !a.follow.is_empty() {
            print!("{}", waves::follow(&a.dir, &a.follow, a.to)?);
        }
        if a.runup {
            print!("{}", waves::runup(&a.dir, a.from.unwrap_or(0.0), a.to)?);
        }
        return Ok(());
    }
    let report = waves::measure(&waves::Options {
        dir: a.dir.clone(),
        probes: a.probes.clone(),
        from: a.from,
        to: a.to,
        half_width: a.half_width,
        csv: a.csv.clone(),
    })?;
    print!("{}", report.text);
    Ok(())
}

/// `X,Z` as two finite numbers.
fn parse_point(s: &str) -> Result<[f64; 2], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("\"{s}\" is not X,Z in metres: {e}"))?;
    match v[..] {
        [x, z] if x.is_finite() && z.is_finite() => Ok([x, z]),
        _ => Err(format!("\"{s}\" is not X,Z: two finite numbers in metres")),
    }
}
