//! DFSPH's divergence-free solver (Bender & Koschier 2017; paper Eqs. 9–14), shared by `dfsph` and `hysph`
//! (Algorithm 1's second loop): the Jacobi iteration of [`super::jacobi`] on the residual Δt (Dρ_i/Dt)/ρ_0,
//! making the velocity field divergence free at the current positions.

use super::jacobi::{JacobiSolver, Residual};
use super::{PressureReport, Tolerances};
use crate::sph::fields::Pairs;
use crate::sph::particles::Fluid;

/// The divergence-free pass, with its reusable buffers.
#[derive(Default)]
pub struct DivergenceSolver {
    jacobi: JacobiSolver,
}

impl DivergenceSolver {
    /// Corrects `fluid.v` in place; reports iterations and the final average (and max) of
    /// max(Dρ_i/Dt, 0)·Δt/ρ_0 (a fraction) as the density error fields. `rate`, if given, is
    /// (Dρ_i/Dt)/ρ_0 at the current velocities, as the density pass computed it
    /// ([`Pairs::density_alpha_and_rate`]); it saves a pass when there is no warm start.
    pub fn solve(
        &mut self,
        pairs: &Pairs,
        fluid: &mut Fluid,
        rate: Option<&[f32]>,
        dt: f32,
        tol: &Tolerances,
    ) -> PressureReport {
        let o = self.jacobi.solve(
            pairs,
            fluid,
            Residual::Divergence,
            rate,
            dt,
            tol.divergence,
            tol.divergence_min_iterations,
            tol.divergence_max_iterations,
            tol,
        );
        PressureReport {
            iterations: o.iterations,
            avg_density_error: o.avg,
            max_density_error: o.max,
        }
    }
}
