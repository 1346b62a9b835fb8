//! The velocity-space Jacobi iteration shared by DFSPH's constant-density solve and the divergence-free
//! solve (Bender & Koschier 2017; paper Eqs. 9–14). Both drive a signed residual b_i to zero where the
//! fluid is compressed:
//!
//! - constant density: b_i = ρ_i/ρ_0 + Δt (Dρ_i/Dt)/ρ_0 − 1, the predicted compression;
//! - divergence free:  b_i = Δt (Dρ_i/Dt)/ρ_0; particles with too few neighbours take no part;
//!
//! with κ_i = b_i α_i / Δt² (Eq. 12 as κ^v_i Δt = b_i α_i / Δt) and Δv_i = −Δt g_i(κ) (Eqs. 13–14), where
//! (Dρ_i/Dt)/ρ_0 is Eq. 11 at the current velocities. Bender & Koschier (and SPlisHSPlasH) clamp each b_i
//! at 0, so the pressure of a step only grows; we clamp the accumulated κ_i at 0 instead
//! ([`super::projected_increment`]), so an iteration can release what the warm start over-pushed. The
//! stopping error is still the mean of max(b_i, 0). The summed κ_i of a step is kept for the next step's
//! warm start ([`super::WARM_START`] of it). κ_i is a pressure over density (Δv = −Δt g_i(κ) is the
//! pressure acceleration times Δt), so it carries over unchanged when Δt changes; SPlisHSPlasH keeps
//! κ_i Δt² instead, which over-corrects by (Δt_old/Δt_new)² when Δt falls (docs/solvers.md).

use super::{projected_increment, DensityError, Tolerances, WARM_START};
use crate::sph::fields::{At, Pairs};
use crate::sph::particles::Fluid;
use glam::Vec3A;
use rayon::prelude::*;

/// Particles with fewer neighbours (fluid + boundary) get no divergence correction: at the free surface the
/// density rate is unreliable (SPlisHSPlasH uses the same threshold in 3D).
pub const MIN_NEIGHBOURS: usize = 20;

/// Which residual the iteration drives to zero.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Residual {
    Density,
    Divergence,
}

/// What a solve reached.
pub struct Outcome {
    pub iterations: u32,
    /// Mean and maximum compression max(b_i, 0) of the residual after the last iteration.
    pub error: DensityError,
}

/// One solve: which residual to drive to zero, to which mean `eta` within `min_iterations..=
/// max_iterations`, over the step `dt`, and how it starts (see [`JacobiSolver::solve`]).
pub struct Problem<'r> {
    pub residual: Residual,
    pub eta: f32,
    pub min_iterations: u32,
    pub max_iterations: u32,
    pub dt: f32,
    /// Start from [`WARM_START`] of the stored stiffness.
    pub warm_start: bool,
    /// (Dρ_i/Dt)/ρ_0 at the current velocities, if the caller's density pass computed it.
    pub initial_rate: Option<&'r [f32]>,
    /// The caller applied the warm start already.
    pub warmed: bool,
}

impl Problem<'_> {
    /// DFSPH's constant-density solve over `dt` with the tolerances `tol`.
    pub fn density(tol: &Tolerances, dt: f32) -> Self {
        Problem {
            residual: Residual::Density,
            eta: tol.density,
            min_iterations: tol.min_iterations,
            max_iterations: tol.max_iterations,
            dt,
            warm_start: tol.warm_start,
            initial_rate: None,
            warmed: false,
        }
    }
}

impl<'r> Problem<'r> {
    /// The divergence-free solve over `dt` with the tolerances `tol`, its first rate and warm start as
    /// the density pass left them.
    pub fn divergence(
        tol: &Tolerances,
        dt: f32,
        initial_rate: Option<&'r [f32]>,
        warmed: bool,
    ) -> Self {
        Problem {
            residual: Residual::Divergence,
            eta: tol.divergence,
            min_iterations: tol.divergence_min_iterations,
            max_iterations: tol.divergence_max_iterations,
            dt,
            warm_start: tol.warm_start,
            initial_rate,
            warmed,
        }
    }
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
    /// `min_iterations..=max_iterations`. The stored stiffness of the residual solved (`Fluid::kappa` or
    /// `kappa_v`) is read for the warm start and overwritten with this step's sum. `initial_rate`, if given,
    /// is (Dρ_i/Dt)/ρ_0 at the current velocities, already computed (by the density pass), so without a
    /// warm start the first residual needs no pass of its own (with one, the warm start changes the
    /// velocities first, and the rate is computed after it).
    /// `warmed`: the caller already applied the warm start ([`Self::warm_stiffness`], then
    /// [`Self::apply_warm`] with g_i of it from its own pass).
    pub fn solve(&mut self, pairs: &Pairs, fluid: &mut Fluid, problem: &Problem) -> Outcome {
        let &Problem {
            residual: warm,
            eta,
            min_iterations: min,
            max_iterations: max,
            dt,
            warm_start,
            initial_rate,
            warmed,
        } = problem;
        let n = fluid.len();
        self.rate.resize(n, 0.0);
        self.residual.resize(n, 0.0);
        self.kappa.resize(n, 0.0);
        self.dv.resize(n, Vec3A::ZERO);
        let inv_dt2 = 1.0 / (dt * dt);
        if !warmed {
            self.total.clear();
            self.total.resize(n, 0.0);
            if warm_start {
                self.warm_stiffness(pairs, fluid, warm);
                self.apply(pairs, fluid, dt);
            }
        }
        // The first residual, at the (warm-started) velocities: from the density pass's rate where
        // the velocities are still the ones it saw.
        match initial_rate {
            Some(rate) if !warm_start && !warmed => {
                self.rate.copy_from_slice(rate);
                self.residual_from_rate(pairs, fluid, warm, dt);
            }
            _ => self.compute_residual(pairs, fluid, warm, dt),
        }
        let mut iterations = 0;
        let mut error;
        loop {
            error = DensityError::of_residuals(&self.residual);
            if (iterations >= min && error.avg <= eta as f64) || iterations >= max {
                break;
            }
            (
                &mut self.kappa,
                &mut self.total,
                &self.residual,
                &fluid.alpha,
            )
                .into_par_iter()
                .for_each(|(k, t, &b, &a)| {
                    *k = projected_increment(b, a * inv_dt2, *t);
                    *t += *k;
                });
            self.apply(pairs, fluid, dt);
            self.compute_residual(pairs, fluid, warm, dt);
            iterations += 1;
        }
        let stored = match warm {
            Residual::Density => &mut fluid.kappa,
            Residual::Divergence => &mut fluid.kappa_v,
        };
        stored.copy_from_slice(&self.total);
        Outcome { iterations, error }
    }

    /// b_i from the density rate at the current velocities.
    fn compute_residual(&mut self, pairs: &Pairs, fluid: &Fluid, kind: Residual, dt: f32) {
        pairs.density_rate(At::Cached(&fluid.x), &fluid.v, &mut self.rate);
        self.residual_from_rate(pairs, fluid, kind, dt);
    }

    /// b_i from the density rate in `self.rate` (0 for particles that take no part).
    fn residual_from_rate(&mut self, pairs: &Pairs, fluid: &Fluid, kind: Residual, dt: f32) {
        let inv_rho0 = 1.0 / pairs.rest_density;
        let rate = &self.rate;
        self.residual.par_iter_mut().enumerate().for_each(|(i, b)| {
            *b = match kind {
                _ if excluded(pairs, kind, i) => 0.0,
                Residual::Density => fluid.density[i] * inv_rho0 + dt * rate[i] - 1.0,
                Residual::Divergence => dt * rate[i],
            };
        });
    }

    /// The warm start's stiffness κ_i, [`WARM_START`] of the stored one of `kind` (0 for particles that
    /// take no part), which also starts this step's sum. A caller that computes g_i(κ) in a pass of its
    /// own applies it with [`Self::apply_warm`] and solves with `warmed`.
    pub fn warm_stiffness(&mut self, pairs: &Pairs, fluid: &Fluid, kind: Residual) -> &[f32] {
        let n = fluid.len();
        self.kappa.resize(n, 0.0);
        self.total.resize(n, 0.0);
        let stored = match kind {
            Residual::Density => &fluid.kappa,
            Residual::Divergence => &fluid.kappa_v,
        };
        self.kappa
            .par_iter_mut()
            .zip(stored)
            .enumerate()
            .for_each(|(i, (k, &s))| {
                *k = if excluded(pairs, kind, i) {
                    0.0
                } else {
                    WARM_START * s
                };
            });
        self.total.copy_from_slice(&self.kappa);
        &self.kappa
    }

    /// v_i −= Δt g_i(κ) for the warm start's κ, with `g` = g_i(κ) computed by the caller
    /// ([`Pairs::density_alpha_and_symmetric_gradient`]).
    pub fn apply_warm(&self, pairs: &Pairs, fluid: &mut Fluid, g: &[Vec3A], dt: f32) {
        kick(pairs, fluid, &self.kappa, g, dt);
    }

    /// v_i −= Δt g_i(κ)  (Eqs. 13–14).
    fn apply(&mut self, pairs: &Pairs, fluid: &mut Fluid, dt: f32) {
        pairs.symmetric_gradient(At::Cached(&fluid.x), &self.kappa, &mut self.dv);
        kick(pairs, fluid, &self.kappa, &self.dv, dt);
    }
}

/// v_i −= Δt g_i for the stiffness `kappa` whose g_i(κ) is `g`; the bodies take the reaction.
fn kick(pairs: &Pairs, fluid: &mut Fluid, kappa: &[f32], g: &[Vec3A], dt: f32) {
    pairs.record_reaction(At::Cached(&fluid.x), kappa, dt);
    fluid
        .v
        .par_iter_mut()
        .zip(g)
        .for_each(|(v, dv)| *v -= dt * *dv);
}

/// Whether particle i takes no part in the solve: in the divergence-free solve, one with too few
/// neighbours, whose density rate is unreliable. It keeps no stiffness.
fn excluded(pairs: &Pairs, kind: Residual, i: usize) -> bool {
    kind == Residual::Divergence && pairs.neighbour_count(i) < MIN_NEIGHBOURS
}
