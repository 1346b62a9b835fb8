//! The 12K dam break of assets/scenes: the wave crosses the tank and hits the far wall, and no water leaks
//! through the closed container at any step: the boundary particles keep it in by themselves (the
//! non-penetration step after each step, sph::collision, never has to move a particle).

use crate::common;
use std::path::Path;

fn run(solver: &str) {
    let file = common::root().join("assets/scenes/dam_break_12k.toml");
    let sets = vec![
        format!("simulation.solver={solver}"),
        "simulation.end_time=1.2".to_string(),
    ];
    let loaded = hysph::scene::load(Path::new(&file), &sets).unwrap();
    let c = loaded.scene.container.clone();
    let mut sim = loaded.build().unwrap();
    let mut front = f32::MIN;
    while 1.2 - sim.time > 1e-9 {
        let st = sim
            .step(1.2 - sim.time)
            .unwrap_or_else(|e| panic!("{solver}: {e}"));
        assert_eq!(
            st.pushed_out, 0,
            "{solver}: at t = {} particles entered a wall and had to be moved back out",
            sim.time
        );
        for (i, x) in sim.fluid.x.iter().enumerate() {
            let inside = (0..3).all(|a| x[a] as f64 >= c.min[a] && x[a] as f64 <= c.max[a]);
            assert!(
                inside,
                "{solver}: particle {} at {x} left the tank at t = {}",
                sim.fluid.id[i], sim.time
            );
            front = front.max(x.x);
        }
    }
    assert!(
        front > 1.9,
        "{solver}: the wave reached x = {front}, not the far wall at x = 2"
    );
}

#[test]
fn hysph_dam_break_stays_in_the_tank() {
    run("hysph");
}

#[test]
fn dfsph_dam_break_stays_in_the_tank() {
    run("dfsph");
}

/// A lone drop thrown at 5 m/s, without gravity, at a plate: walls can only take energy away, so it must
/// never move faster than it was thrown, with the adaptive step and (the implicit solvers) with a fixed
/// one. Before HYSPH's warm start was limited to last step's impulse when Δt grows (docs/solvers.md), it
/// came back from the plate at 9 m/s, from the far wall at 57 m/s, and left the container at t = 0.12 s:
/// the drop stops at the plate in a 1.2 ms step, its rest lets Δt grow to 4.7 ms, and Δt² of the impact's
/// pressure threw it back. Now all three solvers bounce (hysph at 1.5 m/s).
#[test]
fn a_lone_drop_never_speeds_up() {
    let toml = r#"
[simulation]
particle_radius = 0.01
gravity = [0.0, 0.0, 0.0]
end_time = 0.4
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 1.0, 1.0]
[[fluid]]
min = [0.2, 0.48, 0.48]
max = [0.24, 0.52, 0.52]
velocity = [5.0, 0.0, 0.0]
[[obstacle]]
min = [0.5, 0.0, 0.0]
max = [0.52, 1.0, 1.0]
"#;
    let fixed: &[&str] = &["simulation.dt_min=0.0002", "simulation.dt_max=0.0002"];
    // WCSPH only with its adaptive step: at a fixed 0.2 ms its Tait spring bounces the drop almost
    // elastically, and the explicit step's error then comes back 0.6 % faster (5.03 m/s).
    let runs = [
        ("wcsph", &[][..]),
        ("dfsph", &[]),
        ("dfsph", fixed),
        ("hysph", &[]),
        ("hysph", fixed),
    ];
    for (solver, step) in runs {
        let solver_key = format!("simulation.solver={solver}");
        let mut sets = vec![solver_key.as_str()];
        sets.extend_from_slice(step);
        let mut sim = common::scene(toml, &sets).build().unwrap();
        assert_eq!(sim.fluid.len(), 1);
        while 0.4 - sim.time > 1e-9 {
            sim.step(0.4 - sim.time)
                .unwrap_or_else(|e| panic!("{solver} {step:?}: {e}"));
            let speed = sim.fluid.v[0].length();
            assert!(
                speed <= 5.0 * 1.001,
                "{solver} {step:?}: the drop moves at {speed} m/s at t = {}, faster than the 5 m/s it was thrown at",
                sim.time
            );
        }
    }
}

/// A tank whose sides are not a whole number of particle spacings (1 m at r = 0.04, 12.5 spacings): the
/// water starts at rest density, nowhere compressed against a wall, and the first steps at Δt = 5 ms stay
/// calm. With round(L/2r) − 1 particles a side the corners started 22 % compressed and the first step
/// threw a particle out of the tank.
#[test]
fn a_block_of_any_size_starts_uncompressed_and_calm() {
    let toml = r#"
[simulation]
particle_radius = 0.04
end_time = 0.1
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 3.0, 1.0]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [1.0, 2.0, 1.0]
"#;
    for solver in ["hysph", "dfsph"] {
        let mut sim = common::scene(toml, &[&format!("simulation.solver={solver}")])
            .build()
            .unwrap();
        let rho0 = sim.config.rest_density;
        let densest = sim.current_density().into_iter().fold(0.0f32, f32::max);
        assert!(
            densest <= rho0 * 1.001,
            "{solver}: starts compressed, density up to {densest}"
        );
        while 0.1 - sim.time > 1e-9 {
            let st = sim
                .step(0.1 - sim.time)
                .unwrap_or_else(|e| panic!("{solver}: {e}"));
            // Free fall for 0.1 s reaches 1 m/s; a blow-up is far faster.
            assert!(
                st.max_speed < 2.0,
                "{solver}: {} m/s at t = {}",
                st.max_speed,
                sim.time
            );
        }
    }
}
