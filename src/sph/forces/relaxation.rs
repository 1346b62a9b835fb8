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
//! The target is sampled on a lattice over the band and interpolated at the particles (trilinear, and
//! linearly between samples every 20 ms, [`super::lattice::Sampled`]), so a target of many waves (the
//! spectral ocean) costs per lattice node and sample time, not per particle and step; only the nodes of
//! cells holding water are evaluated.
//! The blend is a function of the positions, the velocities and the time only: the unit has no state of
//! its own to checkpoint, and each particle is written by itself (the same bytes on any thread count).

use super::force::{Flow, Force};
use super::lattice::{Lattice, Sampled};
pub use super::target::Target;
use glam::Vec3A;
use rayon::prelude::*;
use std::sync::Arc;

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

    /// The target lattice over the band.
    pub fn lattice(&self) -> Lattice {
        Lattice::new(self.min, self.max, self.spacing)
    }
}

/// The zones of a run and their targets' samples.
pub struct Relaxation {
    zones: Vec<Zone>,
    lattices: Vec<Sampled>,
}

/// The unit for `zones`; none for no zones.
pub fn build(zones: &[Zone]) -> Option<Box<dyn Force>> {
    (!zones.is_empty()).then(|| {
        Box::new(Relaxation {
            zones: zones.to_vec(),
            lattices: zones.iter().map(|z| Sampled::new(z.lattice())).collect(),
        }) as Box<dyn Force>
    })
}

impl Relaxation {
    /// u ← α u + (1 − α) u_target at positions `x` and `time` (Eq. 4). Where bands overlap (a corner)
    /// the zones apply in the scene's order.
    pub fn relax(&mut self, x: &[Vec3A], v: &mut [Vec3A], time: f64) {
        for (zone, sampled) in self.zones.iter().zip(self.lattices.iter_mut()) {
            let grid = sampled.lattice;
            let used = grid.used_by(x.iter().copied().filter(|&p| zone.chi(p).is_some()));
            let values = &sampled.at(zone.target.as_ref(), &used, time)[..];
            v.par_iter_mut().zip(x.par_iter()).for_each(|(v, &x)| {
                if let Some(chi) = zone.chi(x) {
                    let a = alpha(chi);
                    *v = a * *v + (1.0 - a) * grid.interpolate(values, x);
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
    fn the_blend_follows_eq_4_with_the_target_from_the_lattice() {
        let z = zone(1.0);
        // The unit blends with α(χ) at each particle and leaves the rest alone.
        let mut unit = Relaxation {
            zones: vec![z.clone()],
            lattices: vec![Sampled::new(z.lattice())],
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
