//! Still water in a tank (docs/validation.md, "Still water does not start still"): a 0.5 × 0.5 m pool, r = 0.01 m, the default inviscid
//! setting, started from the lattice at rest. The target — mean speed ≤ 0.2 cm/s and max ≤ 1 cm/s from
//! 0.5 s on, 0.2 m and 1 m deep, hysph and dfsph — is not met and is kept as an ignored, failing test.
//! Two properties that point at the cause pass: without gravity the lattice start is an equilibrium (it
//! does not move), and with gravity the water moves only on potential energy it gives up (its total
//! energy never rises above the start). What gives it up, as measured: the free surface, whose particles
//! miss the neighbours above them, are below ρ_0, feel no pressure (the density constraint acts on
//! compression only) and sink into the layers below; and, in deep water, the whole lattice packing
//! closer under its hydrostatic load. The inviscid water keeps part of that energy as motion
//! (docs/validation.md, "Still water does not start still").

use crate::common;
use hysph::sph::StepStats;

/// The pool: `depth` m of water in a 0.5 × 0.5 m tank 0.3 m higher than the water (0.5 m at least),
/// r = 0.01 m (24 × 9 × 24 = 5184 particles at 0.2 m), every other setting its default.
fn pool(depth: f64) -> String {
    let height = (depth + 0.3).max(0.5);
    format!(
        r#"
[simulation]
particle_radius = 0.01
[container]
min = [0.0, 0.0, 0.0]
max = [0.5, {height}, 0.5]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [0.5, {depth}, 0.5]
"#
    )
}

/// What a run of the pool shows.
struct Run {
    stats: Vec<StepStats>,
    /// Mean particle speed at the end of each step, m/s.
    mean_speed: Vec<f64>,
    /// Kinetic + potential energy at t = 0, J.
    start_energy: f64,
    /// Mean fall of the particles that started in the top lattice layer, m.
    top_layer_fall: f64,
}

/// [`run_from`] the lattice.
fn run(solver: &str, depth: f64, sets: &[&str], end: f64) -> Run {
    run_from(solver, depth, sets, end, false)
}

/// Runs the pool `depth` m deep with `solver` and the overrides `sets` to `end` s, from the lattice or,
/// `settled`, from the import stage's settled start (tests/suite/settle.rs).
fn run_from(solver: &str, depth: f64, sets: &[&str], end: f64, settled: bool) -> Run {
    let mut all = vec![format!("simulation.solver={solver}")];
    all.extend(sets.iter().map(|s| s.to_string()));
    let all: Vec<&str> = all.iter().map(|s| s.as_str()).collect();
    let ls = common::scene(&pool(depth), &all);
    let mut sim = match settled {
        true => common::settled(&ls),
        false => ls.build().unwrap(),
    };
    let start = sim.energies();
    let start_y: Vec<f32> = sim.fluid.x.iter().map(|p| p.y).collect();
    let top = start_y.iter().copied().fold(f32::MIN, f32::max);
    let (mut stats, mut mean_speed) = (Vec::new(), Vec::new());
    while end - sim.time > 1e-9 {
        stats.push(sim.step(end - sim.time).expect("the pool stays stable"));
        let v = &sim.fluid.v;
        mean_speed.push(v.iter().map(|v| v.length() as f64).sum::<f64>() / v.len() as f64);
    }
    // Particles keep their scene index in `id` through the z-order re-sorts.
    let falls: Vec<f64> = (sim.fluid.x.iter().zip(&sim.fluid.id))
        .filter(|(_, &i)| start_y[i as usize] > top - 1e-4)
        .map(|(p, &i)| (start_y[i as usize] - p.y) as f64)
        .collect();
    Run {
        stats,
        mean_speed,
        start_energy: start.kinetic + start.potential,
        top_layer_fall: falls.iter().sum::<f64>() / falls.len() as f64,
    }
}

/// Without gravity nothing pushes the lattice start (walls included) out of place: over 0.5 s no
/// particle moves faster than 0.01 cm/s, a hundredth of the still-water target. Measured: 0.001 cm/s.
#[test]
fn without_gravity_the_lattice_start_is_at_rest() {
    for solver in ["hysph", "dfsph"] {
        let r = run(solver, 0.2, &["simulation.gravity=[0.0, 0.0, 0.0]"], 0.5);
        let worst = r.stats.iter().map(|s| s.max_speed).fold(0.0, f64::max);
        eprintln!(
            "{solver}: without gravity, max speed {:.5} cm/s",
            100.0 * worst
        );
        assert!(
            worst < 1e-4,
            "{solver}: a particle moved at {worst} m/s without gravity"
        );
    }
}

/// With gravity the pool moves, but only on potential energy it gives up: kinetic + potential energy
/// stays at or below its start at every step of the first 0.5 s, for hysph and dfsph (the solvers
/// create no energy; the figures printed show where it comes from: the top layer's fall).
#[test]
fn still_water_moves_only_on_the_potential_energy_it_gives_up() {
    for solver in ["hysph", "dfsph"] {
        let r = run(solver, 0.2, &[], 0.5);
        let total = |s: &StepStats| s.energy.kinetic + s.energy.potential;
        let rise = r
            .stats
            .iter()
            .map(|s| total(s) - r.start_energy)
            .fold(f64::MIN, f64::max);
        let last = r.stats.last().unwrap();
        eprintln!(
            "{solver}: at 0.5 s kinetic {:.4} J, potential {:+.4} J, total {:+.4} J against t = 0; \
             largest total rise {rise:.2e} J; mean speed {:.3} cm/s; top layer fell {:.2} mm",
            last.energy.kinetic,
            last.energy.potential - r.start_energy,
            total(last) - r.start_energy,
            100.0 * r.mean_speed.last().unwrap(),
            1e3 * r.top_layer_fall
        );
        // 1e-6 J: the rounding of Σ m g y over 5184 f32 heights (m g y ≈ 0.08 · 9.81 · 0.2 J each).
        assert!(
            rise <= 1e-6,
            "{solver}: the still pool's total energy rose {rise} J above its start"
        );
    }
}

/// The still-water target of docs/validation.md, not met: from the settled start, from 0.5 s to 1.5 s the
/// mean speed stays ≤ 0.2 cm/s and the max ≤ 1 cm/s, in the pool 0.2 m and 1 m deep, for hysph and dfsph
/// (measured figures: docs/validation.md).
#[test]
#[ignore = "known gap: the solvers set the settled pool moving again (docs/validation.md)"]
fn a_still_pool_stays_still() {
    let mut failed = Vec::new();
    for depth in [0.2, 1.0] {
        for solver in ["hysph", "dfsph"] {
            let r = run_from(solver, depth, &[], 1.5, true);
            let after = |k: usize| r.stats[k].time >= 0.5 - 1e-9;
            let mean = (0..r.stats.len())
                .filter(|&k| after(k))
                .map(|k| r.mean_speed[k])
                .fold(0.0, f64::max);
            let max = (0..r.stats.len())
                .filter(|&k| after(k))
                .map(|k| r.stats[k].max_speed)
                .fold(0.0, f64::max);
            eprintln!(
                "{solver}, {depth} m: from 0.5 s, mean speed up to {:.3} cm/s, max {:.3} cm/s; \
                 top layer fell {:.2} mm",
                100.0 * mean,
                100.0 * max,
                1e3 * r.top_layer_fall
            );
            if mean > 0.002 || max > 0.01 {
                failed.push(format!(
                    "{solver} {depth} m: mean {mean} m/s, max {max} m/s"
                ));
            }
        }
    }
    assert!(failed.is_empty(), "still water moves: {failed:?}");
}
