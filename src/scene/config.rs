//! The solver's [`SimConfig`] from a loaded scene: the `[simulation]` section and the container in the
//! solver's single precision. A value the validation let through but that f32 cannot hold (it overflows, or
//! a positive one rounds to 0) is an error naming its key, not a solver fed infinities.

use super::error::SceneError;
use super::loaded::LoadedScene;
use super::schema::Scene;
use crate::sph::forces::{micropolar, Turbulence};
use crate::sph::pressure::Tolerances;
use crate::sph::SimConfig;
use glam::Vec3A;

/// Casts the scene's f64 values to f32, naming the key of one that does not fit with `err(key, what)`.
struct Single<F> {
    err: F,
}

impl<E, F: Fn(&str, String) -> E> Single<F> {
    /// `v` as f32, finite.
    fn finite(&self, key: &str, v: f64) -> Result<f32, E> {
        let x = v as f32;
        match x.is_finite() {
            true => Ok(x),
            false => Err((self.err)(
                key,
                format!(
                    "{v:e} is too large for the solver's single precision (f32, at most 3.4·10³⁸)"
                ),
            )),
        }
    }

    /// `v` (> 0 after validation) as f32, finite and still > 0.
    fn positive(&self, key: &str, v: f64) -> Result<f32, E> {
        let x = self.finite(key, v)?;
        match x > 0.0 || v <= 0.0 {
            true => Ok(x),
            false => Err((self.err)(
                key,
                format!("{v:e} rounds to 0 in the solver's single precision (f32)"),
            )),
        }
    }

    /// Three values as a vector, each finite.
    fn vector(&self, key: &str, a: [f64; 3]) -> Result<Vec3A, E> {
        Ok(Vec3A::new(
            self.finite(key, a[0])?,
            self.finite(key, a[1])?,
            self.finite(key, a[2])?,
        ))
    }
}

/// The solver settings of `scene` in the solver's units; a value f32 cannot hold is `err(key, what)`.
fn convert<E>(scene: &Scene, err: impl Fn(&str, String) -> E) -> Result<SimConfig, E> {
    let s = &scene.simulation;
    let c = &scene.container;
    let f = Single { err };
    let key = |k: &str| format!("simulation.{k}");
    Ok(SimConfig {
        solver: s.solver,
        particle_radius: f.positive(&key("particle_radius"), s.particle_radius)?,
        support: f.positive(
            &key("particle_radius"),
            s.support_factor * s.particle_radius,
        )?,
        rest_density: f.positive(&key("rest_density"), s.rest_density)?,
        gravity: f.vector(&key("gravity"), s.gravity)?,
        viscosity: f.finite(&key("viscosity"), s.viscosity)?,
        xsph: f.finite(&key("xsph"), s.xsph)?,
        turbulence: Turbulence {
            kind: s.turbulence,
            micropolar: micropolar::Parameters {
                form: s.micropolar_form,
                transfer: f.finite(&key("transfer_coefficient"), s.transfer_coefficient)?,
                microinertia: f.positive(&key("microinertia"), s.microinertia)?,
                rotational_viscosity: f
                    .finite(&key("rotational_viscosity"), s.rotational_viscosity)?,
                smoothing_time: f.positive(&key("omega_smoothing_time"), s.omega_smoothing_time)?,
            },
            confinement: f.finite(&key("confinement"), s.confinement)?,
        },
        cfl: f.positive(&key("cfl"), s.cfl)?,
        dt_min: f.positive(&key("dt_min"), s.dt_min)?,
        dt_max: f.positive(&key("dt_max"), s.dt_max)?,
        time_step: s.time_step,
        tolerances: Tolerances {
            density: f.positive(
                &key("density_tolerance_pct"),
                s.density_tolerance_pct / 100.0,
            )?,
            divergence: f.positive(
                &key("divergence_tolerance_pct"),
                s.divergence_tolerance_pct / 100.0,
            )?,
            min_iterations: s.min_iterations,
            max_iterations: s.max_iterations,
            divergence_min_iterations: s.divergence_min_iterations,
            divergence_max_iterations: s.divergence_max_iterations,
            warm_start: s.warm_start,
        },
        sort_interval: s.sort_interval,
        domain_min: f.vector("container.min", c.min)?,
        domain_max: f.vector("container.max", c.max)?,
        wcsph_speed_of_sound: f.positive(&key("speed_of_sound"), s.speed_of_sound)?,
        wcsph_gamma: f.finite(&key("tait_gamma"), s.tait_gamma)?,
        hysph_projection: s.hysph_projection,
        zones: Vec::new(),
        guide: None,
    })
}

/// The first value of `scene` that f32 cannot hold, as (key path, what is wrong), like the validation's.
pub(super) fn problem(scene: &Scene) -> Option<(String, String)> {
    convert(scene, |key, what| (key.to_string(), what)).err()
}

impl TryFrom<&LoadedScene> for SimConfig {
    type Error = SceneError;

    /// Solver settings in the solver's units; an error names the key whose value f32 cannot hold. The
    /// relaxation zones (their target seas) are left empty: [`LoadedScene::build_with`] adds them, so
    /// that reading the settings (the import's radius and volumes) does not build an ocean.
    fn try_from(ls: &LoadedScene) -> Result<Self, SceneError> {
        convert(&ls.scene, |key, what| ls.error_at(key, what))
    }
}

impl LoadedScene {
    /// Solver settings in the solver's units ([`SimConfig::try_from`]).
    pub fn sim_config(&self) -> Result<SimConfig, SceneError> {
        SimConfig::try_from(self)
    }
}
