//! Non-pressure forces (Algorithm 1's F^non-pre / m, Algorithm 2's F^trans / m) as units behind one
//! interface, [`Force`], one file each: XSPH smoothing, explicit viscosity and the two turbulence
//! models, the relaxation zones that make and absorb waves, and the guidance towards a target sea
//! (these two sample their [`target`] on a [`lattice`]). Gravity starts every step's acceleration. The
//! [`REGISTRY`] lists the units in the order the step applies them and builds a run's units from its
//! config (docs/architecture.md).
//!
//! The step calls each phase on every unit, in registry order, before the pressure solve:
//! 1. [`Force::filter_velocity`] on the velocity the divergence-free solve left (XSPH);
//! 2. a = g, then [`Force::accelerate`] adds each unit's acceleration;
//! 3. [`Force::max_time_step`] bounds Δt besides CFL;
//! 4. [`Force::commit`] with the step's Δt, on the velocities before v += Δt a (the viscous reaction
//!    on rigid bodies, ω += Δt Dω/Dt, the guidance's and the relaxation zones' blends).
//!
//! A unit's per-particle state follows the z-order re-sort ([`Force::permute`]), goes into the unit's
//! own checkpoint section ([`Force::save`], [`Force::load`], named after its registry line) and may add
//! named properties to the frames ([`Force::frame_properties`]).

pub mod force;
pub mod guide;
pub mod lattice;
pub mod micropolar;
pub mod registry;
pub mod relaxation;
pub mod target;
pub mod viscosity;
pub mod vorticity_confinement;
pub mod xsph;

pub use force::{
    gravity, vectors_from_bytes, vectors_to_bytes, vorticity_property, Flow, Force, FrameFields,
    FrameProperty, VORTICITY,
};
pub use registry::{
    units, Build, ForceConfig, Registration, Turbulence, TurbulenceKind, Unit, REGISTRY,
};
