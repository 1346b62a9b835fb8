//! The micropolar turbulence model (paper Section 3; Bender et al. 2017/2019): every fluid particle carries an
//! angular velocity ω_i. The linear acceleration gains the transfer term (ν + ν_t) ∇×ω (Eq. 25, Eq. 27 for
//! ν = 0) and ω evolves by Θ Dω/Dt = ζ Δω + (ν + ν_t)(∇×v − 2ω) (Eq. 26, Eq. 28). Both curls are the
//! difference curl of Eq. 29 ([`Pairs::difference_curls`], one pass for both), with static boundary
//! particles as neighbours of zero v and ω, as Bender et al. 2019 treat Akinci boundaries. Δω is the
//! explicit Laplacian of [`super::viscosity`] applied to ω. Algorithm 2: these transfer terms are computed
//! with the other non-pressure forces, before the pressure solve; ω is advanced with the step's Δt.

use crate::sph::fields::{At, CurlPair, Pairs};
use glam::Vec3A;

/// ν_t, Θ, ζ (Section 3.3). Defaults: the paper's sea water, ν_t = 0.5, Θ = 2, ζ = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters {
    /// ν_t, kinematic transfer coefficient.
    pub transfer: f32,
    /// Θ, isotropic microinertia.
    pub microinertia: f32,
    /// ζ, kinematic rotational viscosity.
    pub rotational_viscosity: f32,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            transfer: 0.5,
            microinertia: 2.0,
            rotational_viscosity: 0.0,
        }
    }
}

/// Work arrays kept between steps.
#[derive(Default)]
pub struct Scratch {
    pub curls: Vec<CurlPair>,
    pub laplacian: Vec<Vec3A>,
}

/// Adds (ν + ν_t) ∇×ω to `acc` and writes Dω/Dt = (ζ Δω + (ν + ν_t)(∇×v − 2ω)) / Θ into `angular`, for
/// kinematic viscosity `nu`. With ν + ν_t = 0 and ζ = 0 nothing is computed and `angular` is zero, so the
/// step is bit for bit the one without the model.
#[allow(clippy::too_many_arguments)]
pub fn add(
    pairs: &Pairs,
    at: At,
    density: &[f32],
    v: &[Vec3A],
    omega: &[Vec3A],
    nu: f32,
    p: &Parameters,
    scratch: &mut Scratch,
    acc: &mut [Vec3A],
    angular: &mut Vec<Vec3A>,
) {
    let n = v.len();
    angular.clear();
    angular.resize(n, Vec3A::ZERO);
    let transfer = nu + p.transfer;
    let zeta = p.rotational_viscosity;
    if transfer == 0.0 && zeta == 0.0 {
        return;
    }
    let inv_theta = 1.0 / p.microinertia;
    if transfer != 0.0 {
        scratch.curls.resize(n, CurlPair::default());
        pairs.difference_curls(at, density, v, omega, &mut scratch.curls);
        for ((a, w), (c, o)) in acc
            .iter_mut()
            .zip(angular.iter_mut())
            .zip(scratch.curls.iter().zip(omega))
        {
            *a += transfer * c.1;
            *w = (transfer * inv_theta) * (c.0 - 2.0 * *o);
        }
    }
    if zeta != 0.0 {
        scratch.laplacian.resize(n, Vec3A::ZERO);
        pairs.velocity_laplacian_sum(at, omega, &mut scratch.laplacian);
        for (w, l) in angular.iter_mut().zip(&scratch.laplacian) {
            *w += (10.0 * zeta * inv_theta) * *l;
        }
    }
}
