//! The sloshing box (assets/scenes/sloshing_box.toml; docs/waves.md, "Measuring the damping"): its first
//! mode's decay per period, measured as `hysph bench waves` measures it (crate::lab::sloshing), on a coarse
//! box.

use crate::common;
use hysph::lab::sloshing::{fit_damped_cosine, Basin};
use hysph::lab::waves_bench::{mode_record, sampled_run, WINDOW};

/// The target at r = 0.01 m: SPlisHSPlasH's decay per period on the same box (docs/waves.md).
const TARGET: f64 = 0.091;

/// The largest decay per period the coarse box may show: the target's decay rate γ doubled, as the box at
/// r = 0.02 m has half the spacings per wave (SPH's numerical loss grows as the resolution falls; the
/// issue's measurements give γ roughly ∝ r^0.5–1, so doubling is the lenient end):
/// 1 − (1 − 0.091)² = 0.174.
const BOUND: f64 = 1.0 - (1.0 - TARGET) * (1.0 - TARGET);

/// At r = 0.02 m (864 particles) for 3 s with the scene's solver (hysph) and settings, the first mode
/// loses less than `BOUND` of its amplitude per period; its figures go to stderr. Fails today, so it is
/// ignored: measured 0.442 per period with the lattice walls (T = 1.392 s against linear theory's
/// 1.362 s); HYSPH's damping is not fixed yet (docs/waves.md, "Measuring the damping").
#[test]
#[ignore = "fails: hysph loses 0.44 per period on the coarse box (bound 0.174); run with --ignored"]
fn the_coarse_sloshing_box_keeps_its_wave() {
    let sets = [
        "simulation.particle_radius=0.02".to_string(),
        "simulation.end_time=3".to_string(),
    ];
    let loaded = hysph::scene::load(
        &common::root().join("assets/scenes/sloshing_box.toml"),
        &sets,
    )
    .expect("the sloshing box loads");
    let basin = Basin::of(&loaded.scene);
    let run = sampled_run(&loaded, &[], |_| {}).expect("the box stays stable");
    let fit = fit_damped_cosine(&mode_record(&run.samples), WINDOW, basin.linear_period())
        .expect("a damped cosine fits the mode's record");
    let decay = fit.decay_per_period();
    eprintln!(
        "sloshing box r = 0.02 m, {}: {} particles, {} steps, {:.1} s wall; A = {:.2} mm, T = {:.4} s \
         (linear theory {:.4} s), γ = {:.4} 1/s, decay per period {decay:.4}, fit RMS {:.3} of A",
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
    assert!(
        decay < BOUND,
        "the first mode loses {decay:.4} of its amplitude per period (bound {BOUND})"
    );
}
