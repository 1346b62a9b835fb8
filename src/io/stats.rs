//! `stats.csv`: one row per time step (t, Δt, density and divergence errors, iterations, max speed,
//! energies); the same bytes on every run. The wall time of each phase goes to a timings table of its own
//! ([`TIMINGS_HEADER`], `OUT/<scene>/timings/sim.csv`), outside the cache, since it differs on every run.
//! Errors are percentages of max(ρ_i/ρ_0 − 1, 0) over the fluid particles (compression only, as
//! SPlisHSPlasH counts it). `avg_density_error_pct` and `max_density_error_pct` are measured on
//! the actual densities at the start of the step, i.e. what the previous step's solve left (the first row:
//! the initial state), the same quantity for every solver. `solver_avg_density_error_pct` and
//! `solver_max_density_error_pct` are the solver's own estimate its stop rule tests
//! ([`crate::sph::pressure::PressureReport::estimate`]); `divergence_error_pct` is the divergence-free
//! solve's. Energies (J) at the end of each step close the row (src/sph/diagnostics.rs); the preview plots
//! every `*energy*` column.
//!
//! `frames.csv`: one row per frame with the energies, enstrophy Σ m|∇×v|² and mean |∇×v| and |ω|, and
//! last `enstrophy_fluid`, the enstrophy of the curl over fluid–fluid pairs only (no walls' term).

use crate::sph::StepStats;
use std::fmt::Write;

pub const HEADER: &str =
    "step,time,dt,avg_density_error_pct,max_density_error_pct,solver_avg_density_error_pct,\
solver_max_density_error_pct,density_iterations,divergence_iterations,divergence_error_pct,max_speed,neighbour_pairs,\
pushed_out,pushed_out_depth,kinetic_energy,rotational_energy,potential_energy,total_energy,mean_omega";

pub const FRAMES_HEADER: &str = "frame,time,kinetic_energy,rotational_energy,potential_energy,\
total_energy,enstrophy,mean_vorticity,mean_omega,enstrophy_fluid";

/// The figures of one frame for `frames.csv`.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameFigures {
    pub frame: usize,
    pub time: f64,
    pub energy: crate::sph::diagnostics::Energies,
    /// Σ m |∇×v|², kg/s² (the curl over fluid and boundary neighbours).
    pub enstrophy: f64,
    /// Σ m |∇×v|² of the curl over fluid neighbours only, kg/s².
    pub enstrophy_fluid: f64,
    /// Mean |∇×v|, 1/s.
    pub mean_vorticity: f64,
}

/// Appends to `out` the rows of the CSV file `path` (its header skipped) whose first column is a number
/// ≤ `last`, up to the first that is not: what a resumed run keeps of an earlier run's table. A missing
/// file keeps nothing.
pub fn keep_rows(out: &mut String, path: &std::path::Path, last: u64) {
    if let Ok(old) = std::fs::read_to_string(path) {
        keep_rows_of(out, &old, last);
    }
}

/// [`keep_rows`] of a table's text.
pub fn keep_rows_of(out: &mut String, old: &str, last: u64) {
    for line in old.lines().skip(1) {
        match line.split(',').next().and_then(|v| v.parse::<u64>().ok()) {
            Some(k) if k <= last => {
                out.push_str(line);
                out.push('\n');
            }
            _ => break,
        }
    }
}

/// Appends one `frames.csv` row (with a trailing newline) to `out`.
pub fn write_frame_row(out: &mut String, f: &FrameFigures) {
    let e = &f.energy;
    writeln!(
        out,
        "{},{:.9},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
        f.frame,
        f.time,
        e.kinetic,
        e.rotational,
        e.potential,
        e.total(),
        f.enstrophy,
        f.mean_vorticity,
        e.mean_omega,
        f.enstrophy_fluid
    )
    .expect("writing to a String");
}

/// The header of a step's wall times (ms) per phase, and their sum.
pub const TIMINGS_HEADER: &str =
    "step,time,ms_neighbours,ms_density_alpha,ms_divergence,ms_forces,ms_pressure,ms_step";

/// Appends one row of the timings table (with a trailing newline) to `out`.
pub fn write_timing_row(out: &mut String, s: &StepStats) {
    let total =
        s.ms_neighbours + s.ms_density_alpha + s.ms_divergence + s.ms_forces + s.ms_pressure;
    writeln!(
        out,
        "{},{:.9},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3}",
        s.step,
        s.time,
        s.ms_neighbours,
        s.ms_density_alpha,
        s.ms_divergence,
        s.ms_forces,
        s.ms_pressure,
        total
    )
    .expect("writing to a String");
}

/// Appends one row (with a trailing newline) to `out`.
pub fn write_row(out: &mut String, s: &StepStats) {
    writeln!(
        out,
        "{},{:.9},{:.9},{:.6},{:.6},{:.6},{:.6},{},{},{:.6},{:.6},{},{},{:.3e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}",
        s.step,
        s.time,
        s.dt,
        100.0 * s.density_error.avg,
        100.0 * s.density_error.max,
        100.0 * s.pressure.estimate.avg,
        100.0 * s.pressure.estimate.max,
        s.pressure.iterations,
        s.divergence.iterations,
        100.0 * s.divergence.estimate.avg,
        s.max_speed,
        s.neighbours,
        s.pushed_out,
        s.pushed_out_depth,
        s.energy.kinetic,
        s.energy.rotational,
        s.energy.potential,
        s.energy.total(),
        s.energy.mean_omega
    )
    .expect("writing to a String");
}
