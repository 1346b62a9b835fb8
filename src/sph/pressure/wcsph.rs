//! Weakly compressible SPH (Becker & Teschner 2007), the baseline: Tait pressure p_i = B((ρ_i/ρ_0)^γ − 1)
//! (Eq. 7, clamped at 0), B = ρ_0 c²/γ, and the symmetric pressure force a_i = −ρ_0 g_i(p/ρ²) with Akinci
//! boundary terms, integrated by symplectic Euler. Its time step is bounded by the acoustic CFL 0.4 h / c.

use super::{DensityError, PressureReport, PressureSolver};
use crate::sph::fields::{At, GradientCache, Pairs};
use crate::sph::particles::Fluid;
use glam::Vec3A;

pub struct Wcsph {
    /// Numerical speed of sound c, m/s.
    pub speed_of_sound: f32,
    /// Tait exponent γ.
    pub gamma: f32,
    /// Kernel support h, for the acoustic time-step bound.
    pub support: f32,
    s: Vec<f32>,
    acc: Vec<Vec3A>,
}

impl Wcsph {
    pub fn new(speed_of_sound: f32, gamma: f32, support: f32) -> Self {
        Self {
            speed_of_sound,
            gamma,
            support,
            s: Vec::new(),
            acc: Vec::new(),
        }
    }
}

impl PressureSolver for Wcsph {
    fn name(&self) -> &'static str {
        "wcsph"
    }

    fn uses_divergence_solver(&self) -> bool {
        false
    }

    fn max_time_step(&self) -> Option<f32> {
        Some(0.4 * self.support / self.speed_of_sound)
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
        let n = fluid.len();
        let rho0 = pairs.rest_density;
        let b = rho0 * self.speed_of_sound * self.speed_of_sound / self.gamma;
        self.s.resize(n, 0.0);
        self.acc.resize(n, Vec3A::ZERO);
        let relative: Vec<f32> = fluid.density.iter().map(|d| d / rho0).collect();
        for ((s, &r), &rho) in self.s.iter_mut().zip(&relative).zip(&fluid.density) {
            let p = (b * (r.powf(self.gamma) - 1.0)).max(0.0);
            *s = p / (rho * rho);
        }
        pairs.symmetric_gradient(At::Cached(&fluid.x), &self.s, &mut self.acc);
        pairs.record_reaction(At::Cached(&fluid.x), &self.s, dt * rho0);
        for i in 0..n {
            fluid.v[i] -= dt * rho0 * self.acc[i];
            fluid.x[i] += dt * fluid.v[i];
        }
        PressureReport {
            iterations: 0,
            estimate: DensityError::of_relative(&relative),
        }
    }
}
