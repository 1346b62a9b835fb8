//! `stats.csv`: one row per time step (issue: t, Δt, density and divergence errors, iterations, max speed,
//! wall time of each phase). Errors are percentages; the average density error is the mean over fluid
//! particles of max(ρ_i/ρ_0 − 1, 0) after the pressure solve, as SPlisHSPlasH reports it.

use crate::sph::StepStats;
use std::fmt::Write;

pub const HEADER: &str =
    "step,time,dt,avg_density_error_pct,max_density_error_pct,start_density_error_pct,\
density_iterations,divergence_iterations,divergence_error_pct,max_speed,neighbour_pairs,\
ms_neighbours,ms_density_alpha,ms_divergence,ms_forces,ms_pressure,ms_step";

/// Appends one row (with a trailing newline) to `out`.
pub fn write_row(out: &mut String, s: &StepStats) {
    let total =
        s.ms_neighbours + s.ms_density_alpha + s.ms_divergence + s.ms_forces + s.ms_pressure;
    writeln!(
        out,
        "{},{:.9},{:.9},{:.6},{:.6},{:.6},{},{},{:.6},{:.6},{},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}",
        s.step,
        s.time,
        s.dt,
        100.0 * s.pressure.avg_density_error,
        100.0 * s.pressure.max_density_error,
        100.0 * s.start_density_error,
        s.pressure.iterations,
        s.divergence.iterations,
        100.0 * s.divergence.avg_density_error,
        s.max_speed,
        s.neighbours,
        s.ms_neighbours,
        s.ms_density_alpha,
        s.ms_divergence,
        s.ms_forces,
        s.ms_pressure,
        total
    )
    .expect("writing to a String");
}
