//! The micropolar turbulence model (paper Section 3; Bender et al. 2017/2019): every fluid particle carries an
//! angular velocity ω_i. The linear acceleration gains the transfer term (ν + ν_t) ∇×ω (Eq. 25, Eq. 27 for
//! ν = 0; the default form's has the opposite sign, below) and ω evolves by
//! Θ Dω/Dt = ζ Δω + (ν + ν_t)(∇×v − 2ω) (Eq. 26, Eq. 28). Boundary particles are neighbours, as
//! Bender et al. 2019 treat Akinci boundaries, of zero ω in every sum and of their body's v (zero for
//! static walls) in ∇×v; the conservative form's pair sums take v_b = 0. Δω is the explicit Laplacian of
//! [`super::viscosity`] applied to ω. Algorithm 2: these transfer terms are computed with the other
//! non-pressure forces, before the pressure solve; ω is advanced with the step's Δt.
//!
//! Four discretisations ([`Form`]):
//! - `Adjoint` (default): the exchange pair is energy-neutral. The torque on ω is ν_t G v with G the pair
//!   difference curl ([`Pairs::pair_difference_curl`], Eq. 29 without its ρ_0/ρ_i factor) and the force
//!   on v is −ν_t Gᵀ ω with Gᵀ its exact transpose ([`Pairs::transposed_difference_curl`]), so that
//!   Σ m v·Δv + Σ m Θ ω·Δω from the exchange is zero to first order in Δt; the −2ν_t ω relaxation is
//!   applied as the exact exponential e^(−2 ν_t Δt/Θ) and only removes energy. The force has the
//!   opposite sign of Eq. 27's +ν_t ∇×ω: no sign choice with +ν_t ∇×v on ω makes the pair neutral,
//!   because the curl is symmetric (docs/turbulence.md, "Energy"). Time integration is symplectic
//!   Euler, in [`Force::commit`]: ω is advanced with v(t), then v with the new ω.
//! - `Paper`: both curls by the difference formula of Eq. 29 ([`Pairs::difference_curls`]), exactly as
//!   the paper writes it and as SPlisHSPlasH's MicropolarModel_Bender2017 does. It conserves neither
//!   linear nor angular momentum and its energy grows (docs/turbulence.md).
//! - `Smoothed`: the paper's terms plus SPlisHSPlasH's XSPH smoothing of ω, made independent of Δt: after
//!   each step ω_i ← ω_i + (1 − e^(−Δt/τ_ω)) Σ_j V_j (ω_j − ω_i) W_ij over fluid neighbours, τ_ω =
//!   `omega_smoothing_time`. The smoothing damps the short wavelengths where the paper form's growth is
//!   fastest. The long ones still gain energy: it stays below its start only in flows that dissipate more
//!   than that (the 12K dam break does; the 60K baffle and hemisphere and a closed vortex box do not;
//!   docs/turbulence.md).
//! - `Conservative`: ∇×v by Eq. 29, −2ω and ∇×ω in pair form plus the tangential pair friction
//!   that balances the ∇×v torque ([`Pairs::micropolar_pair_sums`]): linear and angular momentum are
//!   conserved exactly and the model can only remove energy; but its friction is a viscosity of ν + ν_t,
//!   which at ν_t = 0.5 m²/s makes water flow like syrup and bounds Δt ([`max_time_step`]).
//!
//! The unit owns ω_i (checkpointed in its section, written to frames as `omega_x omega_y omega_z`
//! before `vorticity`) and the step's Dω_i/Dt, which its commit adds.

use super::force::{
    vectors_from_bytes, vectors_to_bytes, vorticity_property, Flow, Force, FrameFields,
    FrameProperty,
};
use crate::sph::fields::CurlPair;
use crate::sph::particles::permute;
use glam::Vec3A;

/// The names of the frame properties of ω's components.
pub const OMEGA: [&str; 3] = ["omega_x", "omega_y", "omega_z"];

/// Which discretisation of the transfer terms (module doc).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Form {
    #[default]
    Adjoint,
    Conservative,
    Paper,
    Smoothed,
}

impl Form {
    /// The scene name (`simulation.micropolar_form`): the variant's name in snake case, as serde spells it.
    pub fn name(self) -> String {
        format!("{self:?}").to_lowercase()
    }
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
    /// τ_ω, s: the smoothed form's XSPH smoothing of ω relaxes it to its neighbours' at the rate 1/τ_ω.
    pub smoothing_time: f32,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            form: Form::Adjoint,
            transfer: 0.5,
            microinertia: 2.0,
            rotational_viscosity: 0.0,
            smoothing_time: 0.002,
        }
    }
}

/// The model: its parameters, ν of the run, ω_i (1/s, slot order), this step's Dω_i/Dt and work arrays.
pub struct Micropolar {
    p: Parameters,
    nu: f32,
    omega: Vec<Vec3A>,
    angular: Vec<Vec3A>,
    curls: Vec<CurlPair>,
    laplacian: Vec<Vec3A>,
    bound: Option<f32>,
}

/// The unit (`simulation.turbulence = "micropolar"`) with parameters `p` in a fluid of kinematic
/// viscosity `nu` and kernel support `support`: ω = 0 for each of `particles`.
pub fn build(p: &Parameters, nu: f32, support: f32, particles: usize) -> Option<Box<dyn Force>> {
    Some(Box::new(Micropolar {
        p: *p,
        nu,
        omega: vec![Vec3A::ZERO; particles],
        angular: Vec::new(),
        curls: Vec::new(),
        laplacian: Vec::new(),
        bound: max_time_step(p, nu, support),
    }))
}

impl Force for Micropolar {
    /// Adds (ν + ν_t) ∇×ω to `acc` and writes Dω/Dt = (ζ Δω + (ν + ν_t)(∇×v − 2ω)) / Θ for the commit
    /// (paper and conservative forms; the adjoint form's transfer terms are all in the commit, here only
    /// its ζ Δω / Θ). With ν + ν_t = 0 and ζ = 0 nothing is computed and Dω/Dt is zero, so the step is
    /// bit for bit the one without the model.
    fn accelerate(&mut self, flow: &Flow, v: &[Vec3A], acc: &mut [Vec3A]) {
        let (p, omega, angular) = (&self.p, &self.omega, &mut self.angular);
        let n = v.len();
        angular.clear();
        angular.resize(n, Vec3A::ZERO);
        let transfer = self.nu + p.transfer;
        let zeta = p.rotational_viscosity;
        if transfer == 0.0 && zeta == 0.0 {
            return;
        }
        let inv_theta = 1.0 / p.microinertia;
        let (pairs, at) = (&flow.pairs, flow.at);
        if transfer != 0.0 {
            self.curls.resize(n, CurlPair::default());
            match p.form {
                Form::Adjoint => {}
                Form::Paper | Form::Smoothed => {
                    pairs.difference_curls(
                        at,
                        flow.curl_scale,
                        flow.density,
                        v,
                        omega,
                        &mut self.curls,
                    );
                    for ((a, w), (c, o)) in acc
                        .iter_mut()
                        .zip(angular.iter_mut())
                        .zip(self.curls.iter().zip(omega))
                    {
                        *a += transfer * c.1;
                        *w = (transfer * inv_theta) * (c.0 - 2.0 * *o);
                    }
                }
                Form::Conservative => {
                    pairs.micropolar_pair_sums(at, flow.curl_scale, v, omega, &mut self.curls);
                    for ((a, w), c) in acc
                        .iter_mut()
                        .zip(angular.iter_mut())
                        .zip(self.curls.iter())
                    {
                        *a += transfer * c.0;
                        *w = (transfer * inv_theta) * c.1;
                    }
                }
            }
        }
        if zeta != 0.0 {
            self.laplacian.resize(n, Vec3A::ZERO);
            pairs.velocity_laplacian_sum(at, omega, &mut self.laplacian);
            for (w, l) in angular.iter_mut().zip(&self.laplacian) {
                *w += (10.0 * zeta * inv_theta) * *l;
            }
        }
    }

    fn max_time_step(&self) -> Option<f32> {
        self.bound
    }

    /// ω(t + Δt) = ω(t) + Δt Dω/Dt (Algorithm 2, last line: Δt τ / (m Θ)); the smoothed form then
    /// smooths ω by the fraction 1 − e^(−Δt/τ_ω). The adjoint form, with c = ν + ν_t:
    /// ω(t + Δt) = e^(−2cΔt/Θ) (ω + Δt (Dω/Dt + (c/Θ) G v)), then v −= Δt c Gᵀ ω(t + Δt).
    fn commit(&mut self, flow: &Flow, v: &mut [Vec3A], dt: f32) {
        let transfer = self.nu + self.p.transfer;
        if self.p.form != Form::Adjoint || transfer == 0.0 {
            for (w, dw) in self.omega.iter_mut().zip(&self.angular) {
                *w += dt * *dw;
            }
            if self.p.form == Form::Smoothed && transfer != 0.0 {
                let fraction = 1.0 - (-dt / self.p.smoothing_time).exp();
                let sum = &mut self.laplacian;
                sum.resize(v.len(), Vec3A::ZERO);
                flow.pairs.xsph_sum(flow.at, &self.omega, sum);
                for (w, s) in self.omega.iter_mut().zip(sum.iter()) {
                    *w += fraction * *s;
                }
            }
            return;
        }
        let (pairs, at, scale) = (&flow.pairs, flow.at, flow.curl_scale);
        let rate = transfer / self.p.microinertia;
        let decay = (-2.0 * rate * dt).exp();
        let curl = &mut self.laplacian;
        curl.resize(v.len(), Vec3A::ZERO);
        pairs.pair_difference_curl(at, scale, v, curl);
        for ((w, dw), c) in self.omega.iter_mut().zip(&self.angular).zip(curl.iter()) {
            *w = decay * (*w + dt * (*dw + rate * *c));
        }
        pairs.transposed_difference_curl(at, scale, &self.omega, curl);
        for (u, c) in v.iter_mut().zip(curl.iter()) {
            *u -= (dt * transfer) * *c;
        }
    }

    fn permute(&mut self, perm: &[u32]) {
        permute(&mut self.omega, perm);
    }

    fn angular_velocity(&self) -> Option<&[Vec3A]> {
        Some(&self.omega)
    }

    /// `omega_x omega_y omega_z`, then `vorticity` (|∇×v|).
    fn frame_properties(&self, frame: &FrameFields, out: &mut Vec<FrameProperty>) {
        for (k, name) in OMEGA.into_iter().enumerate() {
            out.push(FrameProperty {
                name,
                values: self.omega.iter().map(|w| w[k]).collect(),
            });
        }
        out.push(vorticity_property(frame));
    }

    /// ω_i, three little-endian f32 a particle in slot order (the layout checkpoint versions 2 and 3
    /// had after the ids).
    fn save(&self) -> Option<Vec<u8>> {
        Some(vectors_to_bytes(&self.omega))
    }

    fn load(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.omega = vectors_from_bytes(bytes, self.omega.len())?;
        Ok(())
    }
}

/// The explicit-friction bound of the conservative form, Δt ≤ 0.1 h² / (ν + ν_t) (its tangential pair
/// friction is a viscosity of ν + ν_t), for kinematic viscosity `nu` and support h; `None` for the
/// paper's form.
pub fn max_time_step(p: &Parameters, nu: f32, support: f32) -> Option<f32> {
    let transfer = nu + p.transfer;
    (p.form == Form::Conservative && transfer > 0.0).then(|| 0.1 * support * support / transfer)
}
