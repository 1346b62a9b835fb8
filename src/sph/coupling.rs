//! Moving solids as the fluid solver sees them (docs/architecture.md): the interface a rigid-body engine
//! implements (crate::rigid does, with rapier) and the plain data that crosses it. The solver places the
//! solids' boundary particles, sums the fluid's reaction on them (Akinci et al. 2012's two-way coupling,
//! [`BodyCoupling`], filled by crate::sph::fields::reaction), hands each body its wrench and contact impulses, and lets the
//! engine advance them by the fluid's Δt. Nothing here knows how the bodies move.

use super::neighbours::Csr;
use glam::{DVec3, Quat, Vec3A};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The impulse and angular impulse (about the body's centre of mass) the fluid gave one rigid body.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub impulse: DVec3,
    pub angular: DVec3,
}

/// Rigid bodies in the neighbour sums: which boundary particles belong to which body, the fluid particles
/// next to any of them, and the impulses the pressure solves gave each body this step (Akinci et al. 2012's
/// two-way coupling: every boundary term a solver applies to a fluid particle acts back on the boundary
/// particle, so momentum is exchanged exactly).
#[derive(Debug, Default)]
pub struct BodyCoupling {
    /// Per boundary particle, its body, or [`BodyCoupling::STATIC`].
    pub body_of: Vec<u32>,
    /// Per body, its centre of mass at the start of the step.
    pub centre: Vec<Vec3A>,
    /// Fluid particles with at least one body particle in their boundary list, ascending.
    pub near: Vec<u32>,
    /// Per body, the wrench summed over this step's corrections.
    pub wrench: std::sync::Mutex<Vec<Wrench>>,
}

impl BodyCoupling {
    pub const STATIC: u32 = u32::MAX;

    /// Clears the step's wrenches and finds the fluid particles next to a body in `lists`.
    pub fn begin_step(&mut self, lists: &Csr) {
        let body_of = &self.body_of;
        self.near = (0..lists.len() as u32)
            .into_par_iter()
            .filter(|&i| {
                lists
                    .of(i as usize)
                    .iter()
                    .any(|&b| body_of[b as usize] != Self::STATIC)
            })
            .collect();
        let mut w = self.wrench.lock().expect("wrench lock");
        w.clear();
        w.resize(self.centre.len(), Wrench::default());
    }

    /// The wrenches summed since [`Self::begin_step`].
    pub fn wrenches(&self) -> Vec<Wrench> {
        self.wrench.lock().expect("wrench lock").clone()
    }
}

/// Where a rigid body is now: its frame and the velocity of its material points.
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub rotation: Quat,
    pub translation: Vec3A,
    pub centre_of_mass: Vec3A,
    pub velocity: Vec3A,
    pub angular_velocity: Vec3A,
}

/// One particle pushed out of a rigid body: the body takes the opposite of its momentum change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub body: usize,
    /// The particle's velocity change (multiply by its mass for the impulse it took).
    pub dv: Vec3A,
    /// Where it touched, world frame.
    pub point: Vec3A,
}

/// A body's state in a frame (`sim/bodies_NNNN.json`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct BodyPose {
    pub name: String,
    /// Position of the body frame's origin, m.
    pub translation: [f32; 3],
    /// Rotation of the body frame, quaternion x, y, z, w.
    pub rotation: [f32; 4],
    pub velocity: [f32; 3],
    pub angular_velocity: [f32; 3],
    /// Centre of mass, world frame, m.
    pub centre_of_mass: [f32; 3],
}

/// A body's boundary particles in its own frame and their volumes V_b.
pub struct Samples<'a> {
    pub x: &'a [Vec3A],
    pub volume: &'a [f32],
}

/// Moving solids coupled two-way with the fluid. Bodies are numbered 0..[`Self::len`]; every per-body
/// list is in that order, and the boundary particles of all bodies follow each other body after body.
pub trait MovingSolids: Send {
    /// Number of bodies.
    fn len(&self) -> usize;

    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Body `k`'s boundary particles in its frame, with their volumes.
    fn samples(&self, k: usize) -> Samples<'_>;

    /// Writes the world positions `x` and velocities `v` of every body's boundary particles now.
    fn place(&self, x: &mut [Vec3A], v: &mut [Vec3A]);

    /// Each body's centre of mass now, world frame (the arm of the fluid's torques).
    fn centres(&self) -> Vec<Vec3A>;

    /// Each body's frame and velocities now, for the fluid's non-penetration ([`super::collision`]).
    fn frames(&self) -> Vec<Frame>;

    /// Gives the bodies the reaction of the fluid particles (of `mass`) pushed out of them, in order.
    fn take_contacts(&mut self, contacts: &[Contact], mass: f32);

    /// Advances the bodies by `dt` under the fluid's `wrenches` of the step (impulses over `dt`, by
    /// body); `time` is the step's start.
    fn step(&mut self, wrenches: &[Wrench], dt: f32, time: f64);

    /// The bodies' whole state, for a checkpoint.
    fn save(&self) -> Vec<u8>;

    /// Continues from a [`Self::save`] of a run of the same scene.
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String>;

    /// Every body's pose and velocities now, for the frames.
    fn poses(&self) -> Vec<BodyPose>;
}
