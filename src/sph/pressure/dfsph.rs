//! DFSPH's constant-density solver (Bender & Koschier 2017): the Jacobi iteration of [`super::jacobi`] on the
//! predicted compression ρ*_i/ρ_0 − 1 = ρ_i/ρ_0 + Δt (Dρ_i/Dt)/ρ_0 − 1 (Eq. 11 with v*, clamped at 0, so only
//! compression is corrected), then x_i += Δt v_i.

use super::jacobi::{JacobiSolver, Problem};
use super::{PressureReport, PressureSolver, Tolerances};
use crate::sph::fields::{GradientCache, Pairs};
use crate::sph::particles::Fluid;
use rayon::prelude::*;

pub struct Dfsph {
    tol: Tolerances,
    jacobi: JacobiSolver,
}

impl Dfsph {
    pub fn new(tol: Tolerances) -> Self {
        Self {
            tol,
            jacobi: JacobiSolver::default(),
        }
    }
}

impl PressureSolver for Dfsph {
    fn name(&self) -> &'static str {
        "dfsph"
    }

    fn uses_divergence_solver(&self) -> bool {
        true
    }

    fn solve(
        &mut self,
        pairs: &Pairs,
        cache: &mut GradientCache,
        fluid: &mut Fluid,
        dt: f32,
        _dt_prev: f32,
    ) -> PressureReport {
        let pairs = Pairs {
            cache: Some(cache),
            ..*pairs
        };
        let o = self
            .jacobi
            .solve(&pairs, fluid, &Problem::density(&self.tol, dt));
        fluid
            .x
            .par_iter_mut()
            .zip(&fluid.v)
            .for_each(|(x, v)| *x += dt * *v);
        PressureReport {
            iterations: o.iterations,
            estimate: o.error,
        }
    }
}
