//! The sloshing box (assets/scenes/sloshing_box.toml; docs/waves.md, "Measuring the damping"): its first
//! mode's decay per period, measured as `hysph bench waves` measures it (crate::lab::sloshing), on a coarse
//! box.

use crate::common;
use hysph::lab::sloshing::{fit_damped_cosine, Basin};
use hysph::lab::waves_bench::{mode_record, sampled_run, WINDOW};

/// The target at r = 0.01 m: SPlisHSPlasH's decay per period on the same box, fitted over the bench's
/// window (0.168, 0.177, 0.178 and 0.175 per period in four runs of `hysph bench waves --peer
/// splishsplash`; the lowest is the target; docs/waves.md).
const TARGET: f64 = 0.168;

/// The largest decay per period the coarse box may show: the target's decay rate γ doubled, as the box at
/// r = 0.02 m has half the spacings per wave (SPH's numerical loss grows as the resolution falls; the
/// issue's measurements give γ roughly ∝ r^0.5–1, so doubling is the lenient end; SPlisHSPlasH itself
/// loses 0.367 per period at r = 0.02): 1 − (1 − 0.168)² = 0.308.
const BOUND: f64 = 1.0 - (1.0 - TARGET) * (1.0 - TARGET);

/// The coarse box (r = 0.02 m, 864 particles, 3 s) with the scene's settings and `sets`: the fitted
/// first mode's decay per period and decay rate γ (1/s); the figures go to stderr.
fn coarse_box(sets: &[&str]) -> (f64, f64) {
    let mut all = vec![
        "simulation.particle_radius=0.02".to_string(),
        "simulation.end_time=3".to_string(),
    ];
    all.extend(sets.iter().map(|s| s.to_string()));
    let loaded = hysph::scene::load(
        &common::root().join("assets/scenes/sloshing_box.toml"),
        &all,
    )
    .expect("the sloshing box loads");
    let basin = Basin::of(&loaded.scene);
    let run = sampled_run(&loaded, &[], |_| {}).expect("the box stays stable");
    let fit = fit_damped_cosine(&mode_record(&run.samples), WINDOW, basin.linear_period())
        .expect("a damped cosine fits the mode's record");
    let decay = fit.decay_per_period();
    eprintln!(
        "sloshing box r = 0.02 m, {} {sets:?}: {} particles, {} steps, {:.1} s wall; A = {:.2} mm, \
         T = {:.4} s (linear theory {:.4} s), γ = {:.4} 1/s, decay per period {decay:.4}, fit RMS {:.3} of A",
        run.figures.solver,
        run.figures.particles,
        run.figures.steps,
        run.figures.wall_seconds,
        1e3 * fit.amplitude,
        fit.period(),
        basin.linear_period(),
        fit.gamma,
        fit.rms_relative
    );
    (decay, fit.gamma)
}

/// At r = 0.02 m with the scene's solver (hysph) and default settings, the first mode loses less than
/// `BOUND` of its amplitude per period. Measured: 0.305 per period with the default (the start projection,
/// lattice walls; T = 1.423 s against linear theory's 1.362 s). It failed with the paper's projection as
/// the default (0.456), which was then the default.
#[test]
fn the_coarse_sloshing_box_keeps_its_wave() {
    let (decay, _) = coarse_box(&[]);
    assert!(
        decay < BOUND,
        "the first mode loses {decay:.4} of its amplitude per period (bound {BOUND})"
    );
}

/// HYSPH's start projection (gradients at the step's start, docs/solvers.md "HYSPH's projection") damps
/// the coarse box's first mode at most ¾ as fast as the paper's projection (gradients at x*), at the
/// bench's CFL step. This is what the start projection is for; measured γ 0.225 against 0.416 1/s.
#[test]
fn the_start_projection_damps_the_sloshing_box_less_than_the_papers() {
    let (_, paper) = coarse_box(&[
        "simulation.hysph_projection=\"paper\"",
        "simulation.time_step=\"cfl\"",
    ]);
    let (_, start) = coarse_box(&[
        "simulation.hysph_projection=\"start\"",
        "simulation.time_step=\"cfl\"",
    ]);
    assert!(
        start <= 0.75 * paper,
        "γ = {start:.4} 1/s with the start projection against {paper:.4} with the paper's"
    );
}
