//! XSPH velocity smoothing (Monaghan 1989; Schechter and Bridson 2012's form): v_i ← v_i + c Σ_j V_j
//! (v_j − v_i) W_ij over fluid neighbours. An artificial viscosity for the rare scene that wants it; off
//! (c = 0) by default, as sea water in the paper. Applied with the non-pressure forces, to the velocity left
//! by the divergence-free solve.

use crate::sph::fields::{At, Pairs};
use glam::Vec3A;

/// Smooths `v` with coefficient `c` (dimensionless, typically 0.01–0.1); `scratch` is reused.
pub fn apply(pairs: &Pairs, at: At, v: &mut [Vec3A], c: f32, scratch: &mut Vec<Vec3A>) {
    if c == 0.0 {
        return;
    }
    scratch.resize(v.len(), Vec3A::ZERO);
    pairs.xsph_sum(at, v, scratch);
    for (v, s) in v.iter_mut().zip(scratch.iter()) {
        *v += c * *s;
    }
}
