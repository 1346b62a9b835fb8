//! The settled start (`[settle]`, docs/validation.md "The settled start"): the import stage runs the
//! scene's own solver from the lattice under gravity until the water is at rest, and the particles start
//! t = 0 there. Kinetic damping (dynamic relaxation): whenever the fluid's kinetic energy falls below the
//! previous step's, every velocity is set to zero, so the water only ever moves downhill in energy and
//! stops where its potential energy is least. It is done when the centre of mass sinks slower than
//! `settle.tolerance` over the last [`WINDOW`] seconds.
//!
//! While it settles, relaxation zones and turbulence models are off, HYSPH takes the paper's projection
//! ([`SETTLE_PROJECTION`]), rigid bodies and wave makers are held at their scene poses (they start moving at t = 0 from there), and every fluid box stands in temporary
//! walls on its faces inside the tank ([`sampling::holding_walls`]), so a dam break's column is a column
//! at rest at t = 0. The velocities the scene gives its blocks are set again afterwards.

use super::build::Bodies;
use super::error::SceneError;
use super::loaded::LoadedScene;
use super::prepared::Prepared;
use super::sampling;
use crate::sph::boundary;
use crate::sph::forces::Turbulence;
use crate::sph::particles::Boundary;
use crate::sph::pressure::hysph::Projection;
use crate::sph::simulation::fluid_volume;
use glam::Vec3A;
use std::collections::VecDeque;
use std::path::Path;

/// The window over which the centre of mass's sinking speed is measured, s.
pub const WINDOW: f64 = 0.1;

/// HYSPH settles with the paper's projection whatever the scene runs with: both projections hold the same
/// density constraint, so they rest in the same states, and the paper's, which damps, gets there sooner
/// (the 59K dam break's column: 0.41 s simulated and 20 s against 0.54 s and 34 s with the start
/// projection).
pub const SETTLE_PROJECTION: Projection = Projection::Paper;

/// What a settle did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SettleReport {
    /// Simulated seconds it took.
    pub time: f64,
    pub steps: u64,
    /// The centre of mass's sinking speed over the last [`WINDOW`] s, m/s.
    pub sink_speed: f64,
    /// The largest particle speed one step after the last time the velocities were zeroed, m/s: what the
    /// solver makes of the settled state in one step.
    pub residual_speed: f64,
    /// Kinetic + potential energy given up, J.
    pub energy_released: f64,
    /// Temporary wall particles that held the fluid boxes.
    pub holding_particles: usize,
}

/// Progress of a settle, after each step.
pub struct SettleProgress {
    pub time: f64,
    pub time_limit: f64,
    /// The sinking speed over the last window once a window has passed, m/s.
    pub sink_speed: Option<f64>,
}

impl LoadedScene {
    /// Whether the import stage settles this scene: `settle.enabled`, gravity, and water to settle.
    pub fn settles(&self) -> bool {
        let g = self.scene.simulation.gravity;
        self.scene.settle.enabled && g.iter().any(|&c| c != 0.0) && !self.scene.fluid.is_empty()
    }

    /// The particles `p` (as sampled) settled at rest ([`self`](crate::scene::settle)); mesh bodies'
    /// samples come from (and go to) `mesh_cache`; `progress` sees every step.
    pub fn settle(
        &self,
        p: Prepared,
        mesh_cache: Option<&Path>,
        progress: &mut dyn FnMut(&SettleProgress),
    ) -> Result<(Prepared, SettleReport), SceneError> {
        let settings = &self.scene.settle;
        let mut config = self.sim_config()?;
        config.turbulence = Turbulence::default();
        config.hysph_projection = SETTLE_PROJECTION;
        let d = 2.0 * config.particle_radius;
        let (wall_x, cell) = sampling::holding_walls(&self.scene);
        let mut walls = Boundary {
            x: p.boundary.x.clone(),
            volume: p.boundary.volume.clone(),
            velocity: Vec::new(),
        };
        walls
            .volume
            .extend(boundary::volumes(fluid_volume(&config), d, &cell));
        walls.x.extend_from_slice(&wall_x);
        let n = p.fluid_x.len();
        let start = Prepared {
            fluid_x: p.fluid_x,
            fluid_v: vec![Vec3A::ZERO; n],
            boundary: walls,
        };
        let mut sim = self.assemble(config, start, mesh_cache, Bodies::Held)?;

        let weight = sim.particle_mass() as f64
            * sim.fluid.len() as f64
            * sim.config.gravity.length() as f64;
        let start = sim.energies();
        let mut potential = VecDeque::from([(0.0, start.potential)]);
        let mut report = SettleReport {
            holding_particles: wall_x.len(),
            ..Default::default()
        };
        let (mut kinetic, mut from_rest) = (0.0, true);
        loop {
            let st = sim.step(settings.time_limit - sim.time).map_err(|e| {
                self.error_at(
                    "settle",
                    format!(
                        "the settle blew up at step {}, t = {:.4} s, particle {}: {}",
                        e.step, e.time, e.particle, e.what
                    ),
                )
            })?;
            if from_rest {
                report.residual_speed = st.max_speed;
            }
            from_rest = st.energy.kinetic < kinetic;
            kinetic = st.energy.kinetic;
            if from_rest {
                sim.fluid.v.fill(Vec3A::ZERO);
                kinetic = 0.0;
            }
            potential.push_back((sim.time, st.energy.potential));
            while potential.len() > 2 && sim.time - potential[1].0 >= WINDOW {
                potential.pop_front();
            }
            let (t0, e0) = potential[0];
            let sink = (sim.time - t0 >= WINDOW - 1e-9)
                .then(|| (e0 - st.energy.potential) / (sim.time - t0) / weight);
            progress(&SettleProgress {
                time: sim.time,
                time_limit: settings.time_limit,
                sink_speed: sink,
            });
            report.time = sim.time;
            report.steps = sim.steps;
            report.sink_speed = sink.unwrap_or(f64::INFINITY);
            if sink.is_some_and(|s| s <= settings.tolerance) {
                break;
            }
            if sim.time >= settings.time_limit - 1e-9 {
                let sink = sink.map_or("unknown".to_string(), |s| format!("{:.3} mm/s", 1e3 * s));
                return Err(self.error_at(
                    "settle.time_limit",
                    format!(
                        "the water did not settle within {} s: its centre of mass still sinks at {sink} \
                         (settle.tolerance = {} mm/s); raise settle.time_limit, raise settle.tolerance, \
                         or set settle.enabled = false",
                        settings.time_limit,
                        1e3 * settings.tolerance
                    ),
                ));
            }
        }
        let end = sim.energies();
        report.energy_released = start.total() - end.potential;
        // Scene order again (the solver re-sorts along the z-order curve), with the blocks' velocities.
        let mut fluid_x = vec![Vec3A::ZERO; sim.fluid.len()];
        for (x, &i) in sim.fluid.x.iter().zip(&sim.fluid.id) {
            fluid_x[i as usize] = *x;
        }
        Ok((
            Prepared {
                fluid_x,
                fluid_v: p.fluid_v,
                boundary: p.boundary,
            },
            report,
        ))
    }
}
