//! Resolution guidance for waves (docs/waves.md, "Resolution"): how much of a wave's height SPH loses per
//! wavelength at a given number of particle spacings per wave height, from the zone flume measured with
//! the default solver, and the warning `hysph check` prints when a scene's waves are too coarse to cross
//! their tank with less than [`ACCEPTED_LOSS`] of their height lost.

use super::loaded::LoadedScene;
use super::schema::{Side, WaveSpec};
use crate::ocean::spectrum::wavenumber;

/// The loss a wave may suffer crossing its tank before `hysph check` warns, as a fraction of its height.
pub const ACCEPTED_LOSS: f64 = 0.05;

/// Measured loss per wavelength on the zone flume (assets/scenes/zone_flume.toml: regular H = 0.2 m,
/// T = 1.4 s, 0.4 m deep, L = 2.56 m, 10 particles wide) with the default solver (hysph, start projection,
/// lattice walls) at commit 2b19204, against spacings per wave height H/(2r): r = 0.02 and 0.01 m. At seven
/// probes from the band's inner edge (2.56 m) to 4.48 m, clear of the absorbing band at 5.16 m, H is
/// 2√2 times the standard deviation of the surface height over 5–9 s, and the loss is 1 − e^{κL} of the
/// exponential κ fitted to H along x (docs/waves.md, "Resolution").
pub const MEASURED: [(f64, f64); 2] = [(5.0, 0.337), (10.0, 0.095)];

/// The loss per wavelength at `spacings` per wave height: the power law through [`MEASURED`]
/// (loss = a n^−p), extrapolated beyond the two measured resolutions.
pub fn loss_per_wavelength(spacings: f64) -> f64 {
    let [(n0, l0), _] = MEASURED;
    (l0 * (spacings / n0).powf(-exponent())).min(1.0)
}

/// The power law's exponent p: the fall of the loss between the two measured resolutions.
fn exponent() -> f64 {
    let [(n0, l0), (n1, l1)] = MEASURED;
    (l0 / l1).ln() / (n1 / n0).ln()
}

/// The spacings per wave height at which a wave loses at most `loss` of its height over `wavelengths`
/// wavelengths, by [`loss_per_wavelength`].
pub fn spacings_for(loss: f64, wavelengths: f64) -> f64 {
    let [(n0, l0), _] = MEASURED;
    let per_wavelength = 1.0 - (1.0 - loss).powf(1.0 / wavelengths.max(1e-9));
    n0 * (l0 / per_wavelength).powf(1.0 / exponent())
}

/// A wave a scene makes: the key that makes it, its height (Hs for irregular seas), period (Tp), the
/// water depth and the tank's length along its way.
struct Wave {
    key: String,
    height: f64,
    period: f64,
    depth: f64,
    length: f64,
}

impl LoadedScene {
    /// The scene's waves: its wave makers' and its relaxation zones' targets.
    fn waves(&self) -> Vec<Wave> {
        let s = &self.scene;
        let c = &s.container;
        let along = |side: Side| {
            let (axis, _) = side.axis_sign();
            c.max[axis] - c.min[axis]
        };
        let height_period = |w: &WaveSpec| match w {
            WaveSpec::Regular { height, period, .. } => Some((*height, *period)),
            WaveSpec::Jonswap { hs, tp, .. } => Some((*hs, *tp)),
            WaveSpec::Ocean => s.ocean.as_ref().map(|o| (o.hs, o.tp)),
            WaveSpec::Still => None,
        };
        let makers = (s.wave_maker.iter().enumerate()).map(|(k, m)| {
            (
                format!("wave_maker[{k}].wave"),
                &m.wave,
                m.level,
                m.direction,
            )
        });
        let zones = (s.relaxation_zone.iter().enumerate()).map(|(k, z)| {
            (
                format!("relaxation_zone[{k}].target"),
                &z.target,
                z.level,
                z.wall,
            )
        });
        makers
            .chain(zones)
            .filter_map(|(key, wave, level, side)| {
                let (height, period) = height_period(wave)?;
                Some(Wave {
                    key,
                    height,
                    period,
                    depth: level - c.min[1],
                    length: along(side),
                })
            })
            .filter(|w| w.height > 0.0 && w.period > 0.0 && w.depth > 0.0)
            .collect()
    }

    /// One warning per wave that loses more than [`ACCEPTED_LOSS`] of its height crossing its tank at
    /// the scene's resolution (by the measured losses, [`loss_per_wavelength`]).
    pub fn resolution_warnings(&self) -> Vec<String> {
        let d = 2.0 * self.scene.simulation.particle_radius;
        // Bands that follow one sea (the lighthouse's four) give one warning, for the longest way.
        let mut waves: Vec<Wave> = Vec::new();
        for w in self.waves() {
            match waves
                .iter_mut()
                .find(|v| (v.height, v.period, v.depth) == (w.height, w.period, w.depth))
            {
                Some(v) => {
                    v.key = format!("{}, {}", v.key, w.key);
                    v.length = v.length.max(w.length);
                }
                None => waves.push(w),
            }
        }
        let mut out = Vec::new();
        for w in waves {
            let k = wavenumber(2.0 * std::f64::consts::PI / w.period, w.depth);
            let wavelengths = w.length * k / (2.0 * std::f64::consts::PI);
            let spacings = w.height / d;
            let lost = 1.0 - (1.0 - loss_per_wavelength(spacings)).powf(wavelengths);
            if lost <= ACCEPTED_LOSS {
                continue;
            }
            let needed = spacings_for(ACCEPTED_LOSS, wavelengths);
            out.push(format!(
                "{}: {}: the wave is {spacings:.1} particle spacings high (H = {} m at r = {} m); SPH loses \
                 about {:.0} % of such a wave's height per wavelength (measured on the zone flume, \
                 docs/waves.md \"Resolution\"), so about {:.0} % over the tank's {wavelengths:.1} \
                 wavelengths; losing less than {:.0} % needs about {needed:.0} spacings per height \
                 (particle_radius ≤ {:.4} m){}",
                self.file.display(),
                w.key,
                w.height,
                self.scene.simulation.particle_radius,
                100.0 * loss_per_wavelength(spacings),
                100.0 * lost,
                100.0 * ACCEPTED_LOSS,
                w.height / needed / 2.0,
                match needed > MEASURED[1].0 {
                    true => ", extrapolated beyond the finest resolution measured",
                    false => "",
                }
            ));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The law passes through both measurements, falls with resolution, and inverts.
    #[test]
    fn the_loss_law_passes_through_the_measurements_and_inverts() {
        for (n, l) in MEASURED {
            assert!((loss_per_wavelength(n) - l).abs() < 1e-12);
        }
        assert!(loss_per_wavelength(20.0) < loss_per_wavelength(10.0));
        let n = spacings_for(0.05, 2.0);
        let lost = 1.0 - (1.0 - loss_per_wavelength(n)).powi(2);
        assert!((lost - 0.05).abs() < 1e-9, "{lost}");
    }

    fn flume(r: f64) -> LoadedScene {
        let toml = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/zone_flume.toml"),
        )
        .unwrap();
        let sets = [format!("simulation.particle_radius={r}")];
        crate::scene::parse(
            &toml,
            "zone_flume.toml",
            std::path::Path::new("z.toml"),
            &sets,
        )
        .unwrap()
    }

    /// The share of its height the warning says a wave loses over the tank, percent.
    fn lost_over_tank(warning: &str) -> f64 {
        let (_, rest) = warning
            .split_once("so about ")
            .expect("the warning gives the loss");
        rest.split(' ').next().unwrap().parse().unwrap()
    }

    /// The zone flume at its own r (5 spacings per height) is warned about, naming the zone's target; at
    /// half the radius the loss it predicts is lower; its still band gives no warning.
    #[test]
    fn a_coarse_wave_is_warned_about_naming_its_key() {
        let coarse = flume(0.02).resolution_warnings();
        assert_eq!(coarse.len(), 1, "{coarse:?}");
        assert!(
            coarse[0].contains("relaxation_zone[0].target"),
            "{}",
            coarse[0]
        );
        let fine = flume(0.01).resolution_warnings();
        assert!(
            lost_over_tank(&fine[0]) < lost_over_tank(&coarse[0]),
            "{fine:?}"
        );
    }
}
