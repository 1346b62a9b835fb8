//! The SPH core: kernel, neighbour search, particle state, shared neighbour sums, pressure solvers,
//! non-pressure forces, the coupling interface to moving solids and the time step. No I/O here, and no
//! dependency on the rest of the crate (docs/architecture.md).

pub mod boundary;
pub mod collision;
pub mod coupling;
pub mod diagnostics;
pub mod fields;
pub mod forces;
pub mod kernel;
pub mod neighbours;
pub mod particles;
pub mod pressure;
pub mod reduce;
pub mod simulation;
pub mod step_control;

pub use simulation::{Section, SimConfig, SimError, SimState, Simulation, StepStats};
