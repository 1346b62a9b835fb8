//! The sloshing box (assets/scenes/sloshing_box.toml; docs/waves.md, "Measuring the damping"): its first
//! mode's decay per period, measured as `hysph bench waves` measures it (crate::lab::sloshing), on a coarse
//! box.

use crate::common;
use hysph::lab::sloshing::{fit_damped_cosine, Basin};
use hysph::lab::waves_bench::{mode_record, sampled_run, WINDOW};

/// The largest decay per period the coarse box may show.
// TODO(lead): bound from the target
const BOUND: f64 = 0.15;

/// At r = 0.02 m (864 particles) for 3 s with the scene's solver (hysph) and settings, the first mode
/// loses less than `BOUND` of its amplitude per period; its figures go to stderr. Ignored while `BOUND` is
/// a placeholder: measured 0.442 per period (T = 1.392 s against linear theory's 1.362 s).
#[test]
#[ignore = "TODO(lead): BOUND is a placeholder (measured decay 0.44 per period); run with --ignored"]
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
