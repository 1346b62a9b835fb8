//! A closed box without gravity and random initial velocities: the pressure solvers exchange momentum only
//! in equal and opposite pairs, so total linear momentum stays what it was (the block is placed so that it
//! does not reach the walls in the time simulated).

use crate::common;
use glam::Vec3A;
use hysph::sph::Simulation;
use rand::{Rng, SeedableRng};

fn momentum(sim: &Simulation) -> [f64; 3] {
    let m = sim.particle_mass() as f64;
    let mut p = [0.0f64; 3];
    for v in &sim.fluid.v {
        for a in 0..3 {
            p[a] += m * v[a] as f64;
        }
    }
    p
}

fn check(solver: &str) {
    let loaded = common::scene(
        common::FREE_BLOCK,
        &[&format!("simulation.solver={solver}")],
    );
    let mut sim = loaded.build().unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let drift = Vec3A::new(0.2, -0.1, 0.05);
    for v in sim.fluid.v.iter_mut() {
        *v = drift
            + Vec3A::new(
                rng.gen_range(-0.3..0.3),
                rng.gen_range(-0.3..0.3),
                rng.gen_range(-0.3..0.3),
            );
    }
    let p0 = momentum(&sim);
    let norm0 = p0.iter().map(|c| c * c).sum::<f64>().sqrt();
    let mut steps = 0;
    while 0.05 - sim.time > 1e-9 {
        let st = sim.step(0.05 - sim.time).unwrap();
        assert!(
            st.pressure.iterations > 0 || solver == "wcsph",
            "{solver}: the pressure solver did work"
        );
        steps += 1;
        let p = momentum(&sim);
        let diff = (0..3).map(|a| (p[a] - p0[a]).powi(2)).sum::<f64>().sqrt();
        assert!(
            diff <= 1e-6 * norm0,
            "{solver}: step {steps}: |ΔP| / |P0| = {}",
            diff / norm0
        );
    }
    assert!(steps > 5);
    // The block stayed clear of the walls, so no boundary force acted.
    assert!(sim
        .fluid
        .x
        .iter()
        .all(|x| x.abs().max_element() < 1.0 - sim.config.support));
}

#[test]
fn hysph_conserves_linear_momentum() {
    check("hysph");
}

#[test]
fn dfsph_conserves_linear_momentum() {
    check("dfsph");
}

#[test]
fn wcsph_conserves_linear_momentum() {
    check("wcsph");
}
