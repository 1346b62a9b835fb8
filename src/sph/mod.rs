//! The SPH core: kernel, neighbour search, particle state, shared neighbour sums, pressure solvers,
//! non-pressure forces and the time step. No I/O here (DESIGN.md).

pub mod boundary;
pub mod collision;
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

pub use simulation::{SimConfig, SimError, SimState, Simulation, StepStats};
