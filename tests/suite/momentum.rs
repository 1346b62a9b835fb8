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

/// Mean change of a particle's velocity over the run below which the pressure did no work, m/s: none
/// would leave 0 (no gravity, no viscosity, no walls reached); measured 0.18 (hysph, dfsph) and 0.21
/// (wcsph) out of a random start of about 0.26.
const MIN_VELOCITY_CHANGE: f64 = 0.05;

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
    let v0 = sim.fluid.v.clone();
    let p0 = momentum(&sim);
    let norm0 = p0.iter().map(|c| c * c).sum::<f64>().sqrt();
    let mut steps = 0;
    while 0.05 - sim.time > 1e-9 {
        sim.step(0.05 - sim.time).unwrap();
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
    // The pressure did work: random velocities compress and stretch the block, and the solvers turn
    // them (a solver that did nothing would conserve momentum trivially). Mean |v_i − v_i(0)| by particle.
    let v = sim.fluid.in_scene_order(&sim.fluid.v);
    let changed = v
        .iter()
        .zip(&v0)
        .map(|(a, b)| (*a - *b).length() as f64)
        .sum::<f64>()
        / v.len() as f64;
    assert!(
        changed > MIN_VELOCITY_CHANGE,
        "{solver}: the pressure changed the velocities by {changed} m/s only"
    );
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
