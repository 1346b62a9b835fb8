//! The state a checkpoint keeps (crate::io::checkpoint writes it): everything of a [`Simulation`] that
//! evolves from step to step, with one named [`Section`] per component that keeps state of its own (the
//! moving solids, the force units with per-particle state; docs/architecture.md, "Plug-in points").

use super::Simulation;
use crate::sph::step_control::IterationBound;
use glam::Vec3A;

/// Everything that evolves from step to step: restoring it into a simulation of the same scene continues
/// the run bit for bit (kernel, boundary and neighbour lists are rebuilt from the scene and positions).
#[derive(Clone, Debug, PartialEq)]
pub struct SimState {
    pub steps: u64,
    pub time: f64,
    pub dt_prev: f32,
    /// The iteration bound on Δt (crate::sph::step_control; +∞: none).
    pub dt_iterations: f32,
    /// Per fluid particle, in slot order.
    pub x: Vec<Vec3A>,
    pub v: Vec<Vec3A>,
    pub kappa: Vec<f32>,
    pub kappa_v: Vec<f32>,
    pub id: Vec<u32>,
    /// The state of the moving solids ([`BODIES_SECTION`]) and of the force units with state (named
    /// after their registry line, crate::sph::forces::REGISTRY), in that order.
    pub sections: Vec<Section>,
}

/// A named part of a [`SimState`] that one component saves and loads on its own.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    pub name: String,
    pub bytes: Vec<u8>,
}

/// The section of the moving solids' state (crate::sph::coupling::MovingSolids::save).
pub const BODIES_SECTION: &str = "rigid_bodies";

impl SimState {
    /// The bytes of section `name`, if the state has it.
    pub fn section(&self, name: &str) -> Option<&[u8]> {
        self.sections
            .iter()
            .find(|s| s.name == name)
            .map(|s| &s.bytes[..])
    }
}

impl Simulation {
    /// The evolving state, for a checkpoint.
    pub fn state(&self) -> SimState {
        let f = &self.fluid;
        SimState {
            steps: self.steps,
            time: self.time,
            dt_prev: self.dt_prev,
            dt_iterations: self.iteration_bound.dt,
            x: f.x.clone(),
            v: f.v.clone(),
            kappa: f.kappa.clone(),
            kappa_v: f.kappa_v.clone(),
            id: f.id.clone(),
            sections: self.sections(),
        }
    }

    /// The bodies' section, then each force unit's with state.
    fn sections(&self) -> Vec<Section> {
        let bodies = self.solids.as_ref().map(|r| Section {
            name: BODIES_SECTION.into(),
            bytes: r.save(),
        });
        let units = self.forces.iter().filter_map(|u| {
            u.force.save().map(|bytes| Section {
                name: u.name.into(),
                bytes,
            })
        });
        bodies.into_iter().chain(units).collect()
    }

    /// Continues from `state` (taken from a simulation of the same scene). Each force unit loads its
    /// section (a unit without one keeps its fresh state; a section no unit of this run has is left
    /// unread). Panics if the particle count differs or the bodies' or a unit's section does not read:
    /// the caller checks that a checkpoint belongs to the scene.
    pub fn restore(&mut self, state: SimState) {
        if let Some(solids) = &mut self.solids {
            let bytes = state.section(BODIES_SECTION).unwrap_or_default();
            if let Err(e) = solids.restore(bytes) {
                panic!("checkpoint of another scene: the rigid bodies' state does not read ({e})");
            }
        }
        for u in &mut self.forces {
            if let Some(bytes) = state.section(u.name) {
                if let Err(e) = u.force.load(bytes) {
                    panic!(
                        "checkpoint of another scene: section {} does not read ({e})",
                        u.name
                    );
                }
            }
        }
        self.place_bodies();
        assert_eq!(
            state.x.len(),
            self.fluid.len(),
            "checkpoint of another scene"
        );
        self.steps = state.steps;
        self.time = state.time;
        self.dt_prev = state.dt_prev;
        self.iteration_bound = IterationBound {
            dt: state.dt_iterations,
        };
        let f = &mut self.fluid;
        f.x = state.x;
        f.v = state.v;
        f.kappa = state.kappa;
        f.kappa_v = state.kappa_v;
        f.id = state.id;
    }
}
