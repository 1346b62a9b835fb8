//! The time step's pressure-iteration bound (`simulation.time_step = "cfl_iterations"`, the default;
//! crate::sph::step_control): deep still water meets the density tolerance, which the CFL step alone
//! misses there, and the bound is part of the checkpointed state, so a resumed run continues bit for bit.

use crate::common;
use hysph::sph::step_control::HIGH;
use hysph::sph::StepStats;

/// A 2 m deep column at rest, r = 0.025 m (9 × 39 × 9 = 3159 particles), with SPlisHSPlasH's
/// DamBreakModel viscosity (as tests/suite/hydrostatic.rs). At the CFL step alone (5 ms, the still water's
/// `dt_max`) HYSPH hits its 100-iteration limit every step and ends at 0.018 % mean density error, above
/// η_ρ = 0.01 % (docs/validation.md).
const DEEP: &str = r#"
[simulation]
particle_radius = 0.025
viscosity = 0.01
end_time = 2.0
[container]
min = [0.0, 0.0, 0.0]
max = [0.5, 2.5, 0.5]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [0.5, 2.0, 0.5]
"#;

fn run(sets: &[&str]) -> (Vec<StepStats>, hysph::sph::Simulation) {
    let loaded = common::scene(DEEP, sets);
    let mut sim = loaded.build().unwrap();
    let end = loaded.scene.simulation.end_time;
    let mut stats = Vec::new();
    while end - sim.time > 1e-9 {
        stats.push(sim.step(end - sim.time).expect("the column stays stable"));
    }
    (stats, sim)
}

#[test]
fn deep_still_water_meets_the_density_tolerance() {
    for solver in ["hysph", "dfsph"] {
        let (stats, sim) = run(&[&format!("simulation.solver={solver}")]);
        let tol = sim.config.tolerances.density as f64;
        let last = &stats[stats.len() - 20..];
        let mean = |f: &dyn Fn(&StepStats) -> f64| last.iter().map(f).sum::<f64>() / 20.0;
        let (its, dt) = (mean(&|s| s.pressure.iterations as f64), mean(&|s| s.dt));
        eprintln!(
            "{solver}: {} steps, last 20: {its:.2} iterations, Δt {:.3} ms, worst actual avg density error {:.5} %",
            stats.len(),
            dt * 1e3,
            100.0 * last.iter().map(|s| s.density_error.avg).fold(0.0, f64::max)
        );
        common::assert_converged(solver, last, tol, sim.config.tolerances.max_iterations);
        // The bound holds the iterations near its band, at a step well below dt_max.
        assert!(its <= HIGH as f64, "{solver}: {its} iterations a step");
        assert!(
            dt < 0.5 * sim.config.dt_max as f64,
            "{solver}: Δt {dt} s is not bounded"
        );
    }
}

#[test]
fn the_iteration_bound_is_checkpointed() {
    let loaded = common::scene(DEEP, &["simulation.end_time=0.6"]);
    let mut a = loaded.build().unwrap();
    while a.time < 0.4 {
        a.step(0.6 - a.time).unwrap();
    }
    let state = a.state();
    assert!(
        state.dt_iterations.is_finite() && state.dt_iterations < a.config.dt_max,
        "the bound is active at the checkpoint ({} s)",
        state.dt_iterations
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("checkpoint.bin");
    hysph::io::checkpoint::write(&path, &state).unwrap();
    let mut b = loaded.build().unwrap();
    b.restore(hysph::io::checkpoint::read(&path).unwrap());
    for _ in 0..30 {
        let (sa, sb) = (a.step(0.6 - a.time).unwrap(), b.step(0.6 - b.time).unwrap());
        assert_eq!(sa.dt, sb.dt, "Δt differs after the restore");
    }
    assert_eq!(
        a.state(),
        b.state(),
        "the restored run does not continue bit for bit"
    );
}
