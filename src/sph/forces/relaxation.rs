//! Relaxation zones (Jacobsen, Fuhrman and Fredsøe 2012, Eqs. 4–5; as waves2Foam and DualSPHysics use
//! them): in a band at a tank side the velocity is blended towards a target each step,
//!
//! u ← α u + (1 − α) u_target,   α(χ) = 1 − (e^{χ^3.5} − 1)/(e − 1),
//!
//! where χ runs from 0 at the band's inner edge (α = 1: the water as computed) to 1 at the wall (α = 0:
//! the target). A target of still water is a numerical beach; a wave target both makes the wave and
//! absorbs what comes back, since whatever differs from the target is blended away. Only velocities are
//! blended: the water level follows through the density solve (continuity).
//!
//! The target is evaluated on a lattice over the band once per step and interpolated at the particles
//! (trilinear), so a target of many waves (the spectral ocean) costs per lattice node, not per particle;
//! only the nodes of cells holding water are evaluated.
//! The blend is a function of the positions, the velocities and the time only: the unit has no state of
//! its own to checkpoint, and each particle is written by itself (the same bytes on any thread count).

use super::force::{Flow, Force};
use glam::Vec3A;
use rayon::prelude::*;
use std::sync::Arc;

/// The velocity a zone blends towards, at a point and a time.
pub trait Target: Send + Sync {
    /// u_target(x, t), m/s.
    fn velocity(&self, x: Vec3A, t: f64) -> Vec3A;

    /// u_target at the heights `ys` of the vertical line through (x, z), into `out`: for targets whose
    /// points on one vertical share work (a sea's phases). Default: [`Target::velocity`] at each.
    fn column(&self, x: f32, z: f32, ys: &[f32], t: f64, out: &mut [Vec3A]) {
        for (o, &y) in out.iter_mut().zip(ys) {
            *o = self.velocity(Vec3A::new(x, y, z), t);
        }
    }
}

/// One band: the box from `min` to `max`, leaning on the wall at `axis`'s `min` (sign −1) or `max`
/// (sign +1) side, with the target and the lattice spacing it is sampled on.
#[derive(Clone)]
pub struct Zone {
    pub min: Vec3A,
    pub max: Vec3A,
    /// 0 = x, 2 = z.
    pub axis: usize,
    /// +1: the wall is at `max[axis]`; −1: at `min[axis]`.
    pub sign: f32,
    pub target: Arc<dyn Target>,
    /// The target lattice's spacing, m.
    pub spacing: f32,
}

impl std::fmt::Debug for Zone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Zone")
            .field("min", &self.min)
            .field("max", &self.max)
            .field("axis", &self.axis)
            .field("sign", &self.sign)
            .field("spacing", &self.spacing)
            .finish_non_exhaustive()
    }
}

/// Jacobsen's weight of the computed velocity, α(χ) = 1 − (e^{χ^3.5} − 1)/(e − 1), χ ∈ [0, 1] (Eq. 5).
pub fn alpha(chi: f32) -> f32 {
    let chi = chi.clamp(0.0, 1.0);
    1.0 - ((chi.powf(3.5)).exp() - 1.0) / (std::f32::consts::E - 1.0)
}

impl Zone {
    /// χ of the point `x`: 0 at the inner edge, 1 at the wall; `None` outside the band.
    pub fn chi(&self, x: Vec3A) -> Option<f32> {
        if x.cmplt(self.min).any() || x.cmpgt(self.max).any() {
            return None;
        }
        let (lo, hi) = (self.min[self.axis], self.max[self.axis]);
        let s = (x[self.axis] - lo) / (hi - lo);
        Some(if self.sign > 0.0 { s } else { 1.0 - s })
    }

    /// Nodes per axis of the target lattice (at least 2).
    fn nodes(&self) -> [usize; 3] {
        let e = self.max - self.min;
        [0, 1, 2].map(|a| ((e[a] / self.spacing).ceil() as usize).max(1) + 1)
    }

    /// The lattice's node `[i, j, k]`.
    fn node(&self, n: [usize; 3], ijk: [usize; 3]) -> Vec3A {
        let e = self.max - self.min;
        let f = |a: usize| self.min[a] + e[a] * ijk[a] as f32 / (n[a] - 1) as f32;
        Vec3A::new(f(0), f(1), f(2))
    }
}

/// The zones of a run and their target lattices of the current step.
pub struct Relaxation {
    zones: Vec<Zone>,
    lattices: Vec<Vec<Vec3A>>,
}

/// The unit for `zones`; none for no zones.
pub fn build(zones: &[Zone]) -> Option<Box<dyn Force>> {
    (!zones.is_empty()).then(|| {
        Box::new(Relaxation {
            zones: zones.to_vec(),
            lattices: vec![Vec::new(); zones.len()],
        }) as Box<dyn Force>
    })
}

/// The lattice cell holding `x` (its lowest node) and `x`'s place in it, each coordinate in [0, 1].
fn cell(zone: &Zone, n: [usize; 3], x: Vec3A) -> ([usize; 3], [f32; 3]) {
    let e = zone.max - zone.min;
    let mut base = [0usize; 3];
    let mut frac = [0f32; 3];
    for a in 0..3 {
        let s = ((x[a] - zone.min[a]) / e[a]).clamp(0.0, 1.0) * (n[a] - 1) as f32;
        let i = (s.floor() as usize).min(n[a] - 2);
        base[a] = i;
        frac[a] = s - i as f32;
    }
    (base, frac)
}

/// Corner `c` (bit a set: +1 along axis a) of the cell at `base`, as a node index (x fastest).
fn corner(n: [usize; 3], base: [usize; 3], c: usize) -> usize {
    let d = [c & 1, (c >> 1) & 1, (c >> 2) & 1];
    (base[0] + d[0]) + n[0] * ((base[1] + d[1]) + n[1] * (base[2] + d[2]))
}

/// Trilinear interpolation of `values` (x fastest, then y, then z) on `zone`'s lattice at `x`.
fn interpolate(zone: &Zone, n: [usize; 3], values: &[Vec3A], x: Vec3A) -> Vec3A {
    let (base, frac) = cell(zone, n, x);
    (0..8)
        .map(|c| {
            let w: f32 = (0..3)
                .map(|a| match (c >> a) & 1 {
                    1 => frac[a],
                    _ => 1.0 - frac[a],
                })
                .product();
            w * values[corner(n, base, c)]
        })
        .fold(Vec3A::ZERO, |u, t| u + t)
}

impl Relaxation {
    /// u ← α u + (1 − α) u_target at positions `x` and `time` (Eq. 4). Where bands overlap (a corner)
    /// the zones apply in the scene's order.
    pub fn relax(&mut self, x: &[Vec3A], v: &mut [Vec3A], time: f64) {
        for (zone, lattice) in self.zones.iter().zip(self.lattices.iter_mut()) {
            let n = zone.nodes();
            // Only the nodes of cells that hold a particle are evaluated (the air above the water and
            // the inside of solids cost nothing); which nodes that is depends on the positions alone.
            let mut used = vec![false; n[0] * n[1] * n[2]];
            for &p in x {
                if zone.chi(p).is_some() {
                    let (base, _) = cell(zone, n, p);
                    for c in 0..8 {
                        used[corner(n, base, c)] = true;
                    }
                }
            }
            // Column by column (node (i, j, k) at index i + n0 (j + n1 k), j the height), each column's
            // used nodes in one call: a sea's phases are shared by every height of a column.
            let index = |i: usize, j: usize, k: usize| i + n[0] * (j + n[1] * k);
            let columns: Vec<(Vec<usize>, Vec<Vec3A>)> = (0..n[0] * n[2])
                .into_par_iter()
                .map(|col| {
                    let (i, k) = (col % n[0], col / n[0]);
                    let js: Vec<usize> = (0..n[1]).filter(|&j| used[index(i, j, k)]).collect();
                    let mut values = vec![Vec3A::ZERO; js.len()];
                    if let Some(&j0) = js.first() {
                        let p = zone.node(n, [i, j0, k]);
                        let ys: Vec<f32> = js.iter().map(|&j| zone.node(n, [i, j, k]).y).collect();
                        zone.target.column(p.x, p.z, &ys, time, &mut values);
                    }
                    (js, values)
                })
                .collect();
            let mut values = vec![Vec3A::ZERO; used.len()];
            for (col, (js, column)) in columns.into_iter().enumerate() {
                let (i, k) = (col % n[0], col / n[0]);
                for (j, v) in js.into_iter().zip(column) {
                    values[index(i, j, k)] = v;
                }
            }
            *lattice = values;
            let values = &lattice[..];
            v.par_iter_mut().zip(x.par_iter()).for_each(|(v, &x)| {
                if let Some(chi) = zone.chi(x) {
                    let a = alpha(chi);
                    *v = a * *v + (1.0 - a) * interpolate(zone, n, values, x);
                }
            });
        }
    }
}

impl Force for Relaxation {
    /// [`Relaxation::relax`] at the start-of-step positions and time, before v += Δt a.
    fn commit(&mut self, flow: &Flow, v: &mut [Vec3A], _dt: f32) {
        self.relax(flow.x, v, flow.time);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Linear;

    impl Target for Linear {
        fn velocity(&self, x: Vec3A, t: f64) -> Vec3A {
            Vec3A::new(2.0 * x.x - x.y + 0.5 * x.z, t as f32, -x.x * 0.25)
        }
    }

    fn zone(sign: f32) -> Zone {
        Zone {
            min: Vec3A::new(1.0, 0.0, -0.5),
            max: Vec3A::new(2.0, 1.0, 0.5),
            axis: 0,
            sign,
            target: Arc::new(Linear),
            spacing: 0.3,
        }
    }

    #[test]
    fn jacobsen_weight_runs_from_one_at_the_inner_edge_to_zero_at_the_wall() {
        assert!((alpha(0.0) - 1.0).abs() < 1e-7);
        assert!(alpha(1.0).abs() < 1e-6);
        let mut last = 1.0;
        for i in 1..=100 {
            let a = alpha(i as f32 / 100.0);
            assert!(a < last, "α must fall monotonically: α({}) = {a}", i);
            last = a;
        }
        // Half way in, most of the computed water is kept (the e^{χ^3.5} ramp is gentle at first).
        assert!((alpha(0.5) - 0.9462).abs() < 1e-3, "{}", alpha(0.5));
    }

    #[test]
    fn chi_is_measured_from_the_inner_edge_towards_the_wall() {
        let plus = zone(1.0);
        let minus = zone(-1.0);
        let p = Vec3A::new(1.25, 0.5, 0.0);
        assert!((plus.chi(p).unwrap() - 0.25).abs() < 1e-6);
        assert!((minus.chi(p).unwrap() - 0.75).abs() < 1e-6);
        assert!(plus.chi(Vec3A::new(0.99, 0.5, 0.0)).is_none());
        assert!(plus.chi(Vec3A::new(1.5, 1.01, 0.0)).is_none());
    }

    #[test]
    fn the_lattice_reproduces_a_linear_target_and_the_blend_follows_eq_4() {
        let z = zone(1.0);
        let n = z.nodes();
        let mut values = vec![Vec3A::ZERO; n[0] * n[1] * n[2]];
        for (idx, v) in values.iter_mut().enumerate() {
            let ijk = [idx % n[0], (idx / n[0]) % n[1], idx / (n[0] * n[1])];
            *v = Linear.velocity(z.node(n, ijk), 0.7);
        }
        for p in [
            Vec3A::new(1.01, 0.13, -0.42),
            Vec3A::new(1.77, 0.91, 0.33),
            Vec3A::new(2.0, 1.0, 0.5),
        ] {
            let u = interpolate(&z, n, &values, p);
            assert!((u - Linear.velocity(p, 0.7)).length() < 1e-5, "{u} at {p}");
        }
        // The unit blends with α(χ) at each particle and leaves the rest alone.
        let mut unit = Relaxation {
            zones: vec![z.clone()],
            lattices: vec![Vec::new()],
        };
        let x = vec![
            Vec3A::new(0.5, 0.5, 0.0),
            Vec3A::new(1.5, 0.5, 0.0),
            Vec3A::new(2.0, 0.5, 0.0),
        ];
        let v0 = Vec3A::new(0.3, -0.2, 0.1);
        let mut v = vec![v0; 3];
        unit.relax(&x, &mut v, 0.7);
        assert_eq!(v[0], v0, "outside the band nothing changes");
        let a = alpha(0.5);
        let want = a * v0 + (1.0 - a) * Linear.velocity(x[1], 0.7);
        assert!((v[1] - want).length() < 1e-5, "{} vs {want}", v[1]);
        assert!((v[2] - Linear.velocity(x[2], 0.7)).length() < 1e-5);
    }
}
