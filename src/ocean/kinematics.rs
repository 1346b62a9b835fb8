//! Linear (Airy) kinematics of a tile's sea at any point and time, without the grid: the tile's waves as
//! a list of components, summed directly.
//!
//! Each nonzero h0(k) of the tile is one component a cos(ψ), ψ = k·x − ωt + φ, with a = 2|h0(k)| and
//! φ = arg h0(k) (the k and −k terms of the tile's sum, added: η = 2 Re Σ h0 e^{i(k·x − ωt)}). With still
//! water at y = 0 and the bottom at y = −d, first-order theory (e.g. Dean & Dalrymple, "Water Wave
//! Mechanics", ch. 4; DNV-RP-C205 §3.2.2) gives, per component:
//!
//! - elevation: η = a cos ψ;
//! - horizontal velocity: u = a ω cosh(k(y + d))/sinh(kd) cos ψ · k̂;
//! - vertical velocity: v = a ω sinh(k(y + d))/sinh(kd) sin ψ.
//!
//! (a ω / sinh(kd) = a g k / (ω cosh(kd)) by ω² = g k tanh(kd): the same as the cosh(k(y + d))/cosh(kd)
//! pressure profile.) Deep water (d = ∞) is the limit e^{ky} for both profiles. Above y = 0 the
//! profiles are extrapolated, as linear theory does; that is for the caller to decide on (e.g. Wheeler
//! stretching).

use super::tile::Tile;

/// One linear wave: a cos(k·x − ωt + φ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Component {
    /// a (m).
    pub amplitude: f64,
    /// k (rad/m), (x, z).
    pub k: [f64; 2],
    /// ω (rad/s).
    pub omega: f64,
    /// φ (rad).
    pub phase: f64,
}

/// The sea as a sum of components over water of depth d.
#[derive(Clone, Debug, PartialEq)]
pub struct Kinematics {
    pub components: Vec<Component>,
    pub depth: f64,
}

/// Elevation and velocity at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// η (m) above the point's (x, z).
    pub elevation: f64,
    /// (u_x, v, u_z) (m/s) at the point's (x, y, z).
    pub velocity: [f64; 3],
}

impl Kinematics {
    /// Every wave of the tile (its nonzero h0), in the tile's index order: at the grid points and any
    /// time the components' elevation is the tile's.
    pub fn from_tile(tile: &Tile) -> Kinematics {
        let k = tile.world_wave_vectors();
        let components = tile
            .amplitudes()
            .iter()
            .zip(&k)
            .zip(tile.frequencies())
            .filter(|((h, _), _)| h.norm_sqr() > 0.0)
            .map(|((h, &k), &omega)| Component {
                amplitude: 2.0 * h.norm(),
                k,
                omega,
                phase: h.arg(),
            })
            .collect();
        Kinematics {
            components,
            depth: tile.params.depth,
        }
    }

    /// The `n` components of largest amplitude a (ties to the lower index), kept in their order here,
    /// so the sums stay in the tile's index order. The kept set's m0 = Σ a²/2 is the most of the sea's
    /// m0 any `n` components hold.
    pub fn strongest(&self, n: usize) -> Kinematics {
        let mut order: Vec<usize> = (0..self.components.len()).collect();
        order.sort_by(|&a, &b| {
            let (x, y) = (self.components[a].amplitude, self.components[b].amplitude);
            y.total_cmp(&x).then(a.cmp(&b))
        });
        order.truncate(n);
        order.sort_unstable();
        Kinematics {
            components: order.iter().map(|&i| self.components[i]).collect(),
            depth: self.depth,
        }
    }

    /// Hs = 4 √m0 of the components, m0 = Σ a²/2 (the variance of a cos ψ is a²/2).
    pub fn hs(&self) -> f64 {
        let m0: f64 = self
            .components
            .iter()
            .map(|c| c.amplitude * c.amplitude / 2.0)
            .sum();
        4.0 * m0.sqrt()
    }

    /// η(x, z, t) = Σ a cos ψ.
    pub fn elevation(&self, x: f64, z: f64, t: f64) -> f64 {
        self.components
            .iter()
            .map(|c| c.amplitude * psi(c, x, z, t).cos())
            .sum()
    }

    /// Elevation above (x, z) and velocity at (x, y, z), summed in component order.
    pub fn sample(&self, p: [f64; 3], t: f64) -> Sample {
        let mut out = Sample {
            elevation: 0.0,
            velocity: [0.0; 3],
        };
        let column = self.column(p[0], p[2], t);
        out.elevation = column.elevation;
        out.velocity = column.velocity(p[1]);
        out
    }
}

/// The components' phases at one (x, z) and time, for velocities at many depths there: what a column of
/// points shares is computed once ([`Kinematics::column`]).
pub struct Column<'a> {
    kinematics: &'a Kinematics,
    /// Per component: |k|, a ω cos ψ / |k|, a ω sin ψ, e^{−2kd}, 1/(1 − e^{−2kd}).
    terms: Vec<[f64; 5]>,
    /// η above the column, Σ a cos ψ.
    pub elevation: f64,
}

impl Column<'_> {
    /// The velocity (u_x, v, u_z) at height y of the column, summed in component order, with one
    /// exponential per component: cosh(k(y + d))/sinh(kd) and sinh(k(y + d))/sinh(kd) written as
    /// (e ± e^{−2kd}/e)/(1 − e^{−2kd}), e = e^{ky}, so that neither overflows for large kd (and d = ∞
    /// gives e^{ky} for both).
    pub fn velocity(&self, y: f64) -> [f64; 3] {
        let mut out = [[0.0; 3]];
        self.velocities(&[y], &mut out);
        out[0]
    }

    /// [`Self::velocity`] at each of the heights `ys` into `out`, each height summed in component order
    /// as there. Along a run of equally spaced heights (to 10⁻⁹ of the spacing, as a lattice column's
    /// are) e^{ky} is carried by one factor e^{kΔy} per step instead of an exponential per height; each
    /// change of spacing takes a new exponential.
    pub fn velocities(&self, ys: &[f64], out: &mut [[f64; 3]]) {
        out.iter_mut().for_each(|o| *o = [0.0; 3]);
        let Some(&first) = ys.first() else { return };
        for (c, t) in self.kinematics.components.iter().zip(&self.terms) {
            let (mut e, mut inv) = {
                let e = (t[0] * first).exp();
                (e, 1.0 / e)
            };
            let (mut step, mut q, mut inv_q) = (f64::NAN, 1.0, 1.0);
            for (j, (o, &y)) in out.iter_mut().zip(ys).enumerate() {
                if j > 0 {
                    let dy = y - ys[j - 1];
                    if (dy - step).abs() <= 1e-9 * step.abs() {
                        e *= q;
                        inv *= inv_q;
                    } else {
                        step = dy;
                        q = (t[0] * dy).exp();
                        inv_q = 1.0 / q;
                        e = (t[0] * y).exp();
                        inv = 1.0 / e;
                    }
                }
                let reflected = if t[3] > 0.0 { t[3] * inv } else { 0.0 };
                let (ch, sh) = ((e + reflected) * t[4], (e - reflected) * t[4]);
                o[0] += t[1] * ch * c.k[0];
                o[1] += t[2] * sh;
                o[2] += t[1] * ch * c.k[1];
            }
        }
    }
}

/// The time-independent part of a component's velocity profile: |k|, e^{−2kd} and 1/(1 − e^{−2kd}).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    k: f64,
    bottom: f64,
    scale: f64,
}

impl Kinematics {
    /// Each component's [`Profile`], for [`Self::column_with`].
    pub fn profiles(&self) -> Vec<Profile> {
        (self.components.iter())
            .map(|c| {
                let k = c.k[0].hypot(c.k[1]);
                let bottom = (-2.0 * k * self.depth).exp();
                Profile {
                    k,
                    bottom,
                    scale: 1.0 / (1.0 - bottom),
                }
            })
            .collect()
    }

    /// The column at (x, z) and time t: η there, and each component's phase terms.
    pub fn column(&self, x: f64, z: f64, t: f64) -> Column<'_> {
        self.column_with(&self.profiles(), x, z, t)
    }

    /// [`Self::column`] with the components' `profiles` computed once ([`Self::profiles`]), for a
    /// caller that asks for many columns: only the phases are left per column.
    pub fn column_with(&self, profiles: &[Profile], x: f64, z: f64, t: f64) -> Column<'_> {
        let mut elevation = 0.0;
        let terms = (self.components.iter().zip(profiles))
            .map(|(c, p)| {
                let (s, co) = psi(c, x, z, t).sin_cos();
                elevation += c.amplitude * co;
                [
                    p.k,
                    c.amplitude * c.omega * co / p.k,
                    c.amplitude * c.omega * s,
                    p.bottom,
                    p.scale,
                ]
            })
            .collect();
        Column {
            kinematics: self,
            terms,
            elevation,
        }
    }
}

/// ψ = k·x − ωt + φ.
fn psi(c: &Component, x: f64, z: f64, t: f64) -> f64 {
    c.k[0] * x + c.k[1] * z - c.omega * t + c.phase
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocean::spectrum::{dispersion, Spectrum, Spreading};
    use crate::ocean::tile::TileParams;

    fn tile(depth: f64) -> Tile {
        let s = Spectrum::jonswap(1.5, 6.0, 3.3, Spreading::new(1.0, -0.7));
        Tile::new(
            &s,
            TileParams {
                n: 32,
                size: 300.0,
                depth,
                choppiness: 1.0,
                seed: 11,
                band: crate::ocean::tile::WHOLE_SPECTRUM,
                shared_with: Vec::new(),
                rotation: 0.0,
                cascade: 0,
            },
        )
        .unwrap()
    }

    #[test]
    fn elevation_is_the_tiles_at_grid_points_and_periodic() {
        let tile = tile(20.0);
        let kin = Kinematics::from_tile(&tile);
        let (n, l, t) = (32, 300.0, 4.25);
        let eta = tile.elevation(t);
        let scale = eta.iter().fold(0.0f64, |m, e| m.max(e.abs()));
        for j in 0..n {
            for i in 0..n {
                let (x, z) = (i as f64 * l / n as f64, j as f64 * l / n as f64);
                let direct = kin.elevation(x, z, t);
                assert!(
                    (direct - eta[j * n + i]).abs() < 1e-12 * scale,
                    "({i}, {j}): {direct} {}",
                    eta[j * n + i]
                );
                // The seam: the first column and row of the direct sum wrap to x + L, z + L.
                if i == 0 || j == 0 {
                    let wrapped = kin.elevation(
                        x + l * f64::from(u8::from(i == 0)),
                        z + l * f64::from(u8::from(j == 0)),
                        t,
                    );
                    assert!((wrapped - direct).abs() < 1e-12 * scale, "seam ({i}, {j})");
                }
            }
        }
        let at = kin.sample([37.0, -3.0, 101.0], t);
        assert_eq!(at.elevation, kin.elevation(37.0, 101.0, t));
    }

    /// The 256 strongest of the default `[ocean]` sea's 256² tile (JONSWAP Hs = 0.1 m, Tp = 1.2 s,
    /// γ = 3.3, s = 10, L = 20 m, deep water): Hs of the kept set within 5 % of the full set's; the
    /// kept amplitudes are each ≥ every dropped one; ties go to the lower index and the order is kept.
    #[test]
    fn strongest_components_keep_the_sea() {
        let s = Spectrum::jonswap(0.1, 1.2, 3.3, Spreading::new(10.0, 0.0));
        let params = TileParams {
            n: 256,
            size: 20.0,
            depth: f64::INFINITY,
            choppiness: 1.0,
            seed: 0,
            band: crate::ocean::tile::WHOLE_SPECTRUM,
            shared_with: Vec::new(),
            rotation: 0.0,
            cascade: 0,
        };
        let full = Kinematics::from_tile(&Tile::new(&s, params).unwrap());
        let kept = full.strongest(256);
        assert_eq!(kept.components.len(), 256);
        let ratio = kept.hs() / full.hs();
        eprintln!(
            "strongest 256 of {}: Hs {:.5} m of {:.5} m (ratio {ratio:.4})",
            full.components.len(),
            kept.hs(),
            full.hs()
        );
        assert!(ratio > 0.95 && ratio <= 1.0, "ratio {ratio}");
        let weakest_kept = kept
            .components
            .iter()
            .map(|c| c.amplitude)
            .fold(f64::INFINITY, f64::min);
        let dropped = full
            .components
            .iter()
            .filter(|c| !kept.components.contains(c))
            .map(|c| c.amplitude)
            .fold(0.0, f64::max);
        assert!(weakest_kept >= dropped);
        let position = |c: &Component| full.components.iter().position(|f| f == c).unwrap();
        assert!(kept
            .components
            .windows(2)
            .all(|w| position(&w[0]) < position(&w[1])));
        // Ties: equal amplitudes keep the lower indices.
        let c = |phase: f64| Component {
            amplitude: 1.0,
            k: [1.0, 0.0],
            omega: 1.0,
            phase,
        };
        let tied = Kinematics {
            components: vec![c(0.0), c(1.0), c(2.0)],
            depth: 5.0,
        };
        assert_eq!(tied.strongest(2).components, vec![c(0.0), c(1.0)]);
        assert_eq!(full.strongest(0).components.len(), 0);
        assert_eq!(tied.strongest(9), tied);
    }

    #[test]
    fn one_component_has_the_airy_velocities() {
        let (d, k) = (8.0, 0.3);
        let omega = dispersion(k, d).0;
        let c = Component {
            amplitude: 0.2,
            k: [k * 0.6, k * 0.8],
            omega,
            phase: 0.0,
        };
        let kin = Kinematics {
            components: vec![c],
            depth: d,
        };
        // Under the crest (ψ = 0) at the still-water level: u = a ω coth(kd) k̂, v = 0.
        let top = kin.sample([0.0, 0.0, 0.0], 0.0);
        let u = 0.2 * omega / (k * d).tanh();
        assert!(
            (top.velocity[0] - 0.6 * u).abs() < 1e-14 && (top.velocity[2] - 0.8 * u).abs() < 1e-14
        );
        assert!(top.velocity[1].abs() < 1e-15);
        // At the bottom the vertical velocity vanishes for any phase; a quarter period on, v = a ω at y = 0.
        let quarter = std::f64::consts::PI / (2.0 * omega);
        assert!(kin.sample([1.0, -d, 2.0], 0.7).velocity[1].abs() < 1e-15);
        assert!((kin.sample([0.0, 0.0, 0.0], -quarter).velocity[1] - 0.2 * omega).abs() < 1e-12);
        // The free surface moves with the fluid (linearised): ∂η/∂t = v at y = 0.
        let h = 1e-5;
        let deta =
            (kin.elevation(3.0, 1.0, 2.0 + h) - kin.elevation(3.0, 1.0, 2.0 - h)) / (2.0 * h);
        assert!((deta - kin.sample([3.0, 0.0, 1.0], 2.0).velocity[1]).abs() < 1e-8);
        // Deep water: both profiles are e^{ky}.
        let deep = Kinematics {
            depth: f64::INFINITY,
            ..kin.clone()
        };
        let v = deep.sample([0.0, -2.0, 0.0], 0.0).velocity;
        assert!((v[0].hypot(v[2]) - 0.2 * omega * (-2.0 * k).exp()).abs() < 1e-14);
    }

    /// The lattice column's pass gives each height's velocity as the one-height sum does, to rounding.
    #[test]
    fn a_column_of_heights_is_each_heights_velocity() {
        let kin = Kinematics {
            components: (1..=40)
                .map(|i| Component {
                    amplitude: 0.1 / i as f64,
                    k: [0.5 * i as f64, 0.1 * (i % 7) as f64],
                    omega: (9.81 * 0.5 * i as f64).sqrt(),
                    phase: 0.37 * i as f64,
                })
                .collect(),
            depth: 0.48,
        };
        let column = kin.column(0.7, -0.2, 3.1);
        let ys: Vec<f64> = (0..12)
            .map(|j| -0.48 + 0.04 * j as f64)
            .chain([0.0, 0.013, 0.05])
            .collect();
        let mut out = vec![[0.0; 3]; ys.len()];
        column.velocities(&ys, &mut out);
        for (y, o) in ys.iter().zip(&out) {
            let want = column.velocity(*y);
            for a in 0..3 {
                assert!(
                    (o[a] - want[a]).abs() <= 1e-12 * (1.0 + want[a].abs()),
                    "at y = {y}: {o:?} against {want:?}"
                );
            }
        }
    }
}
