//! HYSPH's nonlinear density-constraint solver (paper Section 2.2, Algorithm 1's first loop). Positions are
//! predicted, x*_i = x_i + Δt v*_i, then projected onto C_i(x*) = ρ_i(x*)/ρ_0 − 1 ≤ 0 (Eq. 15) by Jacobi
//! iterations: densities are re-evaluated at x* every iteration (the nonlinear part), λ_i = −α_i C_i for
//! C_i > 0 (Eq. 19, in volume form: the paper's ρ_0² α_i with its negative α_i), Δx_i = g_i(λ) (Eq. 20),
//! with ∇W at x* as the paper writes it or at the step's start ([`Projection`]).
//! The velocity then follows the corrected positions, v_i = (x*_i − x_i)/Δt = v*_i + ΣΔx_i/Δt, as in
//! position-based fluids;
//! the divergence-free solve of the next step's start is Algorithm 1's second loop. The constraint is
//! evaluated at the end of the step for the boundary too: the particles of moving bodies are taken at
//! x*_b = x_b + Δt v_b, where the bodies will be when the fluid reaches x* (bodies move after the solve).
//! See docs/solvers.md.

use super::{
    projected_increment, DensityError, PressureReport, PressureSolver, Tolerances, WARM_START,
};
use crate::sph::fields::{At, GradientCache, Pairs};
use crate::sph::particles::Fluid;
use glam::Vec3A;
use rayon::prelude::*;

pub struct Hysph {
    tol: Tolerances,
    predicted_x: Vec<Vec3A>,
    /// x*_b of the boundary particles, when some move (bodies); empty otherwise.
    predicted_boundary_x: Vec<Vec3A>,
    density: Vec<f32>,
    lambda: Vec<f32>,
    /// Σ −λ_i over this step's iterations: the next step's warm start (kept in `Fluid::kappa`).
    total: Vec<f32>,
    dx: Vec<Vec3A>,
    /// Σ Δx_i over the iterations, kept apart from x* so v = v* + Σ Δx / Δt does not lose the small
    /// correction to the rounding of the absolute positions (momentum stays conserved to f32 precision).
    correction: Vec<Vec3A>,
    /// Gradient factors at x*, for the densities there, when the correction's direction is taken at the
    /// start of the step ([`Projection::Start`]).
    star_cache: GradientCache,
    projection: Projection,
}

impl Hysph {
    pub fn new(tol: Tolerances, projection: Projection) -> Self {
        Self {
            tol,
            predicted_x: Vec::new(),
            predicted_boundary_x: Vec::new(),
            density: Vec::new(),
            lambda: Vec::new(),
            total: Vec::new(),
            dx: Vec::new(),
            correction: Vec::new(),
            star_cache: GradientCache::default(),
            projection,
        }
    }
}

/// Where the density constraint's correction Δx_i = −g_i(−λ) (Eq. 20) takes its kernel gradients
/// (`simulation.hysph_projection`; docs/solvers.md, "HYSPH's projection").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Projection {
    /// At the start-of-step positions x, as SHAKE (Ryckaert et al. 1977) takes a constraint's
    /// gradient at the start of the step; the constraint is still evaluated at x* (the nonlinear
    /// densities). The velocity update v = v* + ΣΔx/Δt is then a pressure impulse along ∇W at x, as in
    /// DFSPH, and the projection damps waves far less (docs/solvers.md). The default.
    #[default]
    Start,
    /// At the predicted positions x*, as the paper (and position-based fluids) write it: an implicit
    /// Euler step of the constraint force, which damps the sloshing box's first mode 1.6× as fast.
    Paper,
}

/// With [`Projection::Start`], a step whose mean density error rose in this many iterations in a row
/// takes the rest of its iterations with the gradients at x* ([`Projection::Paper`]): the frozen
/// gradients are a chord method, which stops contracting once x* has moved far from x (the sloshing box's
/// lattice start at Δt = 5 ms: the error fell for 55 iterations, then grew; docs/solvers.md).
const STALLS_BEFORE_REFRESH: u32 = 2;

impl PressureSolver for Hysph {
    fn name(&self) -> &'static str {
        "hysph"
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
        dt_prev: f32,
    ) -> PressureReport {
        let n = fluid.len();
        let tol = self.tol;
        self.density.resize(n, 0.0);
        self.lambda.resize(n, 0.0);
        self.total.resize(n, 0.0);
        self.dx.resize(n, Vec3A::ZERO);
        self.correction.clear();
        self.correction.resize(n, Vec3A::ZERO);
        self.predicted_x.clear();
        self.predicted_x
            .par_extend(fluid.x.par_iter().zip(&fluid.v).map(|(x, v)| *x + dt * *v));
        let boundary = pairs.boundary;
        self.predicted_boundary_x.clear();
        self.predicted_boundary_x.par_extend(
            boundary
                .x
                .par_iter()
                .zip(&boundary.velocity)
                .map(|(x, v)| *x + dt * *v),
        );
        // The boundary where the step starts (the start projection's gradients) and, for the constraint,
        // where it ends.
        let start_pairs = pairs;
        let pairs = &Pairs {
            boundary_x: if boundary.velocity.is_empty() {
                &boundary.x
            } else {
                &self.predicted_boundary_x
            },
            ..*pairs
        };
        let inv_rho0 = 1.0 / pairs.rest_density;
        // The warm start's push is ½ Σ−λ/Δt_prev² (last step's pressure) times Δt²: it assumes that
        // pressure lasts the whole new step. When Δt grows, that extrapolates a transient (an impact)
        // beyond the time it acted, and HYSPH's density at x* cannot take the over-push back once it has
        // moved a particle out of the contact (the density saturates; DFSPH's linear residual does not).
        // So over a longer step it carries last step's impulse instead: Δt Δt_prev, not Δt².
        let warm_dt = dt.min(dt_prev);
        let mut iterations = 0;
        // Iterations in a row whose mean error rose (the start projection's safeguard).
        let mut stalls = 0;
        // Algorithm 1's loop: while (ρ_error > η) ∨ (iter < solver_iter), each iteration evaluates the
        // densities at x*, corrects x* by them and takes their error as ρ_error. The error that ends the
        // loop is thus the one before the last correction (one density pass per iteration, none after
        // the last): what the solve leaves is lower still, and the next step's start measures it exactly.
        // The start projection also measures the state its last correction made (below).
        let mut estimate = DensityError {
            avg: f64::INFINITY,
            max: f64::INFINITY,
        };
        // Whether the state before the last correction was within the tolerance (the start projection).
        let mut below_before = false;
        while (self.projection == Projection::Start
            || iterations < tol.min_iterations
            || estimate.avg > tol.density as f64)
            && iterations < tol.max_iterations
        {
            // The densities at x*; with the paper's projection the cache then holds the gradients there
            // (the start-of-step ones are not needed any more), with the start projection it keeps them.
            let density_cache = match self.projection {
                Projection::Start => &mut self.star_cache,
                Projection::Paper => &mut *cache,
            };
            pairs.density_and_alpha(&self.predicted_x, &mut self.density, None, density_cache);
            self.density.par_iter_mut().for_each(|d| *d *= inv_rho0);
            let previous = estimate.avg;
            estimate = DensityError::of_relative(&self.density);
            if estimate.avg > previous {
                stalls += 1;
            } else if stalls < STALLS_BEFORE_REFRESH {
                stalls = 0;
            }
            // With frozen gradients the correction computed from a state within the tolerance can leave
            // more error than that state had, so the start projection measures the state that correction
            // made, and ends there only if it is within the tolerance too (one density pass more a step).
            if self.projection == Projection::Start {
                let below = estimate.avg <= tol.density as f64;
                if below && below_before && iterations >= tol.min_iterations {
                    break;
                }
                below_before = below;
            }
            // −λ_i = α_i C_i (Eq. 19), as a projected update of the accumulated Σ−λ_i ≥ 0, so only
            // compression is corrected and an over-correction can be taken back (the paper's "if C_i > 0"
            // on the accumulated value; docs/solvers.md); Δx_i = −g_i(−λ) (Eq. 20). With warm start the
            // first correction also carries half of last step's summed −λ, rescaled to this step (our
            // addition, as DFSPH's warm start), at no extra pass.
            let first = iterations == 0;
            (
                &mut self.lambda,
                &mut self.total,
                &self.density,
                (&fluid.alpha, &fluid.kappa),
            )
                .into_par_iter()
                .for_each(|(lambda, total, &density, (&alpha, &kappa))| {
                    let carried = if first {
                        let warm = if tol.warm_start {
                            WARM_START * kappa * dt * warm_dt
                        } else {
                            0.0
                        };
                        *total = warm;
                        warm
                    } else {
                        0.0
                    };
                    let increment = projected_increment(density - 1.0, alpha, *total);
                    *total += increment;
                    *lambda = carried + increment;
                });
            // Δx_i = −g_i(−λ) with ∇W at x or at x* (and the boundary where it is then); Δv_i = −Δx_i/Δt:
            // the bodies take the reaction of the boundary part.
            let (at, x_at, at_cache) = match self.projection {
                Projection::Start if stalls < STALLS_BEFORE_REFRESH => {
                    (start_pairs, &fluid.x, &*cache)
                }
                Projection::Start => (pairs, &self.predicted_x, &self.star_cache),
                Projection::Paper => (pairs, &self.predicted_x, &*cache),
            };
            let at = Pairs {
                cache: Some(at_cache),
                ..*at
            };
            at.symmetric_gradient(At::Cached(x_at), &self.lambda, &mut self.dx);
            at.record_reaction(At::Cached(x_at), &self.lambda, 1.0 / dt);
            (&mut self.predicted_x, &mut self.correction, &self.dx)
                .into_par_iter()
                .for_each(|(x, c, dx)| {
                    *x -= *dx;
                    *c -= *dx;
                });
            iterations += 1;
        }
        if iterations > 0 {
            // Stored per Δt², as a position correction from a steady pressure grows with Δt².
            let inv_dt2 = 1.0 / (dt * dt);
            for (k, t) in fluid.kappa.iter_mut().zip(&self.total) {
                *k = t * inv_dt2;
            }
        } else {
            // Only with max_iterations = 0 (scenes require ≥ 1): nothing was evaluated.
            estimate = DensityError::default();
        }
        let inv_dt = 1.0 / dt;
        (&mut fluid.v, &self.correction)
            .into_par_iter()
            .for_each(|(v, c)| *v += *c * inv_dt);
        fluid.x.copy_from_slice(&self.predicted_x);
        PressureReport {
            iterations,
            estimate,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::{CubicSpline, KernelTable};
    use crate::sph::neighbours::{Csr, UniformGrid};
    use crate::sph::particles::Boundary;

    /// A lone fluid particle 2.5r above a plate of boundary particles (each of volume 2 (2r)³, as a single
    /// layer standing for a wall has) that moves up at `speed`: where the step ends (Δt = 5 ms, 2r closer
    /// at 4 m/s) the plate compresses it, where the step starts it does not. Returns the particle's height
    /// after the solve with the given projection.
    fn lifted_by_a_rising_plate(speed: f32, projection: Projection) -> f32 {
        let r = 0.01f32;
        let kernel = CubicSpline::new(4.0 * r);
        let table = KernelTable::new(&kernel);
        let volume = (2.0 * r).powi(3);
        let mut plate = Vec::new();
        for i in -4..=4 {
            for k in -4..=4 {
                plate.push(Vec3A::new(2.0 * r * i as f32, -2.5 * r, 2.0 * r * k as f32));
            }
        }
        let boundary = Boundary {
            volume: vec![2.0 * volume; plate.len()],
            velocity: vec![Vec3A::new(0.0, speed, 0.0); plate.len()],
            x: plate,
        };
        let mut fluid = Fluid::new(vec![Vec3A::ZERO], vec![Vec3A::ZERO]);
        let support = kernel.support();
        let (mut fluid_grid, mut boundary_grid) =
            (UniformGrid::new(support), UniformGrid::new(support));
        let (mut fluid_lists, mut boundary_lists) = (Csr::default(), Csr::default());
        fluid_grid.build(&fluid.x);
        fluid_grid.neighbours(&fluid.x, support, true, &mut fluid_lists);
        boundary_grid.build(&boundary.x);
        boundary_grid.neighbours(&fluid.x, support, false, &mut boundary_lists);
        let pairs = Pairs::of_lists(
            &kernel,
            &table,
            volume,
            &fluid_lists,
            &boundary_lists,
            &boundary,
        );
        let mut cache = GradientCache::default();
        pairs.density_and_alpha(
            &fluid.x,
            &mut fluid.density,
            Some(&mut fluid.alpha),
            &mut cache,
        );
        assert!(
            fluid.density[0] < 1000.0,
            "at the start of the step the plate does not compress the particle: ρ = {}",
            fluid.density[0]
        );
        Hysph::new(Tolerances::defaults(false), projection)
            .solve(&pairs, &mut cache, &mut fluid, 0.005, 0.005);
        fluid.x[0].y
    }

    /// With either projection: the start one takes the plate's gradients where it was, but its
    /// constraint where it will be.
    #[test]
    fn the_constraint_sees_a_moving_plate_where_it_will_be() {
        for projection in [Projection::Paper, Projection::Start] {
            let lifted = lifted_by_a_rising_plate(4.0, projection);
            assert!(
                lifted > 0.001,
                "{projection:?}: the rising plate lifted the particle by only {lifted} m"
            );
            assert_eq!(
                lifted_by_a_rising_plate(0.0, projection),
                0.0,
                "{projection:?}: a plate at rest moves nothing"
            );
        }
    }
}
