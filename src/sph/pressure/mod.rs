//! Pressure solvers, one per file, behind one interface ([`PressureSolver`]), picked by name through one
//! [`registry`]. All of them share the kernel, the neighbour sums of [`crate::sph::fields`] and (DFSPH,
//! HYSPH) the divergence-free pass of [`divergence`].

pub mod dfsph;
pub mod divergence;
pub mod hysph;
pub mod jacobi;
pub mod registry;
pub mod wcsph;

pub use registry::{SolverConfig, SolverKind};

use super::fields::{GradientCache, Pairs};
use super::particles::Fluid;
use super::reduce;

/// Convergence settings shared by the iterative solvers.
#[derive(Clone, Copy, Debug)]
pub struct Tolerances {
    /// η_ρ: allowed average density error, as a fraction (0.0001 = 0.01 %).
    pub density: f32,
    /// η_div: allowed average density change per step from divergence, as a fraction.
    pub divergence: f32,
    pub min_iterations: u32,
    pub max_iterations: u32,
    pub divergence_min_iterations: u32,
    pub divergence_max_iterations: u32,
    /// Start each solve from half of the previous step's summed stiffness (DFSPH's warm start; HYSPH's
    /// first correction carries half of its last summed λ the same way; [`WARM_START`]).
    pub warm_start: bool,
}

#[cfg(test)]
impl Tolerances {
    /// The scenes' defaults (SPlisHSPlasH's): η_ρ = 0.01 %, η_div = 0.1 %, 2–100 density iterations and
    /// 1–100 divergence-free ones, with the given warm start.
    pub fn defaults(warm_start: bool) -> Self {
        Self {
            density: 1e-4,
            divergence: 1e-3,
            min_iterations: 2,
            max_iterations: 100,
            divergence_min_iterations: 1,
            divergence_max_iterations: 100,
            warm_start,
        }
    }
}

/// Fraction of last step's summed stiffness a warm start applies (SPlisHSPlasH's ½; a full warm start
/// over-corrects and blows the dam break up).
pub const WARM_START: f32 = 0.5;

/// Relaxation ω of a pressure release: a negative residual (expansion) lowers the accumulated stiffness
/// by ω α_i b_i only. Unrelaxed, releases overshoot and the Jacobi iteration diverges at large Δt (with
/// ω = ½, DFSPH's resting tank at Δt = 5 ms loses a particle through the floor at step 12; docs/solvers.md).
pub const RELEASE_RELAXATION: f32 = 0.25;

/// One projected Jacobi update of a particle's accumulated stiffness s_i (DFSPH's Σκ_i, HYSPH's Σ−λ_i):
/// the increment α_i b_i for the signed residual b_i (compression > 0), a release relaxed by
/// [`RELEASE_RELAXATION`], clamped so that s_i stays ≥ 0. The pressure only pushes and is zero where the
/// fluid is not compressed (0 ≤ s_i ⟂ b_i ≤ 0): clamping the accumulated value rather than each
/// increment lets an iteration take back what the warm start or an earlier iteration over-pushed.
pub fn projected_increment(residual: f32, alpha: f32, accumulated: f32) -> f32 {
    let b = if residual < 0.0 {
        RELEASE_RELAXATION * residual
    } else {
        residual
    };
    (b * alpha).max(-accumulated)
}

/// A density error over the fluid particles: the mean and the largest of max(ρ_i/ρ_0 − 1, 0), as
/// fractions (compression only, as SPlisHSPlasH counts it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DensityError {
    pub avg: f64,
    pub max: f64,
}

impl DensityError {
    /// The error of relative densities ρ_i/ρ_0.
    pub fn of_relative(relative_density: &[f32]) -> Self {
        Self::of_compression(relative_density.len(), |i| relative_density[i] as f64 - 1.0)
    }

    /// The error of densities ρ_i against the rest density ρ_0.
    pub fn of_densities(density: &[f32], rest_density: f32) -> Self {
        let rho0 = rest_density as f64;
        Self::of_compression(density.len(), |i| density[i] as f64 / rho0 - 1.0)
    }

    /// The compression max(b_i, 0) of residuals b_i that are already relative errors.
    pub fn of_residuals(residual: &[f32]) -> Self {
        Self::of_compression(residual.len(), |i| residual[i] as f64)
    }

    /// Mean and largest of max(c_i, 0) over the n particles' relative compressions c_i.
    fn of_compression(n: usize, compression: impl Fn(usize) -> f64 + Sync) -> Self {
        let err = |i: usize| compression(i).max(0.0);
        Self {
            avg: reduce::mean(n, err),
            max: reduce::max(n, err),
        }
    }
}

/// What a pressure solve reports for stats.csv.
#[derive(Clone, Copy, Debug, Default)]
pub struct PressureReport {
    pub iterations: u32,
    /// The solver's own estimate of the error it stopped at, the quantity its stop rule tests: HYSPH's
    /// actual densities at x* before its last correction; DFSPH's linear prediction ρ*_i/ρ_0 − 1 after
    /// its last correction; for the divergence-free solve, the predicted density change max(Dρ_i/Dt, 0)
    /// Δt/ρ_0. The actual error of the result is measured on the next step's densities
    /// ([`crate::sph::StepStats::density_error`]).
    pub estimate: DensityError,
}

/// One pressure solver. On entry `fluid.v` holds v* = v + Δt a_non-pressure and `fluid.x`, `density`,
/// `alpha` are those of the start of the step; on exit `x` and `v` are the end-of-step state. `cache` holds
/// the kernel gradients at the start-of-step positions (`pairs` has none attached); a solver that works at
/// other positions may overwrite it, which saves a second per-pair array. `dt_prev` is the previous
/// step's Δt, the one the stored stiffnesses (`kappa`) were measured over.
pub trait PressureSolver: Send {
    fn name(&self) -> &'static str;
    /// Whether the step begins with DFSPH's divergence-free solve (Bender & Koschier 2017).
    fn uses_divergence_solver(&self) -> bool;
    /// A time-step bound of the method besides CFL (WCSPH's acoustic limit).
    fn max_time_step(&self) -> Option<f32> {
        None
    }
    fn solve(
        &mut self,
        pairs: &Pairs,
        cache: &mut GradientCache,
        fluid: &mut Fluid,
        dt: f32,
        dt_prev: f32,
    ) -> PressureReport;
}
