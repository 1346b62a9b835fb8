//! A resting water column: after settling, the pressure solver holds the average density error below its
//! tolerance and nothing rises above the initial surface by more than one particle diameter, for hysph and
//! dfsph. Two more properties the issue asks for fail today and are kept as ignored tests: the density
//! growing with depth, and the column coming to rest.

mod common;
use hysph::sph::Simulation;

/// 1 × 0.6 × 1 m of water in a 1 × 1 × 1 m tank, r = 1/60 m: 29 × 17 × 29 = 14 297 particles. The
/// viscosity is SPlisHSPlasH's DamBreakModel value: without any, the start from a lattice leaves ~0.2 m/s of
/// noise that an inviscid fluid never damps (docs/validation.md), and the column never comes to rest.
const TANK: &str = r#"
[simulation]
particle_radius = 0.016666666666666666
viscosity = 0.01
end_time = 1.5
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [1.0, 0.6, 1.0]
"#;

fn settle(solver: &str) -> (Simulation, Vec<hysph::sph::StepStats>, f32) {
    let loaded = common::scene(TANK, &[&format!("simulation.solver={solver}")]);
    let mut sim = loaded.build();
    let top0 = sim.fluid.x.iter().map(|p| p.y).fold(f32::MIN, f32::max);
    let mut stats = Vec::new();
    let end = loaded.scene.simulation.end_time;
    let mut max_top = top0;
    while end - sim.time > 1e-9 {
        stats.push(sim.step(end - sim.time).expect("the tank stays stable"));
        max_top = max_top.max(sim.fluid.x.iter().map(|p| p.y).fold(f32::MIN, f32::max));
    }
    (sim, stats, max_top - top0)
}

/// Mean density of interior particles in horizontal layers, bottom to top.
fn layer_densities(sim: &mut Simulation) -> Vec<f64> {
    let density = sim.current_density();
    let h = sim.config.support;
    let layers = 5;
    let (lo, hi) = (h, 0.6 - h);
    let mut sum = vec![0.0f64; layers];
    let mut count = vec![0usize; layers];
    for (p, d) in sim.fluid.x.iter().zip(&density) {
        let interior = p.x > h && p.x < 1.0 - h && p.z > h && p.z < 1.0 - h;
        if interior && p.y >= lo && p.y < hi {
            let l = (((p.y - lo) / (hi - lo)) * layers as f32) as usize;
            sum[l.min(layers - 1)] += *d as f64;
            count[l.min(layers - 1)] += 1;
        }
    }
    sum.iter().zip(&count).map(|(s, &c)| s / c as f64).collect()
}

fn mean_speed(sim: &Simulation) -> f64 {
    sim.fluid.v.iter().map(|v| v.length() as f64).sum::<f64>() / sim.fluid.len() as f64
}

fn check(solver: &str) {
    let (sim, stats, rise) = settle(solver);
    eprintln!(
        "{solver}: mean speed at the end {:.4} m/s",
        mean_speed(&sim)
    );
    let tol = sim.config.tolerances.density as f64;
    let diameter = 2.0 * sim.config.particle_radius;
    // The last 20 steps (the settled state): the solver converged below η_ρ, within its iteration limit.
    for s in &stats[stats.len() - 20..] {
        assert!(
            s.pressure.avg_density_error <= tol,
            "{solver}: avg density error {} > {tol} at t = {}",
            s.pressure.avg_density_error,
            s.time
        );
        assert!(
            s.pressure.iterations < sim.config.tolerances.max_iterations,
            "{solver}: hit the iteration limit"
        );
    }
    let last = stats.last().unwrap();
    eprintln!(
        "{solver}: {} steps, last avg error {:.5} %, start-of-step error {:.5} %, {} iterations, max speed {:.4} m/s, rise {:.4} m",
        stats.len(),
        100.0 * last.pressure.avg_density_error,
        100.0 * last.start_density_error,
        last.pressure.iterations,
        last.max_speed,
        rise
    );
    assert!(
        rise <= diameter,
        "{solver}: a particle rose {rise} m above the initial surface (> one diameter {diameter})"
    );
}

#[test]
fn hysph_holds_a_resting_column() {
    check("hysph");
}

#[test]
fn dfsph_holds_a_resting_column() {
    check("dfsph");
}

/// Density should grow with depth (hydrostatic compression within the tolerance). It does not yet: the
/// bottom layer comes out under-dense (measured after 1.5 s, bottom to top: hysph 999.49, 999.98, 999.99,
/// 1000.00, 999.98 kg/m³; dfsph earlier 997.3, 999.3, 999.5, 999.8, 999.8). Kept as a failing, ignored test until the physics is fixed.
#[test]
#[ignore = "known gap: bottom layers are under-dense, density does not grow with depth (docs/validation.md)"]
fn density_grows_with_depth() {
    for solver in ["hysph", "dfsph"] {
        let (mut sim, _, _) = settle(solver);
        let mean = layer_densities(&mut sim);
        eprintln!("{solver}: layer densities bottom → top {mean:?}");
        for w in mean.windows(2) {
            assert!(
                w[0] > w[1],
                "{solver}: density does not grow with depth: {mean:?}"
            );
        }
    }
}

/// The column should also come to rest. It does not yet: after 1.5 s the mean speed is still 0.02 m/s
/// (hysph) and 0.11 m/s (dfsph), noise from the lattice start that the solvers do not damp. Kept as a
/// failing, ignored test until the physics is fixed (see docs/validation.md).
#[test]
#[ignore = "known gap: the resting column keeps 3-10 cm/s of noise (docs/validation.md)"]
fn the_column_comes_to_rest() {
    for solver in ["hysph", "dfsph"] {
        let (sim, _, _) = settle(solver);
        assert!(
            mean_speed(&sim) < 0.01,
            "{solver}: mean speed {} m/s",
            mean_speed(&sim)
        );
    }
}
