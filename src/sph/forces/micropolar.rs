//! The micropolar turbulence model (paper Section 3; Bender et al. 2017/2019): every fluid particle carries an
//! angular velocity ω_i. The linear acceleration gains the transfer term (ν + ν_t) ∇×ω (Eq. 25, Eq. 27 for
//! ν = 0) and ω evolves by Θ Dω/Dt = ζ Δω + (ν + ν_t)(∇×v − 2ω) (Eq. 26, Eq. 28). Static boundary
//! particles are neighbours of zero v and ω in every sum, as Bender et al. 2019 treat Akinci boundaries.
//! Δω is the explicit Laplacian of [`super::viscosity`] applied to ω. Algorithm 2: these transfer terms are
//! computed with the other non-pressure forces, before the pressure solve; ω is advanced with the step's Δt.
//!
//! Two discretisations ([`Form`]):
//! - `Paper` (default): both curls by the difference formula of Eq. 29 ([`Pairs::difference_curls`]),
//!   exactly as the paper writes it. It conserves neither linear nor angular momentum and, in
//!   our vortex-box test, its energy grows without bound at ν_t = 0.5 (docs/turbulence.md).
//! - `Conservative`: ∇×v by Eq. 29, −2ω and ∇×ω in pair form plus the tangential pair friction
//!   that balances the ∇×v torque ([`Pairs::micropolar_pair_sums`]): linear and angular momentum are
//!   conserved exactly and the model can only remove energy; but its friction is a viscosity of ν + ν_t,
//!   which at ν_t = 0.5 m²/s makes water flow like syrup and bounds Δt ([`max_time_step`]).

use crate::sph::fields::{At, CurlPair, Pairs};
use glam::Vec3A;

/// Which discretisation of the transfer terms (module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Form {
    Conservative,
    #[default]
    Paper,
}

/// ν_t, Θ, ζ (Section 3.3). Defaults: the paper's sea water, ν_t = 0.5, Θ = 2, ζ = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parameters {
    pub form: Form,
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
            form: Form::Paper,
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
    curl_scale: f32,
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
        match p.form {
            Form::Paper => {
                pairs.difference_curls(at, curl_scale, density, v, omega, &mut scratch.curls);
                for ((a, w), (c, o)) in acc
                    .iter_mut()
                    .zip(angular.iter_mut())
                    .zip(scratch.curls.iter().zip(omega))
                {
                    *a += transfer * c.1;
                    *w = (transfer * inv_theta) * (c.0 - 2.0 * *o);
                }
            }
            Form::Conservative => {
                pairs.micropolar_pair_sums(at, curl_scale, v, omega, &mut scratch.curls);
                for ((a, w), c) in acc
                    .iter_mut()
                    .zip(angular.iter_mut())
                    .zip(scratch.curls.iter())
                {
                    *a += transfer * c.0;
                    *w = (transfer * inv_theta) * c.1;
                }
            }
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

/// The explicit-friction bound of the conservative form, Δt ≤ 0.1 h² / (ν + ν_t) (its tangential pair
/// friction is a viscosity of ν + ν_t); `None` for the paper's form or without the model.
pub fn max_time_step(t: &super::Turbulence, nu: f32, support: f32) -> Option<f32> {
    let transfer = nu + t.micropolar.transfer;
    (t.kind == super::TurbulenceKind::Micropolar
        && t.micropolar.form == Form::Conservative
        && transfer > 0.0)
        .then(|| 0.1 * support * support / transfer)
}
