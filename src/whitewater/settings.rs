//! The `[whitewater]` section: generation thresholds and rates, classification, motion, lifetime and cap
//! (docs/whitewater.md). Values are SI; the potentials' units are those of [`super::potentials`].

use serde::{Deserialize, Serialize};

/// The whitewater stage's parameters (scene section `[whitewater]`; the stage runs for scenes that have it).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Seed of the counter-based generator the emission draws from.
    pub seed: u64,
    /// Substeps between two frames (the fluid state is interpolated linearly between the frames).
    pub substeps: u32,
    /// [τ_min, τ_max] of the trapped-air potential v_diff (m/s; Ihmsen et al. 2012, eq. 3).
    pub trapped_air: [f64; 2],
    /// [τ_min, τ_max] of the wave-crest potential κ̃ (dimensionless; eq. 4–6).
    pub wave_crest: [f64; 2],
    /// [τ_min, τ_max] of the kinetic-energy potential ½|v|² (J/kg: per unit mass, so the thresholds do
    /// not change with the particle size).
    pub kinetic_energy: [f64; 2],
    /// k_ta: diffuse particles per fluid particle and second at full trapped-air and kinetic-energy potential.
    pub trapped_air_rate: f64,
    /// k_wc: diffuse particles per fluid particle and second at full wave-crest and kinetic-energy potential.
    pub wave_crest_rate: f64,
    /// Fewer fluid neighbours than this within the kernel support: spray (the paper's 6).
    pub spray_below: u32,
    /// More fluid neighbours than this: a bubble (the paper's 20); in between: foam.
    pub bubbles_above: u32,
    /// Linear air drag on spray, 1/s (0: ballistic).
    pub air_drag: f64,
    /// k_b: a bubble's buoyancy, in multiples of −g.
    pub buoyancy: f64,
    /// k_d: the rate a bubble's velocity relaxes to the fluid's, 1/s.
    pub bubble_drag: f64,
    /// A foam particle's lifetime, s (it ages only while it is foam).
    pub lifetime: f64,
    /// The most diffuse particles kept; beyond it the oldest are removed first.
    pub max_particles: usize,
    /// Also write a VDB fog grid `foam` (foam density) per frame.
    pub foam_vdb: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            seed: 0,
            substeps: 2,
            trapped_air: [5.0, 20.0],
            wave_crest: [2.0, 8.0],
            kinetic_energy: [0.5, 5.0],
            trapped_air_rate: 400.0,
            wave_crest_rate: 400.0,
            spray_below: 6,
            bubbles_above: 20,
            air_drag: 0.5,
            buoyancy: 2.0,
            bubble_drag: 10.0,
            lifetime: 2.0,
            max_particles: 200_000,
            foam_vdb: false,
        }
    }
}

impl Settings {
    /// What is wrong with the settings, if anything: (key, message).
    pub fn problem(&self) -> Option<(&'static str, String)> {
        let range = |r: [f64; 2]| r.iter().all(|v| v.is_finite() && *v >= 0.0) && r[0] < r[1];
        for (key, r) in [
            ("trapped_air", self.trapped_air),
            ("wave_crest", self.wave_crest),
            ("kinetic_energy", self.kinetic_energy),
        ] {
            if !range(r) {
                return Some((
                    key,
                    format!(
                        "must be [min, max] with 0 ≤ min < max (got [{}, {}])",
                        r[0], r[1]
                    ),
                ));
            }
        }
        let rate = |v: f64| v.is_finite() && v >= 0.0;
        if !rate(self.trapped_air_rate) {
            return Some((
                "trapped_air_rate",
                "must be a number ≥ 0 (per second)".into(),
            ));
        }
        if !rate(self.wave_crest_rate) {
            return Some((
                "wave_crest_rate",
                "must be a number ≥ 0 (per second)".into(),
            ));
        }
        if !(1..=64).contains(&self.substeps) {
            return Some(("substeps", "must be a whole number in 1–64".into()));
        }
        if self.bubbles_above < self.spray_below {
            return Some((
                "bubbles_above",
                format!(
                    "must be at least spray_below ({}): spray has fewer neighbours than foam, bubbles more",
                    self.spray_below
                ),
            ));
        }
        if !(self.lifetime.is_finite() && self.lifetime > 0.0) {
            return Some(("lifetime", "must be a number of seconds > 0".into()));
        }
        if self.max_particles == 0 {
            return Some((
                "max_particles",
                "must be at least 1 with the stage on (remove [whitewater] to turn it off)".into(),
            ));
        }
        for (key, v) in [
            ("air_drag", self.air_drag),
            ("buoyancy", self.buoyancy),
            ("bubble_drag", self.bubble_drag),
        ] {
            if !rate(v) {
                return Some((key, "must be a number ≥ 0".into()));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_pass_and_bad_values_name_their_key() {
        assert_eq!(Settings::default().problem(), None);
        let key = |f: fn(&mut Settings)| {
            let mut s = Settings::default();
            f(&mut s);
            s.problem().map(|(k, _)| k)
        };
        assert_eq!(key(|s| s.trapped_air = [20.0, 5.0]), Some("trapped_air"));
        assert_eq!(key(|s| s.wave_crest = [-1.0, 5.0]), Some("wave_crest"));
        assert_eq!(
            key(|s| s.kinetic_energy = [1.0, 1.0]),
            Some("kinetic_energy")
        );
        assert_eq!(key(|s| s.lifetime = 0.0), Some("lifetime"));
        assert_eq!(key(|s| s.lifetime = -1.0), Some("lifetime"));
        assert_eq!(key(|s| s.max_particles = 0), Some("max_particles"));
        assert_eq!(key(|s| s.substeps = 0), Some("substeps"));
        assert_eq!(key(|s| s.bubbles_above = 3), Some("bubbles_above"));
        assert_eq!(
            key(|s| s.trapped_air_rate = f64::NAN),
            Some("trapped_air_rate")
        );
    }
}
