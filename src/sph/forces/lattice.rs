//! A regular lattice over a box, with trilinear interpolation: where the relaxation zones and the
//! guidance sample their target velocities (and the guidance its weight), so that a target of many
//! waves costs per node, not per particle. Nodes are indexed x fastest, then y, then z.
//!
//! [`Sampled`] also samples a target in time: at the fixed times t_k = k Δτ (Δτ = [`SAMPLE_INTERVAL`]),
//! interpolated linearly between them, so a step costs the target's evaluation only when it enters a new
//! interval (once in Δτ/Δt steps) and the velocities are still a function of x and t alone, the same
//! whatever the steps.

use super::target::Target;
use glam::Vec3A;
use rayon::prelude::*;

/// The lattice from `min` to `max` with `nodes` nodes per axis (at least 2), spacing at most the one asked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    pub min: Vec3A,
    pub max: Vec3A,
    pub nodes: [usize; 3],
}

impl Lattice {
    /// The lattice of spacing at most `spacing` over `[min, max]`.
    pub fn new(min: Vec3A, max: Vec3A, spacing: f32) -> Self {
        Self::with_spacings(min, max, Vec3A::splat(spacing))
    }

    /// The lattice of spacing at most `spacing[a]` along each axis a over `[min, max]`.
    pub fn with_spacings(min: Vec3A, max: Vec3A, spacing: Vec3A) -> Self {
        let e = max - min;
        let nodes = [0, 1, 2].map(|a| ((e[a] / spacing[a]).ceil() as usize).max(1) + 1);
        Self { min, max, nodes }
    }

    pub fn len(&self) -> usize {
        self.nodes[0] * self.nodes[1] * self.nodes[2]
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The spacing along each axis.
    pub fn spacing(&self) -> Vec3A {
        let e = self.max - self.min;
        Vec3A::new(
            e.x / (self.nodes[0] - 1) as f32,
            e.y / (self.nodes[1] - 1) as f32,
            e.z / (self.nodes[2] - 1) as f32,
        )
    }

    /// The index of node `[i, j, k]`.
    pub fn index(&self, [i, j, k]: [usize; 3]) -> usize {
        i + self.nodes[0] * (j + self.nodes[1] * k)
    }

    /// The node `[i, j, k]` of `index`.
    pub fn ijk(&self, index: usize) -> [usize; 3] {
        let n = self.nodes;
        [index % n[0], (index / n[0]) % n[1], index / (n[0] * n[1])]
    }

    /// The position of node `[i, j, k]`.
    pub fn node(&self, ijk: [usize; 3]) -> Vec3A {
        let e = self.max - self.min;
        let f = |a: usize| self.min[a] + e[a] * ijk[a] as f32 / (self.nodes[a] - 1) as f32;
        Vec3A::new(f(0), f(1), f(2))
    }

    /// The cell holding `x` (its lowest node, `x` clamped into the box) and `x`'s place in it, each
    /// coordinate in [0, 1].
    pub fn cell(&self, x: Vec3A) -> ([usize; 3], [f32; 3]) {
        let e = self.max - self.min;
        let mut base = [0usize; 3];
        let mut frac = [0f32; 3];
        for a in 0..3 {
            let n = self.nodes[a];
            let s = ((x[a] - self.min[a]) / e[a]).clamp(0.0, 1.0) * (n - 1) as f32;
            let i = (s.floor() as usize).min(n - 2);
            base[a] = i;
            frac[a] = s - i as f32;
        }
        (base, frac)
    }

    /// Corner `c` (bit a set: +1 along axis a) of the cell at `base`, as a node index.
    pub fn corner(&self, base: [usize; 3], c: usize) -> usize {
        self.index([
            base[0] + (c & 1),
            base[1] + ((c >> 1) & 1),
            base[2] + ((c >> 2) & 1),
        ])
    }

    /// The node indices of the cell holding `x` with their trilinear weights.
    pub fn corners(&self, x: Vec3A) -> [(usize, f32); 8] {
        let (base, frac) = self.cell(x);
        std::array::from_fn(|c| {
            let w: f32 = (0..3)
                .map(|a| match (c >> a) & 1 {
                    1 => frac[a],
                    _ => 1.0 - frac[a],
                })
                .product();
            (self.corner(base, c), w)
        })
    }

    /// Trilinear interpolation of node `values` at `x`.
    pub fn interpolate<T>(&self, values: &[T], x: Vec3A) -> T
    where
        T: Copy + Default + std::ops::Add<Output = T> + std::ops::Mul<f32, Output = T>,
    {
        self.corners(x)
            .into_iter()
            .fold(T::default(), |u, (i, w)| u + values[i] * w)
    }

    /// Marks the corners of every cell that holds one of `points`.
    pub fn used_by(&self, points: impl IntoIterator<Item = Vec3A>) -> Vec<bool> {
        let mut used = vec![false; self.len()];
        for p in points {
            let (base, _) = self.cell(p);
            for c in 0..8 {
                used[self.corner(base, c)] = true;
            }
        }
        used
    }

    /// `target`'s velocity at time `t` at the nodes marked `used` (zero at the others), column by column:
    /// each vertical line's used nodes in one call, since a sea's phases are shared by every height of a
    /// column. Only the nodes of cells holding water are evaluated, so the air above the water and the
    /// inside of solids cost nothing; which nodes that is depends on the positions alone.
    pub fn sample(&self, target: &dyn Target, used: &[bool], t: f64) -> Vec<Vec3A> {
        let n = self.nodes;
        let columns: Vec<(Vec<usize>, Vec<Vec3A>)> = (0..n[0] * n[2])
            .into_par_iter()
            .map(|col| {
                let (i, k) = (col % n[0], col / n[0]);
                let js: Vec<usize> = (0..n[1]).filter(|&j| used[self.index([i, j, k])]).collect();
                let mut values = vec![Vec3A::ZERO; js.len()];
                if let Some(&j0) = js.first() {
                    let p = self.node([i, j0, k]);
                    let ys: Vec<f32> = js.iter().map(|&j| self.node([i, j, k]).y).collect();
                    target.column(p.x, p.z, &ys, t, &mut values);
                }
                (js, values)
            })
            .collect();
        let mut values = vec![Vec3A::ZERO; self.len()];
        for (col, (js, column)) in columns.into_iter().enumerate() {
            let (i, k) = (col % n[0], col / n[0]);
            for (j, v) in js.into_iter().zip(column) {
                values[self.index([i, j, k])] = v;
            }
        }
        values
    }
}

/// Δτ, s: the time between two samples of a target. Linear interpolation in time errs by at most
/// (ωΔτ)²/8 of a wave's amplitude: 1.1·10⁻³ at a period of 1.35 s, 8·10⁻³ at 0.5 s.
pub const SAMPLE_INTERVAL: f64 = 0.02;

/// A target on a lattice at the times t_k = k Δτ: the nodes' values at the two sample times around the
/// current time, each node evaluated when a step first needs it (which nodes were needed before does not
/// change a value: each is the target's at its node and sample time).
pub struct Sampled {
    pub lattice: Lattice,
    /// The interval k of the samples held, t_k ≤ t < t_{k+1}.
    interval: Option<i64>,
    /// The values at t_k and t_{k+1}, and which nodes hold one.
    values: [Vec<Vec3A>; 2],
    have: [Vec<bool>; 2],
}

impl Sampled {
    pub fn new(lattice: Lattice) -> Self {
        Self {
            lattice,
            interval: None,
            values: [Vec::new(), Vec::new()],
            have: [Vec::new(), Vec::new()],
        }
    }

    /// `target` at time `t` at the nodes marked `used` (zero at the others): the linear interpolation
    /// between its values at t_k and t_{k+1}, each sampled column by column ([`Lattice::sample`]).
    pub fn at(&mut self, target: &dyn Target, used: &[bool], t: f64) -> Vec<Vec3A> {
        let k = (t / SAMPLE_INTERVAL).floor() as i64;
        let n = self.lattice.len();
        match self.interval {
            Some(held) if held == k => {}
            Some(held) if held + 1 == k => {
                self.values.swap(0, 1);
                self.have.swap(0, 1);
                self.values[1] = vec![Vec3A::ZERO; n];
                self.have[1] = vec![false; n];
            }
            _ => {
                self.values = [vec![Vec3A::ZERO; n], vec![Vec3A::ZERO; n]];
                self.have = [vec![false; n], vec![false; n]];
            }
        }
        self.interval = Some(k);
        for s in 0..2 {
            let missing: Vec<bool> = (used.iter().zip(&self.have[s]))
                .map(|(&u, &h)| u && !h)
                .collect();
            if missing.iter().any(|&m| m) {
                let time = (k + s as i64) as f64 * SAMPLE_INTERVAL;
                let fresh = self.lattice.sample(target, &missing, time);
                for (i, _) in missing.iter().enumerate().filter(|(_, &m)| m) {
                    self.values[s][i] = fresh[i];
                    self.have[s][i] = true;
                }
            }
        }
        let f = ((t - k as f64 * SAMPLE_INTERVAL) / SAMPLE_INTERVAL) as f32;
        (self.values[0].iter().zip(&self.values[1]).zip(used))
            .map(|((a, b), &u)| match u {
                true => *a + f * (*b - *a),
                false => Vec3A::ZERO,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lattice_reproduces_a_linear_field() {
        let l = Lattice::new(Vec3A::new(1.0, 0.0, -0.5), Vec3A::new(2.0, 1.0, 0.5), 0.3);
        assert_eq!(l.nodes, [5, 5, 5]);
        let f = |p: Vec3A| 2.0 * p.x - p.y + 0.5 * p.z;
        let values: Vec<f32> = (0..l.len()).map(|i| f(l.node(l.ijk(i)))).collect();
        for p in [
            Vec3A::new(1.01, 0.13, -0.42),
            Vec3A::new(1.77, 0.91, 0.33),
            Vec3A::new(2.0, 1.0, 0.5),
        ] {
            assert!((l.interpolate(&values, p) - f(p)).abs() < 1e-5, "at {p}");
        }
        let w: f32 = l
            .corners(Vec3A::new(1.3, 0.4, 0.1))
            .iter()
            .map(|c| c.1)
            .sum();
        assert!((w - 1.0).abs() < 1e-6);
    }

    /// u = (sin t, x, 0).
    struct Swinging;

    impl Target for Swinging {
        fn velocity(&self, x: Vec3A, t: f64) -> Vec3A {
            Vec3A::new(t.sin() as f32, x.x, 0.0)
        }
    }

    /// The time samples give the same values whatever the steps and whichever nodes were asked before,
    /// and differ from the target by at most (Δτ)²/8 of its amplitude.
    #[test]
    fn time_samples_do_not_depend_on_the_steps() {
        let l = Lattice::new(Vec3A::ZERO, Vec3A::ONE, 0.5);
        let all = vec![true; l.len()];
        let some: Vec<bool> = (0..l.len()).map(|i| i % 3 == 0).collect();
        let mut fine = Sampled::new(l);
        let mut coarse = Sampled::new(l);
        let t_end = 1.2345;
        for k in 0..1000 {
            let t = t_end * k as f64 / 1000.0;
            fine.at(&Swinging, if k % 2 == 0 { &some } else { &all }, t);
        }
        coarse.at(&Swinging, &some, 0.3);
        let a = fine.at(&Swinging, &all, t_end);
        let b = coarse.at(&Swinging, &all, t_end);
        assert_eq!(a, b);
        for (i, v) in a.iter().enumerate() {
            let want = Swinging.velocity(l.node(l.ijk(i)), t_end);
            let bound = (SAMPLE_INTERVAL * SAMPLE_INTERVAL / 8.0) as f32 + 1e-6;
            assert!((*v - want).length() <= bound, "{v} against {want}");
        }
    }
}
