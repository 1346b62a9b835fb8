//! DFSPH's divergence-free solver (Bender & Koschier 2017; paper Eqs. 9–14), shared by `dfsph` and `hysph`
//! (Algorithm 1's second loop): the Jacobi iteration of [`super::jacobi`] on the residual Δt (Dρ_i/Dt)/ρ_0,
//! making the velocity field divergence free at the current positions.

use super::jacobi::{JacobiSolver, Problem, Residual};
use super::{PressureReport, Tolerances};
use crate::sph::fields::Pairs;
use crate::sph::particles::Fluid;
use glam::Vec3A;

/// The divergence-free pass, with its reusable buffers.
#[derive(Default)]
pub struct DivergenceSolver {
    jacobi: JacobiSolver,
}

impl DivergenceSolver {
    /// The warm start's stiffness κ^v_i, for a density pass that computes g_i(κ^v) on the way
    /// ([`Pairs::density_alpha_and_symmetric_gradient`]); then [`Self::apply_warm`] and
    /// [`Self::solve`] with `warmed`.
    pub fn warm_stiffness(&mut self, pairs: &Pairs, fluid: &Fluid) -> &[f32] {
        self.jacobi
            .warm_stiffness(pairs, fluid, Residual::Divergence)
    }

    /// v_i −= Δt g_i(κ^v) with `g` from the density pass.
    pub fn apply_warm(&self, pairs: &Pairs, fluid: &mut Fluid, g: &[Vec3A], dt: f32) {
        self.jacobi.apply_warm(pairs, fluid, g, dt);
    }

    /// Corrects `fluid.v` in place; reports iterations and the final average (and max) of
    /// max(Dρ_i/Dt, 0)·Δt/ρ_0 (a fraction) as the density error fields. `rate`, if given, is
    /// (Dρ_i/Dt)/ρ_0 at the current velocities, as the density pass computed it
    /// ([`Pairs::density_alpha_and_rate`]); it saves a pass when there is no warm start. `warmed`: the
    /// warm start is applied already ([`Self::apply_warm`]).
    pub fn solve(
        &mut self,
        pairs: &Pairs,
        fluid: &mut Fluid,
        rate: Option<&[f32]>,
        warmed: bool,
        dt: f32,
        tol: &Tolerances,
    ) -> PressureReport {
        let o = self
            .jacobi
            .solve(pairs, fluid, &Problem::divergence(tol, dt, rate, warmed));
        PressureReport {
            iterations: o.iterations,
            estimate: o.error,
        }
    }
}
