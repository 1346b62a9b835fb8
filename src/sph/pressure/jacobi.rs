//! The velocity-space Jacobi iteration shared by DFSPH's constant-density solve and the divergence-free
//! solve (Bender & Koschier 2017; paper Eqs. 9–14). Both drive a non-negative residual b_i to zero:
//!
//! - constant density: b_i = max(ρ_i/ρ_0 + Δt (Dρ_i/Dt)/ρ_0 − 1, 0), the predicted compression;
//! - divergence free:  b_i = max(Δt (Dρ_i/Dt)/ρ_0, 0), zero for particles with too few neighbours;
//!
//! with κ_i = b_i α_i / Δt² (Eq. 12 as κ^v_i Δt = b_i α_i / Δt) and Δv_i = −Δt g_i(κ) (Eqs. 13–14), where
//! (Dρ_i/Dt)/ρ_0 is Eq. 11 at the current velocities. The summed κ_i Δt² of a step (time-step free) is kept
//! for the next step's warm start: half of it, for particles whose residual is positive, as SPlisHSPlasH.

use super::Tolerances;
use crate::sph::fields::{At, Pairs};
use crate::sph::particles::Fluid;
use crate::sph::reduce;
use glam::Vec3A;

/// Particles with fewer neighbours (fluid + boundary) get no divergence correction: at the free surface the
/// density rate is unreliable (SPlisHSPlasH uses the same threshold in 3D).
pub const MIN_NEIGHBOURS: usize = 20;

/// Fraction of last step's summed stiffness a warm start applies.
const WARM_START: f32 = 0.5;

/// Lower bound of the stored stiffness before a warm start (SPlisHSPlasH's clamp of κ Δt²).
const WARM_START_FLOOR: f32 = -0.00025;

/// Which residual the iteration drives to zero.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Residual {
    Density,
    Divergence,
}

/// What a solve reached.
pub struct Outcome {
    pub iterations: u32,
    /// Mean and maximum residual after the last iteration.
    pub avg: f64,
    pub max: f64,
}

/// Scratch buffers, reused between steps.
#[derive(Default)]
pub struct JacobiSolver {
    rate: Vec<f32>,
    residual: Vec<f32>,
    kappa: Vec<f32>,
    total: Vec<f32>,
    dv: Vec<Vec3A>,
}

impl JacobiSolver {
    /// Corrects `fluid.v` at the start-of-step positions until the mean residual is at most `eta`, within
    /// `min`..=`max` iterations. `warm` is the stored stiffness of the kind solved (`Fluid::kappa` or
    /// `kappa_v`), read for the warm start and overwritten with this step's sum. `initial_rate`, if given,
    /// is (Dρ_i/Dt)/ρ_0 at the current velocities, already computed (by the density pass), so the first
    /// residual needs no pass of its own.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        pairs: &Pairs,
        fluid: &mut Fluid,
        warm: Residual,
        initial_rate: Option<&[f32]>,
        dt: f32,
        eta: f32,
        min: u32,
        max: u32,
        tol: &Tolerances,
    ) -> Outcome {
        let n = fluid.len();
        self.rate.resize(n, 0.0);
        self.residual.resize(n, 0.0);
        self.kappa.resize(n, 0.0);
        self.total.clear();
        self.total.resize(n, 0.0);
        self.dv.resize(n, Vec3A::ZERO);
        let inv_dt2 = 1.0 / (dt * dt);
        match initial_rate {
            Some(rate) => {
                self.rate.copy_from_slice(rate);
                self.residual_from_rate(pairs, fluid, warm, dt);
            }
            None => self.compute_residual(pairs, fluid, warm, dt),
        }
        if tol.warm_start {
            let stored = match warm {
                Residual::Density => &fluid.kappa,
                Residual::Divergence => &fluid.kappa_v,
            };
            for ((k, t), (&b, &p)) in self
                .kappa
                .iter_mut()
                .zip(&mut self.total)
                .zip(self.residual.iter().zip(stored))
            {
                *k = if b > 0.0 {
                    WARM_START * p.max(WARM_START_FLOOR) * inv_dt2
                } else {
                    0.0
                };
                *t = *k;
            }
            self.apply(pairs, fluid, dt);
            self.compute_residual(pairs, fluid, warm, dt);
        }
        let mut iterations = 0;
        let (mut avg, mut worst);
        loop {
            (avg, worst) = mean_and_max(&self.residual);
            if (iterations >= min && avg <= eta as f64) || iterations >= max {
                break;
            }
            for i in 0..n {
                self.kappa[i] = self.residual[i] * fluid.alpha[i] * inv_dt2;
                self.total[i] += self.kappa[i];
            }
            self.apply(pairs, fluid, dt);
            self.compute_residual(pairs, fluid, warm, dt);
            iterations += 1;
        }
        let stored = match warm {
            Residual::Density => &mut fluid.kappa,
            Residual::Divergence => &mut fluid.kappa_v,
        };
        for (s, t) in stored.iter_mut().zip(&self.total) {
            *s = t * dt * dt;
        }
        Outcome {
            iterations,
            avg,
            max: worst,
        }
    }

    /// b_i from the density rate at the current velocities.
    fn compute_residual(&mut self, pairs: &Pairs, fluid: &Fluid, kind: Residual, dt: f32) {
        pairs.density_rate(At::Cached(&fluid.x), &fluid.v, &mut self.rate);
        self.residual_from_rate(pairs, fluid, kind, dt);
    }

    /// b_i from the density rate in `self.rate`.
    fn residual_from_rate(&mut self, pairs: &Pairs, fluid: &Fluid, kind: Residual, dt: f32) {
        let inv_rho0 = 1.0 / pairs.rest_density;
        for i in 0..fluid.len() {
            self.residual[i] = match kind {
                Residual::Density => {
                    (fluid.density[i] * inv_rho0 + dt * self.rate[i] - 1.0).max(0.0)
                }
                Residual::Divergence if pairs.neighbour_count(i) < MIN_NEIGHBOURS => 0.0,
                Residual::Divergence => (dt * self.rate[i]).max(0.0),
            };
        }
    }

    /// v_i −= Δt g_i(κ)  (Eqs. 13–14).
    fn apply(&mut self, pairs: &Pairs, fluid: &mut Fluid, dt: f32) {
        pairs.symmetric_gradient(At::Cached(&fluid.x), &self.kappa, &mut self.dv);
        pairs.record_reaction(At::Cached(&fluid.x), &self.kappa, dt);
        for (v, dv) in fluid.v.iter_mut().zip(&self.dv) {
            *v -= dt * *dv;
        }
    }
}

/// Mean and maximum of the (non-negative) residuals.
fn mean_and_max(residual: &[f32]) -> (f64, f64) {
    let n = residual.len();
    let r = |i: usize| residual[i] as f64;
    (reduce::mean(n, r), reduce::max(n, r))
}
