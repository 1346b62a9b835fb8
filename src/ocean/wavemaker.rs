//! Wave makers (docs/waves.md): Biesel's first-order transfer functions from paddle stroke to wave
//! height, the paddle signal that makes a given linear sea, and that sea's target kinematics for
//! relaxation zones. Plain numbers in and out.
//!
//! A sea here is an [`ocean::Kinematics`](super::Kinematics) of long-crested components
//! η = Σ a cos(k·x − ωt + φ) along one direction. Its x = 0 and t = 0 are the paddle's rest face and its
//! start time: a paddle there moving X(τ) = Σ (a/F(kd)) sin(ωτ − φ), τ = t − start, F = H/S, makes the
//! same sea far from the paddle (evanescent modes decay within about a depth). A relaxation zone built
//! from the same wave spec uses the same components, with the scene's x = 0 and t = 0 as its phase
//! reference (crate::scene::waves).

use super::kinematics::{Component, Kinematics};
use super::spectrum::{wavenumber, Spectrum, Spreading};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// The ChaCha stream of the JONSWAP components' random phases (the scene seed picks the key).
pub const PHASE_STREAM: u64 = 0x6f63_6561_6e70_6831; // "oceanph1"

/// The frequency band of [`jonswap`]'s components, in units of ωp: [0.5, 3] ωp holds all but about 1.5 %
/// of m0 (the ω⁻⁵ tail above 3 ωp; below 0.5 ωp JONSWAP is below 1e-8 of its peak).
pub const JONSWAP_BAND: [f64; 2] = [0.5, 3.0];

/// Paddle type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Paddle {
    /// Uniform stroke over the depth.
    Piston,
    /// Hinged at the floor; S is the stroke at the still-water level.
    Flap,
}

/// Piston H/S = 2 (cosh 2kd − 1)/(sinh 2kd + 2kd) (Dean & Dalrymple 1991, eq. 6.20), written with
/// q = e^{−kd} so it neither overflows nor cancels: (1 − q²)² / ((1 − q⁴)/2 + 2kd q²).
/// Shallow water: kd; deep water: 2.
pub fn piston_ratio(kd: f64) -> f64 {
    let q2 = (-2.0 * kd).exp();
    let one_minus_q2 = -(-2.0 * kd).exp_m1();
    one_minus_q2 * one_minus_q2 / (0.5 * one_minus_q2 * (1.0 + q2) + 2.0 * kd * q2)
}

/// Flap H/S = 4 (sinh kd / kd) (1 − cosh kd + kd sinh kd)/(sinh 2kd + 2kd) (Dean & Dalrymple 1991,
/// eq. 6.23), S the stroke at the still-water level, written with q = e^{−kd} as for the piston.
/// Shallow water: kd/2; deep water: 2 (the same as the piston's; the flap's falls towards it as
/// 2 − 2/kd).
pub fn flap_ratio(kd: f64) -> f64 {
    let q = (-kd).exp();
    let one_minus_q = -(-kd).exp_m1();
    let one_minus_q2 = one_minus_q * (1.0 + q);
    let sinh = 0.5 * one_minus_q2; // sinh(kd) e^{−kd}
    let bracket = -0.5 * one_minus_q * one_minus_q + 0.5 * kd * one_minus_q2; // (1 − cosh + kd sinh) e^{−kd}
    let denom = 0.5 * one_minus_q2 * (1.0 + q * q) + 2.0 * kd * q * q; // (sinh 2kd + 2kd) e^{−2kd}
    4.0 / kd * sinh * bracket / denom
}

/// H/S of `paddle` at kd.
pub fn transfer(paddle: Paddle, kd: f64) -> f64 {
    match paddle {
        Paddle::Piston => piston_ratio(kd),
        Paddle::Flap => flap_ratio(kd),
    }
}

/// The half-cosine ramp R(τ) = (1 − cos(π τ/T_r))/2 on [0, T_r], 0 before, 1 after, and dR/dτ.
pub fn ramp(tau: f64, length: f64) -> (f64, f64) {
    if tau <= 0.0 {
        (0.0, 0.0)
    } else if tau >= length {
        (1.0, 0.0)
    } else {
        let w = PI / length;
        (0.5 * (1.0 - (w * tau).cos()), 0.5 * w * (w * tau).sin())
    }
}

/// One paddle motion component: s sin(ωτ − φ) (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    /// s = S/2, the stroke amplitude (m).
    pub amplitude: f64,
    pub omega: f64,
    pub phase: f64,
}

/// A paddle signal X(t) = R(t − start) Σ s sin(ω(t − start) − φ).
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    pub strokes: Vec<Stroke>,
    pub start: f64,
    pub ramp: f64,
}

impl Signal {
    /// The paddle that makes `sea` (its x = 0 is the paddle, its t = 0 the start): each component's
    /// stroke amplitude is a / F(kd) with F the paddle's H/S.
    pub fn for_sea(sea: &Kinematics, paddle: Paddle, start: f64, ramp: f64) -> Signal {
        let strokes = sea
            .components
            .iter()
            .map(|c| {
                let kd = c.k[0].hypot(c.k[1]) * sea.depth;
                Stroke {
                    amplitude: c.amplitude / transfer(paddle, kd),
                    omega: c.omega,
                    phase: c.phase,
                }
            })
            .collect();
        Signal {
            strokes,
            start,
            ramp,
        }
    }

    /// X(t) (m).
    pub fn displacement(&self, t: f64) -> f64 {
        let tau = t - self.start;
        let (r, _) = ramp(tau, self.ramp);
        if r == 0.0 {
            return 0.0;
        }
        r * self
            .strokes
            .iter()
            .map(|s| s.amplitude * (s.omega * tau - s.phase).sin())
            .sum::<f64>()
    }

    /// dX/dt (m/s), the exact derivative: R' Σ s sin(…) + R Σ s ω cos(…).
    pub fn velocity(&self, t: f64) -> f64 {
        let tau = t - self.start;
        let (r, dr) = ramp(tau, self.ramp);
        if r == 0.0 && dr == 0.0 {
            return 0.0;
        }
        let (mut x, mut u) = (0.0, 0.0);
        for s in &self.strokes {
            let (sn, cs) = (s.omega * tau - s.phase).sin_cos();
            x += s.amplitude * sn;
            u += s.amplitude * s.omega * cs;
        }
        dr * x + r * u
    }

    /// The largest |X| the signal can reach: Σ s.
    pub fn bound(&self) -> f64 {
        self.strokes.iter().map(|s| s.amplitude).sum()
    }
}

fn along(k: f64, direction: f64) -> [f64; 2] {
    [k * direction.cos(), k * direction.sin()]
}

/// A regular wave of height H and period T over depth d travelling towards `direction` (radians in
/// the x–z plane from +x towards +z), phase φ: one component a = H/2, ω = 2π/T, k from the dispersion.
pub fn regular(height: f64, period: f64, depth: f64, direction: f64, phase: f64) -> Kinematics {
    let omega = 2.0 * PI / period;
    Kinematics {
        components: vec![Component {
            amplitude: 0.5 * height,
            k: along(wavenumber(omega, depth), direction),
            omega,
            phase,
        }],
        depth,
    }
}

/// A long-crested JONSWAP sea (Hs, Tp, γ) as `n` components at the midpoints of n equal frequency bins
/// over [`JONSWAP_BAND`] ωp, a = √(2 S(ω) Δω) (so Σ a²/2 = m0 in the band), with phases uniform on
/// [0, 2π) from a ChaCha8 stream keyed by `seed` on [`PHASE_STREAM`], one per component in frequency order.
pub fn jonswap(
    hs: f64,
    tp: f64,
    gamma: f64,
    seed: u64,
    n: usize,
    depth: f64,
    direction: f64,
) -> Kinematics {
    let spectrum = Spectrum::jonswap(hs, tp, gamma, Spreading::new(1.0, direction));
    let wp = 2.0 * PI / tp;
    let (lo, hi) = (JONSWAP_BAND[0] * wp, JONSWAP_BAND[1] * wp);
    let dw = (hi - lo) / n as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(PHASE_STREAM);
    let components = (0..n)
        .map(|i| {
            let omega = lo + (i as f64 + 0.5) * dw;
            let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
            Component {
                amplitude: (2.0 * spectrum.frequency_density(omega, depth) * dw).sqrt(),
                k: along(wavenumber(omega, depth), direction),
                omega,
                phase: 2.0 * PI * u,
            }
        })
        .collect();
    Kinematics { components, depth }
}

/// The wavelength L = 2π/k of period T over depth d.
pub fn wavelength(period: f64, depth: f64) -> f64 {
    2.0 * PI / wavenumber(2.0 * PI / period, depth)
}

/// Miche's breaking limit on the steepness: H/L < 0.142 tanh(kd).
pub fn miche_limit(period: f64, depth: f64) -> f64 {
    let k = wavenumber(2.0 * PI / period, depth);
    0.142 * (k * depth).tanh()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocean::spectrum::dispersion;

    #[test]
    fn transfer_function_limits() {
        for kd in [1e-3, 1e-2] {
            assert!((piston_ratio(kd) / kd - 1.0).abs() < kd, "{kd}");
            assert!((flap_ratio(kd) / (0.5 * kd) - 1.0).abs() < kd, "{kd}");
        }
        for kd in [30.0, 400.0, 1e4] {
            assert!((piston_ratio(kd) - 2.0).abs() < 1e-12);
            assert!((flap_ratio(kd) - (2.0 - 2.0 / kd)).abs() < 1e-12, "{kd}");
        }
        // The printed forms at moderate kd.
        for kd in [0.3f64, 1.0, 2.5] {
            let piston = 2.0 * ((2.0 * kd).cosh() - 1.0) / ((2.0 * kd).sinh() + 2.0 * kd);
            let flap = 4.0 * kd.sinh() / kd * (1.0 - kd.cosh() + kd * kd.sinh())
                / ((2.0 * kd).sinh() + 2.0 * kd);
            assert!((piston_ratio(kd) - piston).abs() < 1e-13);
            assert!((flap_ratio(kd) - flap).abs() < 1e-13);
            assert!(flap < piston);
        }
    }

    #[test]
    fn jonswap_components_hold_hs() {
        for (hs, tp, gamma, d) in [
            (0.1, 1.5, 3.3, 0.6),
            (2.0, 9.0, 1.0, 40.0),
            (0.05, 1.0, 7.0, 2.0),
        ] {
            let sea = jonswap(hs, tp, gamma, 7, 200, d, 0.3);
            let m0: f64 = sea
                .components
                .iter()
                .map(|c| c.amplitude.powi(2) / 2.0)
                .sum();
            let got = 4.0 * m0.sqrt();
            assert!((got / hs - 1.0).abs() < 0.01, "{hs} {tp} {gamma}: {got}");
            let c = sea.components[17];
            assert!((dispersion(c.k[0].hypot(c.k[1]), d).0 - c.omega).abs() < 1e-12);
            assert!((c.k[1].atan2(c.k[0]) - 0.3).abs() < 1e-12);
        }
        // Phases: seeded, reproducible, another seed differs.
        let a = jonswap(0.1, 1.5, 3.3, 7, 50, 0.6, 0.0);
        assert_eq!(a, jonswap(0.1, 1.5, 3.3, 7, 50, 0.6, 0.0));
        assert_ne!(
            a.components[0].phase,
            jonswap(0.1, 1.5, 3.3, 8, 50, 0.6, 0.0).components[0].phase
        );
    }

    #[test]
    fn signal_ramp_is_continuous_and_velocity_is_its_derivative() {
        let sea = jonswap(0.08, 1.4, 3.3, 3, 40, 0.5, 0.0);
        let s = Signal::for_sea(&sea, Paddle::Piston, 1.0, 2.0);
        assert_eq!(s.displacement(0.999), 0.0);
        assert_eq!(s.velocity(0.5), 0.0);
        let h = 1e-6;
        for t in [1.0, 1.0 + 1e-9, 1.3, 2.0, 2.999_999, 3.0, 3.000_001, 7.7] {
            let fd = (s.displacement(t + h) - s.displacement(t - h)) / (2.0 * h);
            assert!(
                (fd - s.velocity(t)).abs() < 1e-6,
                "{t}: {fd} {}",
                s.velocity(t)
            );
            // Continuity across the ramp's ends.
            assert!((s.displacement(t + 1e-9) - s.displacement(t)).abs() < 1e-8);
        }
        assert!(s.displacement(1.0).abs() < 1e-15 && s.velocity(1.0).abs() < 1e-15);
    }

    #[test]
    fn regular_paddle_stroke_is_the_transfer_of_the_height() {
        let (h, t, d) = (0.06, 1.2, 0.5);
        let sea = regular(h, t, d, 0.0, 0.0);
        let k = sea.components[0].k[0];
        assert!((dispersion(k, d).0 - 2.0 * PI / t).abs() < 1e-12);
        let s = Signal::for_sea(&sea, Paddle::Piston, 0.0, 0.0);
        assert!((2.0 * s.strokes[0].amplitude * piston_ratio(k * d) - h).abs() < 1e-15);
        // After the ramp the paddle velocity is in phase with the elevation at the paddle.
        let t0 = 3.1;
        let eta = sea.elevation(0.0, 0.0, t0);
        let u = s.velocity(t0);
        let omega = 2.0 * PI / t;
        assert!((u / (s.strokes[0].amplitude * omega) - eta / (0.5 * h)).abs() < 1e-12);
        // Miche at this depth: H/L < 0.142 tanh(kd).
        assert!(h / wavelength(t, d) < miche_limit(t, d));
    }
}
