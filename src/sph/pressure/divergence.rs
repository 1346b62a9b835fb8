//! DFSPH's divergence-free solver (Bender & Koschier 2017; paper Eqs. 9–14), shared by `dfsph` and `hysph`
//! (Algorithm 1's second loop). It makes the velocity field divergence free at the current positions by
//! Jacobi iterations on κ_i^v = (Dρ_i/Dt)/ρ_0 · α_i / Δt (Eq. 12) with Δv_i = −Δt g_i(κ^v) (Eqs. 13–14).

use super::{PressureReport, Tolerances};
use crate::sph::fields::Pairs;
use crate::sph::particles::Fluid;
use crate::sph::reduce;
use glam::Vec3A;

/// Particles with fewer neighbours (fluid + boundary) are not corrected: at the free surface the density
/// rate is unreliable (SPlisHSPlasH uses the same threshold in 3D).
pub const MIN_NEIGHBOURS: usize = 20;

/// Scratch buffers of the divergence-free pass, reused between steps.
#[derive(Default)]
pub struct DivergenceSolver {
    rate: Vec<f32>,
    kappa: Vec<f32>,
    total: Vec<f32>,
    dv: Vec<Vec3A>,
}

impl DivergenceSolver {
    /// Corrects `fluid.v` in place; returns iterations and the final average divergence error
    /// (mean of max(Dρ_i/Dt, 0)·Δt/ρ_0, a fraction, in `avg_density_error`).
    pub fn solve(&mut self, pairs: &Pairs, fluid: &mut Fluid, dt: f32, tol: &Tolerances) -> PressureReport {
        let n = fluid.len();
        self.rate.resize(n, 0.0);
        self.kappa.resize(n, 0.0);
        self.total.resize(n, 0.0);
        self.dv.resize(n, Vec3A::ZERO);
        if tol.warm_start {
            for i in 0..n {
                self.kappa[i] = 0.5 * fluid.kappa_v[i];
            }
            self.apply(pairs, fluid, dt);
            self.total.copy_from_slice(&self.kappa);
        } else {
            self.total.iter_mut().for_each(|k| *k = 0.0);
        }
        let mut iterations = 0;
        let mut error;
        loop {
            pairs.density_rate(&fluid.x, &fluid.v, &mut self.rate);
            for i in 0..n {
                if pairs.neighbour_count(i) < MIN_NEIGHBOURS {
                    self.rate[i] = 0.0;
                }
                self.rate[i] = self.rate[i].max(0.0);
            }
            let rate = &self.rate;
            error = reduce::mean(n, |i| rate[i] as f64 * dt as f64);
            if (iterations >= tol.divergence_min_iterations && error <= tol.divergence as f64)
                || iterations >= tol.divergence_max_iterations
            {
                break;
            }
            for i in 0..n {
                self.kappa[i] = self.rate[i] * fluid.alpha[i] / dt;
                self.total[i] += self.kappa[i];
            }
            self.apply(pairs, fluid, dt);
            iterations += 1;
        }
        fluid.kappa_v.copy_from_slice(&self.total);
        let max = reduce::max(n, |i| self.rate[i] as f64 * dt as f64);
        PressureReport { iterations, avg_density_error: error, max_density_error: max }
    }

    /// v_i −= Δt g_i(κ^v)  (Eqs. 13–14).
    fn apply(&mut self, pairs: &Pairs, fluid: &mut Fluid, dt: f32) {
        pairs.symmetric_gradient(&fluid.x, &self.kappa, &mut self.dv);
        for (v, dv) in fluid.v.iter_mut().zip(&self.dv) {
            *v -= dt * *dv;
        }
    }
}
