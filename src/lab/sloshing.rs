//! The damping of a sloshing tank's first mode (`hysph bench waves`, docs/waves.md "Measuring the
//! damping"): the mode's amplitude from one particle frame ([`mode_amplitude`]), a damped cosine fitted to
//! its record ([`fit_damped_cosine`]), and linear theory's period of the mode ([`Basin::linear_period`]).

use super::waves::zero_down_crossing;
use crate::scene::schema::Scene;
use glam::Vec3A;
use std::f64::consts::PI;

/// The tank the mode lives in: the container's inner length along x and the still depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Basin {
    /// The container's inner x range starts here, m.
    pub x0: f64,
    /// L, the container's inner length along x, m.
    pub length: f64,
    /// The width of a surface column, m (2r: one particle spacing).
    pub column: f64,
    /// The still depth h above the container's floor, m: the highest fluid box's top layer of particles
    /// plus r (scene::sampling's lattice; the water's edge is r above its last particle, as
    /// [`super::waves`] has it).
    pub depth: f64,
}

impl Basin {
    /// The basin of `scene`'s container and fluid blocks.
    pub fn of(scene: &Scene) -> Self {
        let (lo, hi) = (scene.container.min, scene.container.max);
        let d = 2.0 * scene.simulation.particle_radius;
        // n layers centred in the box: the top one at centre + (n − 1) d/2, its edge r = d/2 above it.
        let top = scene
            .fluid
            .iter()
            .filter_map(|b| b.as_box())
            .map(|b| {
                let n = crate::scene::sampling::lattice_count(b.max[1] - b.min[1], d) as f64;
                0.5 * (b.min[1] + b.max[1]) + 0.5 * n * d
            })
            .fold(lo[1], f64::max);
        Basin {
            x0: lo[0],
            length: hi[0] - lo[0],
            column: 2.0 * scene.simulation.particle_radius,
            depth: top - lo[1],
        }
    }

    /// Linear theory's period of the first mode: T = 2π/ω, ω² = g k tanh(k h) with k = π/L
    /// ([`crate::ocean::dispersion`], g = 9.81 m/s²).
    pub fn linear_period(&self) -> f64 {
        2.0 * PI / crate::ocean::dispersion(PI / self.length, self.depth).0
    }
}

/// The first sloshing mode's amplitude a = (2/L) Σ_c (h_c − h̄) cos(π x_c / L) Δx: the surface's projection
/// on cos(π x/L), over columns c of width Δx ≈ 2r across the basin (x_c their centres from `x0`), h_c the
/// highest particle's y in the column and h̄ the mean of the h_c. Empty columns are left out.
pub fn mode_amplitude(positions: &[Vec3A], basin: &Basin) -> f64 {
    let n = (basin.length / basin.column).round().max(1.0) as usize;
    let dx = basin.length / n as f64;
    let mut top = vec![f64::NEG_INFINITY; n];
    for p in positions {
        let c = ((p.x as f64 - basin.x0) / dx).floor();
        if c >= 0.0 && (c as usize) < n {
            top[c as usize] = top[c as usize].max(p.y as f64);
        }
    }
    let wet: Vec<(usize, f64)> = top
        .iter()
        .enumerate()
        .filter(|(_, h)| h.is_finite())
        .map(|(c, &h)| (c, h))
        .collect();
    if wet.is_empty() {
        return 0.0;
    }
    let mean = wet.iter().map(|(_, h)| h).sum::<f64>() / wet.len() as f64;
    let sum: f64 = wet
        .iter()
        .map(|&(c, h)| (h - mean) * (PI * (c as f64 + 0.5) * dx / basin.length).cos())
        .sum();
    2.0 / basin.length * sum * dx
}

/// A damped cosine a(t) = A e^{−γ (t − t0)} cos(ω (t − t0) + φ) + c fitted to a record, t0 the first time of
/// the window it was fitted over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DampedFit {
    /// A, at the window's start t0.
    pub amplitude: f64,
    /// γ, 1/s.
    pub gamma: f64,
    /// ω, rad/s.
    pub omega: f64,
    pub phase: f64,
    pub offset: f64,
    pub t0: f64,
    /// The RMS of the residual over |A|.
    pub rms_relative: f64,
    /// Samples in the window.
    pub samples: usize,
}

impl DampedFit {
    /// T = 2π/ω, s.
    pub fn period(&self) -> f64 {
        2.0 * PI / self.omega
    }

    /// The amplitude lost per period, 1 − e^{−γT}.
    pub fn decay_per_period(&self) -> f64 {
        1.0 - (-self.gamma * self.period()).exp()
    }

    /// The fitted a(t).
    pub fn at(&self, t: f64) -> f64 {
        let s = t - self.t0;
        self.amplitude * (-self.gamma * s).exp() * (self.omega * s + self.phase).cos() + self.offset
    }
}

/// For fixed (γ, ω) the model is linear in (A cos φ, A sin φ, c): the least-squares coefficients
/// (p, q, c) of e^{−γs} cos ωs, −e^{−γs} sin ωs and 1 (normal equations, s = t − t0), and the sum of
/// squared residuals; None when the system is singular.
fn linear_part(s: &[f64], a: &[f64], gamma: f64, omega: f64) -> Option<([f64; 3], f64)> {
    let basis = |s: f64| {
        let e = (-gamma * s).exp();
        [e * (omega * s).cos(), -e * (omega * s).sin(), 1.0]
    };
    let (mut m, mut rhs) = ([[0.0f64; 3]; 3], [0.0f64; 3]);
    for (&s, &y) in s.iter().zip(a) {
        let b = basis(s);
        for i in 0..3 {
            rhs[i] += b[i] * y;
            for j in 0..3 {
                m[i][j] += b[i] * b[j];
            }
        }
    }
    let x = solve3(m, rhs)?;
    let sse = s
        .iter()
        .zip(a)
        .map(|(&s, &y)| {
            let b = basis(s);
            (y - (x[0] * b[0] + x[1] * b[1] + x[2] * b[2])).powi(2)
        })
        .sum();
    Some((x, sse))
}

/// Gaussian elimination with partial pivoting on a 3 × 3 system.
fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    let scale = m.iter().flatten().fold(0.0f64, |s, v| s.max(v.abs()));
    for col in 0..3 {
        let p = (col..3).max_by(|&i, &j| m[i][col].abs().total_cmp(&m[j][col].abs()))?;
        if m[p][col].abs() <= 1e-12 * scale {
            return None;
        }
        m.swap(col, p);
        r.swap(col, p);
        for row in col + 1..3 {
            let (pivot, f) = (m[col], m[row][col] / m[col][col]);
            for (v, p) in m[row].iter_mut().zip(pivot).skip(col) {
                *v -= f * p;
            }
            r[row] -= f * r[col];
        }
    }
    let mut x = [0.0; 3];
    for i in (0..3).rev() {
        let s: f64 = (i + 1..3).map(|k| m[i][k] * x[k]).sum();
        x[i] = (r[i] - s) / m[i][i];
    }
    Some(x)
}

/// Nelder and Mead's (1965) simplex minimisation of `f` in two dimensions from `x0` with a first simplex of
/// `step`, for `iterations` (reflection 1, expansion 2, contraction ½, shrink ½).
fn nelder_mead(
    f: impl Fn([f64; 2]) -> f64,
    x0: [f64; 2],
    step: [f64; 2],
    iterations: usize,
) -> [f64; 2] {
    let mut s: Vec<([f64; 2], f64)> = [x0, [x0[0] + step[0], x0[1]], [x0[0], x0[1] + step[1]]]
        .into_iter()
        .map(|x| (x, f(x)))
        .collect();
    let along =
        |a: [f64; 2], b: [f64; 2], t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
    for _ in 0..iterations {
        s.sort_by(|a, b| a.1.total_cmp(&b.1));
        let centre = [(s[0].0[0] + s[1].0[0]) / 2.0, (s[0].0[1] + s[1].0[1]) / 2.0];
        let worst = s[2].0;
        let r = along(centre, worst, -1.0);
        let fr = f(r);
        if fr < s[0].1 {
            let e = along(centre, worst, -2.0);
            let fe = f(e);
            s[2] = if fe < fr { (e, fe) } else { (r, fr) };
        } else if fr < s[1].1 {
            s[2] = (r, fr);
        } else {
            let c = along(centre, worst, 0.5);
            let fc = f(c);
            if fc < s[2].1 {
                s[2] = (c, fc);
            } else {
                let best = s[0].0;
                for v in &mut s[1..] {
                    v.0 = along(best, v.0, 0.5);
                    v.1 = f(v.0);
                }
            }
        }
    }
    s.sort_by(|a, b| a.1.total_cmp(&b.1));
    s[0].0
}

/// Fits [`DampedFit`] to the samples (t, a) of `record` with `window[0] ≤ t ≤ window[1]`: the linear part
/// by least squares ([`linear_part`]) for each (γ, ω), which are searched on a grid (ω from 0.6 to 1.6 ω0,
/// γT0 from −0.2 to 2.5, ω0 from the record's zero-down crossings, else `period_guess`), then refined by
/// [`nelder_mead`] on the sum of squared residuals. None with fewer than 8 samples or a flat record.
pub fn fit_damped_cosine(
    record: &[(f64, f64)],
    window: [f64; 2],
    period_guess: f64,
) -> Option<DampedFit> {
    let inside: Vec<(f64, f64)> = record
        .iter()
        .copied()
        .filter(|&(t, a)| t >= window[0] - 1e-9 && t <= window[1] + 1e-9 && a.is_finite())
        .collect();
    if inside.len() < 8 {
        return None;
    }
    let t0 = inside[0].0;
    let s: Vec<f64> = inside.iter().map(|p| p.0 - t0).collect();
    let a: Vec<f64> = inside.iter().map(|p| p.1).collect();
    let t0_period = zero_down_crossing(&s, &a)
        .map(|z| z.mean_period)
        .filter(|p| p.is_finite() && *p > 0.0)
        .unwrap_or(period_guess);
    let omega0 = 2.0 * PI / t0_period;
    let sse = |x: [f64; 2]| match x[1] > 0.0 {
        true => linear_part(&s, &a, x[0], x[1]).map_or(f64::INFINITY, |r| r.1),
        false => f64::INFINITY,
    };
    let (ng, nw) = (28, 51);
    let (g_lo, g_hi) = (-0.2 / t0_period, 2.5 / t0_period);
    let (w_lo, w_hi) = (0.6 * omega0, 1.6 * omega0);
    let grid = |i: usize, n: usize, lo: f64, hi: f64| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let mut best = ([0.0, omega0], f64::INFINITY);
    for i in 0..ng {
        for j in 0..nw {
            let x = [grid(i, ng, g_lo, g_hi), grid(j, nw, w_lo, w_hi)];
            let e = sse(x);
            if e < best.1 {
                best = (x, e);
            }
        }
    }
    let step = [
        (g_hi - g_lo) / (ng - 1) as f64,
        (w_hi - w_lo) / (nw - 1) as f64,
    ];
    let [gamma, omega] = nelder_mead(sse, best.0, step, 200);
    let ([p, q, c], e) = linear_part(&s, &a, gamma, omega)?;
    let amplitude = p.hypot(q);
    if amplitude <= 0.0 {
        return None;
    }
    Some(DampedFit {
        amplitude,
        gamma,
        omega,
        phase: q.atan2(p),
        offset: c,
        t0,
        rms_relative: (e / s.len() as f64).sqrt() / amplitude,
        samples: s.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_fit_recovers_a_noisy_damped_cosine() {
        let (amp, gamma, period, phase, offset) = (0.02, 0.35, 1.32, 0.7, 0.001);
        let omega = 2.0 * PI / period;
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let record: Vec<(f64, f64)> = (0..=75)
            .map(|k| {
                let t = k as f64 / 25.0;
                let noise = 0.05 * amp * (rng.gen::<f64>() - 0.5) * 2.0;
                (
                    t,
                    amp * (-gamma * t).exp() * (omega * t + phase).cos() + offset + noise,
                )
            })
            .collect();
        // A guess 20 % off: the zero crossings set ω0.
        let f = fit_damped_cosine(&record, [0.3, 3.0], 1.6).expect("a fit");
        assert!((f.gamma / gamma - 1.0).abs() < 0.05, "γ = {}", f.gamma);
        assert!(
            (f.period() / period - 1.0).abs() < 0.01,
            "T = {}",
            f.period()
        );
        let expected = amp * (-gamma * f.t0).exp();
        assert!(
            (f.amplitude / expected - 1.0).abs() < 0.03,
            "A = {}",
            f.amplitude
        );
        assert!(f.rms_relative < 0.05, "RMS/A = {}", f.rms_relative);
        let decay = 1.0 - (-gamma * period).exp();
        assert!(
            (f.decay_per_period() - decay).abs() < 0.02,
            "{}",
            f.decay_per_period()
        );
        assert!((f.at(1.0) - record[25].1).abs() < 0.1 * amp);
        assert_eq!(f.samples, 68);
    }

    #[test]
    fn an_undamped_cosine_fits_to_no_decay() {
        let record: Vec<(f64, f64)> = (0..100)
            .map(|k| {
                let t = k as f64 * 0.04;
                (t, 0.01 * (2.0 * PI * t / 1.1).cos())
            })
            .collect();
        let f = fit_damped_cosine(&record, [0.0, 4.0], 1.1).unwrap();
        assert!(f.gamma.abs() < 1e-4, "γ = {}", f.gamma);
        assert!((f.period() - 1.1).abs() < 1e-4);
        assert!(f.rms_relative < 1e-4);
        assert!(fit_damped_cosine(&record[..5], [0.0, 4.0], 1.1).is_none());
        assert!(fit_damped_cosine(&[(0.0, 0.0); 20], [0.0, 4.0], 1.1).is_none());
    }

    /// A surface of columns: one particle per column centre at height `h(x)` (and one below it).
    fn surface(basin: &Basin, h: impl Fn(f64) -> f64) -> Vec<Vec3A> {
        let n = (basin.length / basin.column).round() as usize;
        (0..n)
            .flat_map(|c| {
                let x = basin.x0 + (c as f64 + 0.5) * basin.column;
                [
                    Vec3A::new(x as f32, h(x) as f32, 0.1),
                    Vec3A::new(x as f32, (h(x) - 0.05) as f32, 0.1),
                ]
            })
            .collect()
    }

    #[test]
    fn the_mode_of_a_tilted_and_a_cosine_surface() {
        let basin = Basin {
            x0: -0.5,
            length: 1.0,
            column: 0.01,
            depth: 0.3,
        };
        // A plane tilted by slope s projects on cos(πx/L) as −4 s L/π².
        let s = 0.02;
        let tilted = surface(&basin, |x| 0.3 + s * x);
        let a = mode_amplitude(&tilted, &basin);
        let expected = -4.0 * s * basin.length / (PI * PI);
        assert!((a / expected - 1.0).abs() < 1e-3, "{a} against {expected}");
        // The mode itself, A cos(π (x − x0)/L), has amplitude A.
        let cosine = surface(&basin, |x| 0.3 + 0.015 * (PI * (x + 0.5)).cos());
        assert!((mode_amplitude(&cosine, &basin) - 0.015).abs() < 1e-5);
        // A flat surface has none; nor does an empty frame.
        assert!(mode_amplitude(&surface(&basin, |_| 0.3), &basin).abs() < 1e-7);
        assert_eq!(mode_amplitude(&[], &basin), 0.0);
    }

    #[test]
    fn the_sloshing_box_has_its_linear_period() {
        let scene: Scene = toml::from_str(
            "[simulation]\nparticle_radius = 0.01\n[container]\nmin = [0, 0, 0]\nmax = [1.0, 0.6, 0.3]\n\
             [[fluid]]\nmin = [0, 0, 0]\nmax = [1.0, 0.3, 0.3]\nvelocity = [0.2, 0, 0]\n",
        )
        .unwrap();
        let b = Basin::of(&scene);
        assert_eq!((b.x0, b.length, b.column), (0.0, 1.0, 0.02));
        // 14 layers at 0.02 … 0.28 m, the surface r above the top one.
        assert!((b.depth - 0.29).abs() < 1e-12, "{}", b.depth);
        // ω² = g k tanh(k h), k = π/L.
        let expected = 2.0 * PI / (9.81 * PI * (PI * 0.29f64).tanh()).sqrt();
        assert!((b.linear_period() - expected).abs() < 1e-12);
        assert!(
            (b.linear_period() - 1.3323).abs() < 1e-4,
            "{}",
            b.linear_period()
        );
    }
}
