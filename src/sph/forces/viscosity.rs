//! Explicit Laplacian viscosity (Monaghan 2005, as SPlisHSPlasH's "Standard" method): the ν∇²v term of
//! Eq. 4, a_i = 2(d + 2) ν Σ_j V_j (v_ij · x_ij) / (|x_ij|² + 0.01 h²) ∇W_ij with d = 3, plus the same term
//! against the boundary with v_i − v_b (static walls: v_b = 0), whose reaction is the water's friction on
//! a rigid body ([`reaction`]). Off (ν = 0) by default: the paper treats sea water as inviscid.

use crate::sph::fields::{At, Pairs};
use glam::Vec3A;

/// Adds the viscous acceleration with kinematic viscosity `nu` (m²/s) to `acc`; `scratch` is reused.
pub fn add(
    pairs: &Pairs,
    x: At,
    v: &[Vec3A],
    nu: f32,
    scratch: &mut Vec<Vec3A>,
    acc: &mut [Vec3A],
) {
    if nu == 0.0 {
        return;
    }
    scratch.resize(v.len(), Vec3A::ZERO);
    pairs.velocity_laplacian_sum(x, v, scratch);
    for (a, l) in acc.iter_mut().zip(scratch.iter()) {
        *a += (10.0 * nu) * *l;
    }
}

/// Records on the rigid bodies the reaction of the boundary part of [`add`]'s acceleration applied over
/// `dt` (Δv_i = Δt · 10ν · L_i).
pub fn reaction(pairs: &Pairs, x: At, v: &[Vec3A], nu: f32, dt: f32) {
    if nu != 0.0 {
        pairs.record_viscous_reaction(x, v, -10.0 * nu * dt);
    }
}
