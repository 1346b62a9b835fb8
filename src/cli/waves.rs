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
        required_unless_present = "seam"
    )]
    pub probes: Vec<f64>,
    /// Measure the seam instead: the SPH surface against the `[ocean]` along the inner edges of the
    /// bands that follow it.
    #[arg(long)]
    pub seam: bool,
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
    if a.seam {
        print!("{}", waves::seam(&a.dir)?);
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
