//! Wave spectra: the frequency spectrum S(ω) (JONSWAP, Pierson–Moskowitz) or the wavenumber spectrum
//! (Phillips), the directional spreading D(θ), and the finite-depth linear dispersion relation that
//! converts between them.
//!
//! Conventions: y is up, waves travel in the x–z plane, a wave vector is k = |k| (cos θ, sin θ) with
//! `kx = k cos θ`, `kz = k sin θ`; θ0 is the direction the waves travel towards. All spectra are
//! one-sided variance densities: m0 = ∫ S(ω) dω = ∫∫ S(k, θ) dk dθ is the variance of the elevation and
//! Hs = 4 √m0.

use std::f64::consts::PI;

/// Gravity (m/s²), the crate's default (docs/architecture.md, "Rules").
pub const G: f64 = 9.81;

/// Linear finite-depth dispersion ω² = g k tanh(k d) and the group velocity
/// dω/dk = g (tanh(kd) + kd sech²(kd)) / (2ω). `depth` may be `f64::INFINITY` (deep water: ω² = g k).
/// At k = 0 it returns ω = 0 and the long-wave limit dω/dk = √(g d).
pub fn dispersion(k: f64, depth: f64) -> (f64, f64) {
    let kd = k * depth;
    if k <= 0.0 {
        return (0.0, (G * depth).sqrt());
    }
    let t = kd.tanh();
    let omega = (G * k * t).sqrt();
    // sech²(kd) underflows to 0 long before kd·sech² matters; skip it for deep water (and d = ∞).
    let sech2_term = if kd > 40.0 {
        0.0
    } else {
        kd / kd.cosh().powi(2)
    };
    (omega, G * (t + sech2_term) / (2.0 * omega))
}

/// The wavenumber k > 0 with ω² = g k tanh(k d): Newton's method on f(k) = ω(k) − ω, started from the
/// larger of the deep-water k = ω²/g and the shallow-water k = ω/√(g d) (ω(k) is concave, so Newton from
/// above converges monotonically).
pub fn wavenumber(omega: f64, depth: f64) -> f64 {
    if omega <= 0.0 {
        return 0.0;
    }
    let mut k = (omega * omega / G).max(omega / (G * depth).sqrt());
    for _ in 0..100 {
        let (w, dw) = dispersion(k, depth);
        let step = (w - omega) / dw;
        k -= step;
        if step.abs() <= 1e-15 * k {
            break;
        }
    }
    k
}

/// Composite Simpson's rule on [a, b] with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

/// Directional spreading D(θ) = C(s) cos^{2s}(θ − θ0) for |θ − θ0| ≤ π/2, 0 behind
/// (DNV-RP-C205 eq. 3.5.8), with C(s) chosen so that ∫ D dθ = 1 (C(s) = Γ(s + 1)/(√π Γ(s + ½)); computed
/// by quadrature so that any real s > 0 works).
#[derive(Clone, Debug, PartialEq)]
pub struct Spreading {
    /// The exponent s (> 0): larger is narrower.
    pub s: f64,
    /// θ0 (radians), the mean direction the waves travel towards, from +x towards +z.
    pub direction: f64,
    norm: f64,
}

impl Spreading {
    pub fn new(s: f64, direction: f64) -> Self {
        let integral = simpson(|t| t.cos().abs().powf(2.0 * s), -PI / 2.0, PI / 2.0, 20_000);
        Spreading {
            s,
            direction,
            norm: 1.0 / integral,
        }
    }

    /// C(s), the normalisation constant.
    pub fn normalisation(&self) -> f64 {
        self.norm
    }

    /// D(θ) (per radian).
    pub fn density(&self, theta: f64) -> f64 {
        // θ − θ0 wrapped into (−π, π].
        let d = (theta - self.direction + PI).rem_euclid(2.0 * PI) - PI;
        if d.abs() > PI / 2.0 {
            0.0
        } else {
            self.norm * d.cos().powf(2.0 * self.s)
        }
    }
}

/// The omnidirectional part of a spectrum.
#[derive(Clone, Debug, PartialEq)]
pub enum Omnidirectional {
    /// JONSWAP (Hasselmann et al. 1973; DNV-RP-C205 eq. 3.5.5):
    /// S(ω) = A_γ S_PM(ω) γ^{exp(−(ω − ωp)² / (2 σ² ωp²))}, σ = 0.07 for ω ≤ ωp and 0.09 above, with
    /// the Pierson–Moskowitz spectrum S_PM(ω) = (5/16) Hs² ωp⁴ ω⁻⁵ exp(−(5/4)(ω/ωp)⁻⁴) and ωp = 2π/Tp.
    /// `norm` is A_γ, computed by quadrature so that 4 √m0 = Hs exactly (DNV's 1 − 0.287 ln γ is a fit
    /// to it). γ = 1 is Pierson–Moskowitz, for which A_γ = 1 (∫ S_PM dω = Hs²/16 in closed form).
    Jonswap {
        hs: f64,
        tp: f64,
        gamma: f64,
        norm: f64,
    },
    /// Phillips (Tessendorf 2001, eq. 40): P(k) = A exp(−1/(kL)²) / k⁴ per unit area of the k plane,
    /// L = U²/g for wind speed U. As an omnidirectional wavenumber density that is
    /// S(k) = A exp(−1/(kL)²) / k³ (the extra k is the polar Jacobian), with m0 = A L²/2. The direction
    /// factor |k̂·ŵ|² of the paper is the spreading with s = 1 (one-sided here: no waves against the wind).
    Phillips { wind_speed: f64, amplitude: f64 },
}

/// A directional wave spectrum: S(k, θ) = S(k) D(θ).
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    pub omni: Omnidirectional,
    pub spreading: Spreading,
}

impl Spectrum {
    /// JONSWAP with significant wave height `hs` (m), peak period `tp` (s) and peak enhancement `gamma`.
    pub fn jonswap(hs: f64, tp: f64, gamma: f64, spreading: Spreading) -> Self {
        let wp = 2.0 * PI / tp;
        let m0 = hs * hs / 16.0;
        let pm = |w: f64| pierson_moskowitz(hs, wp, w);
        // Only near the peak does γ^r differ from 1 (r < 1e-11 outside [0.3, 3] ωp).
        let extra = simpson(
            |w| pm(w) * (gamma.powf(peak_exponent(wp, w)) - 1.0),
            0.3 * wp,
            3.0 * wp,
            4000,
        );
        let norm = m0 / (m0 + extra);
        Spectrum {
            omni: Omnidirectional::Jonswap {
                hs,
                tp,
                gamma,
                norm,
            },
            spreading,
        }
    }

    /// Pierson–Moskowitz: JONSWAP with γ = 1.
    pub fn pierson_moskowitz(hs: f64, tp: f64, spreading: Spreading) -> Self {
        Self::jonswap(hs, tp, 1.0, spreading)
    }

    /// Phillips with wind speed `wind_speed` (m/s) and Tessendorf's constant `amplitude` (A); the wind
    /// direction is `spreading.direction`.
    pub fn phillips(wind_speed: f64, amplitude: f64, spreading: Spreading) -> Self {
        Spectrum {
            omni: Omnidirectional::Phillips {
                wind_speed,
                amplitude,
            },
            spreading,
        }
    }

    /// m0, the variance of the elevation (m²).
    pub fn m0(&self) -> f64 {
        match self.omni {
            Omnidirectional::Jonswap { hs, .. } => hs * hs / 16.0,
            Omnidirectional::Phillips {
                wind_speed,
                amplitude,
            } => {
                let l = wind_speed * wind_speed / G;
                amplitude * l * l / 2.0
            }
        }
    }

    /// Hs = 4 √m0 (m).
    pub fn hs(&self) -> f64 {
        4.0 * self.m0().sqrt()
    }

    /// S(ω) (m² s): the frequency density; for Phillips S(ω) = S(k(ω)) / (dω/dk), which depends on depth.
    pub fn frequency_density(&self, omega: f64, depth: f64) -> f64 {
        if omega <= 0.0 {
            return 0.0;
        }
        match self.omni {
            Omnidirectional::Jonswap {
                hs,
                tp,
                gamma,
                norm,
            } => {
                let wp = 2.0 * PI / tp;
                norm * pierson_moskowitz(hs, wp, omega) * gamma.powf(peak_exponent(wp, omega))
            }
            Omnidirectional::Phillips { .. } => {
                let k = wavenumber(omega, depth);
                self.wavenumber_density(k, depth) / dispersion(k, depth).1
            }
        }
    }

    /// S(k) (m³): the omnidirectional wavenumber density, ∫ S(k) dk = m0; for JONSWAP
    /// S(k) = S(ω(k)) dω/dk through the finite-depth dispersion.
    pub fn wavenumber_density(&self, k: f64, depth: f64) -> f64 {
        if k <= 0.0 {
            return 0.0;
        }
        match self.omni {
            Omnidirectional::Jonswap { .. } => {
                let (w, dw) = dispersion(k, depth);
                self.frequency_density(w, depth) * dw
            }
            Omnidirectional::Phillips {
                wind_speed,
                amplitude,
            } => {
                let l = wind_speed * wind_speed / G;
                amplitude * (-1.0 / (k * l).powi(2)).exp() / k.powi(3)
            }
        }
    }

    /// The directional spectrum S(k, θ) = S(k) D(θ) (m³ per radian); per unit area of the k plane it
    /// is S(k, θ) / k.
    pub fn directional_density(&self, k: f64, theta: f64, depth: f64) -> f64 {
        self.wavenumber_density(k, depth) * self.spreading.density(theta)
    }
}

/// S_PM(ω) = (5/16) Hs² ωp⁴ ω⁻⁵ exp(−(5/4)(ω/ωp)⁻⁴) (DNV-RP-C205 eq. 3.5.4).
fn pierson_moskowitz(hs: f64, wp: f64, w: f64) -> f64 {
    if w <= 0.0 {
        return 0.0;
    }
    5.0 / 16.0 * hs * hs * wp.powi(4) / w.powi(5) * (-1.25 * (wp / w).powi(4)).exp()
}

/// The JONSWAP peak exponent r = exp(−(ω − ωp)² / (2 σ² ωp²)), σ = 0.07 below the peak, 0.09 above.
fn peak_exponent(wp: f64, w: f64) -> f64 {
    let sigma = if w <= wp { 0.07 } else { 0.09 };
    (-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn dispersion_has_the_deep_and_shallow_limits() {
        let d = 10.0;
        // Deep: kd = 50, tanh = 1 to double precision.
        let k = 5.0;
        let (w, dw) = dispersion(k, d);
        assert!(rel(w * w, G * k) < 1e-14, "{w}");
        assert!(rel(dw, 0.5 * (G / k).sqrt()) < 1e-14);
        assert_eq!(dispersion(k, f64::INFINITY).0, (G * k).sqrt());
        // Shallow: kd = 1e-3, ω = k √(g d) (1 − (kd)²/6 + …).
        let k = 1e-4;
        let (w, dw) = dispersion(k, d);
        assert!(rel(w, k * (G * d).sqrt()) < 1e-6, "{w}");
        assert!(rel(dw, (G * d).sqrt()) < 1e-6);
        // dω/dk against a central difference, at kd ≈ 1 where neither limit holds.
        let (k, h) = (0.1, 1e-6);
        let fd = (dispersion(k + h, d).0 - dispersion(k - h, d).0) / (2.0 * h);
        assert!(rel(dispersion(k, d).1, fd) < 1e-8);
    }

    #[test]
    fn wavenumber_inverts_dispersion() {
        for &d in &[0.5, 10.0, 1000.0, f64::INFINITY] {
            for &k in &[1e-3, 0.05, 0.7, 12.0] {
                let w = dispersion(k, d).0;
                assert!(rel(wavenumber(w, d), k) < 1e-12, "d {d} k {k}");
            }
        }
    }

    #[test]
    fn spreading_integrates_to_one() {
        // Closed forms: ∫ cos² = π/2, ∫ cos⁴ = 3π/8 over (−π/2, π/2).
        assert!(rel(Spreading::new(1.0, 0.3).normalisation(), 2.0 / PI) < 1e-10);
        assert!(rel(Spreading::new(2.0, 0.3).normalisation(), 8.0 / (3.0 * PI)) < 1e-10);
        // Over the whole circle, around a direction near the ±π seam, with real s.
        let d = Spreading::new(3.7, 3.0);
        let total = simpson(|t| d.density(t), -PI, PI, 40_000);
        assert!((total - 1.0).abs() < 1e-6, "{total}");
        assert_eq!(d.density(3.0 + PI / 2.0 + 0.01), 0.0);
    }

    #[test]
    fn jonswap_and_pierson_moskowitz_have_their_hs() {
        let spread = Spreading::new(2.0, 0.0);
        for gamma in [1.0, 3.3, 7.0] {
            let s = Spectrum::jonswap(2.5, 9.0, gamma, spread.clone());
            let wp = 2.0 * PI / 9.0;
            // m0 by a quadrature independent of the one inside, over the whole range (tail < 1e-7).
            let m0 = simpson(|w| s.frequency_density(w, 30.0), 0.0, 60.0 * wp, 200_000);
            assert!(
                rel(4.0 * m0.sqrt(), 2.5) < 1e-6,
                "γ {gamma}: Hs {}",
                4.0 * m0.sqrt()
            );
            // The same through the wavenumber density at finite depth.
            let m0k = simpson(|k| s.wavenumber_density(k, 30.0), 0.0, 40.0, 400_000);
            assert!(rel(m0k, m0) < 1e-4, "{m0k} {m0}");
            // The peak is at ωp, and the normalisation is near DNV's fit 1 − 0.287 ln γ.
            let Omnidirectional::Jonswap { norm, .. } = s.omni else {
                unreachable!()
            };
            assert!(
                rel(norm, 1.0 - 0.287 * gamma.ln()) < 0.03,
                "γ {gamma}: {norm}"
            );
            let f = |w: f64| s.frequency_density(w, 30.0);
            assert!(f(wp) > f(wp * 0.99) && f(wp) > f(wp * 1.01));
        }
    }

    #[test]
    fn phillips_m0_is_a_l2_over_2() {
        let s = Spectrum::phillips(12.0, 3e-4, Spreading::new(1.0, 0.0));
        let m0 = simpson(
            |k| s.wavenumber_density(k, f64::INFINITY),
            0.0,
            200.0,
            400_000,
        );
        assert!(rel(m0, s.m0()) < 1e-4, "{m0} {}", s.m0());
        // S(ω) = S(k) dk/dω carries the same variance.
        let m0w = simpson(
            |w| s.frequency_density(w, f64::INFINITY),
            0.0,
            40.0,
            200_000,
        );
        assert!(rel(m0w, s.m0()) < 1e-4, "{m0w}");
    }
}
