//! The 12K dam break of assets/scenes: the wave crosses the tank and hits the far wall, and no water leaks
//! through the closed container at any step: the boundary particles keep it in by themselves (the
//! non-penetration step after each step, sph::collision, never has to move a particle).

mod common;
use std::path::Path;

fn run(solver: &str) {
    let file = common::root().join("assets/scenes/dam_break_12k.toml");
    let sets = vec![
        format!("simulation.solver={solver}"),
        "simulation.end_time=1.2".to_string(),
    ];
    let loaded = hysph::scene::load(Path::new(&file), &sets).unwrap();
    let c = loaded.scene.container.clone();
    let mut sim = loaded.build();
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
