//! DFSPH's constant-density solver (Bender & Koschier 2017): Jacobi iterations on the predicted density
//! ρ*_i/ρ_0 = ρ_i/ρ_0 + Δt (Dρ_i/Dt)/ρ_0 (Eq. 11 with v*), clamped at 1 so only compression is corrected,
//! with κ_i = (ρ*_i/ρ_0 − 1) α_i / Δt² and Δv_i = −Δt g_i(κ) (Eqs. 13–14). Positions move afterwards.

use super::{compression_error, PressureReport, PressureSolver, Tolerances};
use crate::sph::fields::Pairs;
use crate::sph::particles::Fluid;
use glam::Vec3A;

pub struct Dfsph {
    tol: Tolerances,
    predicted: Vec<f32>,
    kappa: Vec<f32>,
    total: Vec<f32>,
    dv: Vec<Vec3A>,
}

impl Dfsph {
    pub fn new(tol: Tolerances) -> Self {
        Self { tol, predicted: Vec::new(), kappa: Vec::new(), total: Vec::new(), dv: Vec::new() }
    }

    fn apply(&mut self, pairs: &Pairs, fluid: &mut Fluid, dt: f32) {
        pairs.symmetric_gradient(&fluid.x, &self.kappa, &mut self.dv);
        for (v, dv) in fluid.v.iter_mut().zip(&self.dv) {
            *v -= dt * *dv;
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

    fn solve(&mut self, pairs: &Pairs, fluid: &mut Fluid, dt: f32) -> PressureReport {
        let n = fluid.len();
        let tol = self.tol;
        self.predicted.resize(n, 0.0);
        self.kappa.resize(n, 0.0);
        self.total.resize(n, 0.0);
        self.dv.resize(n, Vec3A::ZERO);
        if tol.warm_start {
            for i in 0..n {
                self.kappa[i] = 0.5 * fluid.kappa[i];
            }
            self.apply(pairs, fluid, dt);
            self.total.copy_from_slice(&self.kappa);
        } else {
            self.total.iter_mut().for_each(|k| *k = 0.0);
        }
        let inv_rho0 = 1.0 / pairs.rest_density;
        let mut iterations = 0;
        let (mut avg, mut max);
        loop {
            pairs.density_rate(&fluid.x, &fluid.v, &mut self.predicted);
            for i in 0..n {
                self.predicted[i] = (fluid.density[i] * inv_rho0 + dt * self.predicted[i]).max(1.0);
            }
            (avg, max) = compression_error(&self.predicted);
            if (iterations >= tol.min_iterations && avg <= tol.density as f64) || iterations >= tol.max_iterations {
                break;
            }
            let inv_dt2 = 1.0 / (dt * dt);
            for i in 0..n {
                self.kappa[i] = (self.predicted[i] - 1.0) * fluid.alpha[i] * inv_dt2;
                self.total[i] += self.kappa[i];
            }
            self.apply(pairs, fluid, dt);
            iterations += 1;
        }
        fluid.kappa.copy_from_slice(&self.total);
        for (x, v) in fluid.x.iter_mut().zip(&fluid.v) {
            *x += dt * *v;
        }
        PressureReport { iterations, avg_density_error: avg, max_density_error: max }
    }
}
