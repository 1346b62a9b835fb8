//! The time step: the CFL step ([`time_step`]) and its pressure-iteration bound ([`IterationBound`],
//! `simulation.time_step = "cfl_iterations"`, the default).
//!
//! The CFL step is set by the fastest particle. In still or slow deep water it sits at `dt_max`, and there
//! the density solve is what costs: each step its warm start keeps half of last step's pressure, and the
//! iterations rebuild the other half from a density error just above η_ρ, so the iterations a step grow
//! as Δt² (docs/solvers.md, "What the ½ costs"). At Δt = 5 ms a resting 0.6 m column takes 65 iterations
//! a step, at 1 ms 4.5, and a 2 m column hits the iteration limit every step and misses η_ρ. So when a
//! step takes more than [`HIGH`] density iterations, the next steps are bounded to the Δt that would take
//! about [`HIGH`] (the Δt² law: Δt · √(HIGH / K), at most halving a step); the bound is loosened by
//! [`GROWTH`] a step once a step takes at most [`LOW`], and dropped when it reaches `dt_max`. Between the
//! two the bound stays, so Δt does not hunt. It depends only on iteration counts, so a run stays
//! deterministic; it is part of the checkpointed state. SPlisHSPlasH has an iteration-driven CFL mode too
//! ("CFL - iterations"); this rule is ours.

use super::reduce;
use glam::Vec3A;
use serde::{Deserialize, Serialize};

/// What the CFL step reads of the run's settings (crate::sph::SimConfig's).
#[derive(Clone, Copy, Debug)]
pub struct CflSettings {
    /// λ_cfl in Δt = λ_cfl · 2r / v_max.
    pub cfl: f32,
    pub particle_radius: f32,
    pub dt_min: f32,
    pub dt_max: f32,
}

/// Δt = λ_cfl · 2r / v_max (v_max of v + Δt_prev a and of the moving boundary particles' speed
/// `boundary_speed`), within [dt_min, dt_max], then within `limit` (the solver's bound, the
/// pressure-iteration bound, [`IterationBound`], and the force units' bounds, such as the conservative
/// micropolar form's viscous one). The distance to the next frame, `max_dt`, is then divided into
/// n = ⌈max_dt/Δt⌉ equal steps, so frames land exactly and Δt changes smoothly (halving the last steps of
/// every frame made the warm starts over-correct and kick the fluid), unless that would go below dt_min:
/// then full steps and a shorter last one.
pub fn time_step(
    c: &CflSettings,
    limit: f32,
    v: &[Vec3A],
    acc: &[Vec3A],
    boundary_speed: f32,
    dt_prev: f32,
    max_dt: f64,
) -> f32 {
    let vmax = reduce::max(v.len(), |i| (v[i] + dt_prev * acc[i]).length() as f64) as f32;
    let vmax = vmax.max(boundary_speed);
    let mut dt = if vmax > 0.0 {
        c.cfl * 2.0 * c.particle_radius / vmax
    } else {
        c.dt_max
    };
    dt = dt.clamp(c.dt_min, c.dt_max).min(limit);
    // A remainder within 1e-5 (relative) of n steps takes n, not n + 1: Δt in f32 is not exact.
    let steps = (max_dt / dt as f64 * (1.0 - 1e-5)).ceil().max(1.0);
    let even = max_dt / steps;
    if even >= c.dt_min as f64 || steps == 1.0 {
        even as f32
    } else {
        // A fixed step (dt_min near Δt) that does not divide the frame: full steps, then the remainder.
        dt.min(max_dt as f32)
    }
}

/// How the time step is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeStepControl {
    /// Δt = λ_cfl · 2r / v_max within [dt_min, dt_max] (SPlisHSPlasH's default, the bench's setting).
    Cfl,
    /// The CFL step, also bounded so the density solve takes about [`HIGH`] iterations at most.
    #[default]
    CflIterations,
}

/// Density iterations a step above which the time step is bounded (with the scene's default minimum of 2;
/// 2 × `min_iterations` if that is larger).
pub const HIGH: u32 = 10;
/// Density iterations a step at or below which the bound is loosened (half of the upper threshold).
pub const LOW: u32 = HIGH / 2;
/// Factor the bound grows by per step while the iterations are at or below the lower threshold.
pub const GROWTH: f32 = 1.02;
/// The most a bound shrinks a step in one go.
pub const MAX_SHRINK: f32 = 0.5;

/// The iteration bound on Δt: `f32::INFINITY` while there is none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationBound {
    pub dt: f32,
}

impl Default for IterationBound {
    fn default() -> Self {
        Self { dt: f32::INFINITY }
    }
}

impl IterationBound {
    /// Takes a finished step of length `dt` whose density solve took `iterations`, under a solver
    /// minimum of `min_iterations` and the scene's `dt_max`. Solvers without iterations (WCSPH, 0)
    /// leave it alone.
    pub fn update(&mut self, iterations: u32, min_iterations: u32, dt: f32, dt_max: f32) {
        let high = HIGH.max(2 * min_iterations);
        let low = high / 2;
        if iterations == 0 {
            return;
        }
        if iterations > high {
            let shrink = (high as f32 / iterations as f32).sqrt().max(MAX_SHRINK);
            self.dt = dt * shrink;
        } else if iterations <= low && self.dt.is_finite() {
            self.dt *= GROWTH;
            if self.dt >= dt_max {
                self.dt = f32::INFINITY;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_follows_the_iterations_with_hysteresis() {
        let mut b = IterationBound::default();
        // Few iterations: no bound.
        b.update(3, 2, 5e-3, 5e-3);
        assert_eq!(b.dt, f32::INFINITY);
        // 40 iterations at 4 ms: √(10/40) = ½ of the step.
        b.update(40, 2, 4e-3, 5e-3);
        assert_eq!(b.dt, 2e-3);
        // 1000 iterations: at most halving.
        b.update(1000, 2, 2e-3, 5e-3);
        assert_eq!(b.dt, 1e-3);
        // Within the band it stays.
        b.update(7, 2, 1e-3, 5e-3);
        assert_eq!(b.dt, 1e-3);
        // At or below 5 it grows by GROWTH a step, and goes once it reaches dt_max: from 1 ms to 5 ms
        // that takes ⌈ln 5 / ln GROWTH⌉ steps (82 at 2 %).
        b.update(5, 2, 1e-3, 5e-3);
        assert!((b.dt - 1e-3 * GROWTH).abs() < 1e-9);
        let mut steps = 1;
        while b.dt.is_finite() {
            b.update(2, 2, b.dt, 5e-3);
            steps += 1;
            assert!(steps < 1000, "the bound never goes");
        }
        let expected = (5.0f64.ln() / (GROWTH as f64).ln()).ceil() as i32;
        assert!(
            (steps - expected).abs() <= 1,
            "{steps} steps, expected {expected}"
        );
        // WCSPH (no iterations) leaves it alone; a larger solver minimum widens the band.
        let mut b = IterationBound { dt: 1e-3 };
        b.update(0, 2, 1e-3, 5e-3);
        assert_eq!(b.dt, 1e-3);
        b.update(16, 8, 1e-3, 5e-3);
        assert_eq!(b.dt, 1e-3);
        b.update(8, 8, 1e-3, 5e-3);
        assert!((b.dt - 1e-3 * GROWTH).abs() < 1e-9);
    }
}
