//! Explicit Laplacian viscosity (Monaghan 2005, as SPlisHSPlasH's "Standard" method): the ν∇²v term of
//! Eq. 4, a_i = 2(d + 2) ν Σ_j V_j (v_ij · x_ij) / (|x_ij|² + 0.01 h²) ∇W_ij with d = 3, plus the same term
//! against the boundary with v_i − v_b (static walls: v_b = 0), whose reaction is the water's friction on
//! a rigid body (the unit's commit). Off (ν = 0) by default: the paper treats sea water as inviscid.

use super::force::{Flow, Force};
use glam::Vec3A;

/// The viscosity with kinematic viscosity ν (m²/s).
pub struct Viscosity {
    nu: f32,
    scratch: Vec<Vec3A>,
}

/// The unit for kinematic viscosity `nu` (`simulation.viscosity`); none for ν = 0.
pub fn build(nu: f32) -> Option<Box<dyn Force>> {
    (nu != 0.0).then(|| {
        Box::new(Viscosity {
            nu,
            scratch: Vec::new(),
        }) as Box<dyn Force>
    })
}

impl Force for Viscosity {
    /// a_i += 10 ν L_i(v).
    fn accelerate(&mut self, flow: &Flow, v: &[Vec3A], acc: &mut [Vec3A]) {
        self.scratch.resize(v.len(), Vec3A::ZERO);
        flow.pairs
            .velocity_laplacian_sum(flow.at, v, &mut self.scratch);
        for (a, l) in acc.iter_mut().zip(self.scratch.iter()) {
            *a += (10.0 * self.nu) * *l;
        }
    }

    /// Records on the rigid bodies the reaction of the boundary part of the acceleration applied over
    /// `dt` (Δv_i = Δt · 10ν · L_i).
    fn commit(&mut self, flow: &Flow, v: &mut [Vec3A], dt: f32) {
        flow.pairs
            .record_viscous_reaction(flow.at, v, -10.0 * self.nu * dt);
    }
}
