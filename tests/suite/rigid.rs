//! Rigid bodies coupled with the water (crate::rigid): Archimedes for a light and a heavy box, a scripted
//! paddle that makes a wave, and the simulation stage with bodies — byte-identical on 1 and 2 threads, and a
//! resumed bake identical to an uninterrupted one.

use crate::common;
use common::{hysph, run};
use hysph::sph::Simulation;
use std::fs;

const R: f64 = 0.015;
/// Half the height of the test box.
const HALF: f64 = 0.06;

/// A 0.9 × 0.8 × 0.3 m tank with 0.45 m of water and a flat 0.24 × 0.12 × 0.18 m box of `density` whose
/// bottom starts 0.05 m under the surface. (Flat, because a cube of half the water's density is not stable
/// upright: it turns an edge up, as it should — the first version of this test saw it tip by 45°.)
fn tank(density: f64) -> String {
    format!(
        r#"
name = "tank"
[simulation]
particle_radius = {R}
end_time = 4.0
fps = 20.0
[container]
min = [0.0, 0.0, 0.0]
max = [0.9, 0.8, 0.3]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [0.9, 0.45, 0.3]
[[rigid_bodies]]
name = "crate"
box = {{ min = [0.33, 0.385, 0.06], max = [0.57, 0.505, 0.24] }}
density = {density}
"#
    )
}

/// Runs `sim` to time `t`.
fn run_to(sim: &mut Simulation, t: f64) {
    while t - sim.time > 1e-9 {
        sim.step(t - sim.time).expect("the run stays finite");
    }
}

/// The free-surface height away from the body: the 99.5th percentile of particle heights more than 0.1 m
/// beside the box (0.22 m from its centre), plus r.
fn water_level(sim: &Simulation, body_x: f32) -> f64 {
    let mut y: Vec<f32> = sim
        .fluid
        .x
        .iter()
        .filter(|p| (p.x - body_x).abs() > 0.22)
        .map(|p| p.y)
        .collect();
    y.sort_by(f32::total_cmp);
    y[(0.995 * (y.len() - 1) as f64) as usize] as f64 + R
}

#[test]
fn a_box_of_half_the_water_density_floats_half_submerged() {
    let scene = common::scene(&tank(500.0), &[]);
    let mut sim = common::settled(&scene);
    run_to(&mut sim, 3.0);
    // Averaged over the last second (the box still bobs a little).
    let mut fractions = Vec::new();
    for k in 1..=20 {
        run_to(&mut sim, 3.0 + 0.05 * k as f64);
        let pose = &sim.body_poses()[0];
        let level = water_level(&sim, pose.translation[0]);
        let submerged = level - (pose.translation[1] as f64 - HALF);
        fractions.push(submerged / (2.0 * HALF));
    }
    let mean = fractions.iter().sum::<f64>() / fractions.len() as f64;
    eprintln!("submerged fraction {mean:.4} (frames {fractions:.3?})");
    assert!(
        (mean - 0.5).abs() <= 0.025,
        "submerged fraction {mean:.3} (per frame {fractions:.3?}); Archimedes says 0.5 ± 5 %"
    );
    let pose = &sim.body_poses()[0];
    let tilt = glam::Quat::from_array(pose.rotation).angle_between(glam::Quat::IDENTITY);
    assert!(tilt < 0.2, "the box tipped over by {tilt} rad");
}

#[test]
fn a_box_of_twice_the_water_density_sinks_and_rests_on_the_floor() {
    let scene = common::scene(&tank(2000.0), &["simulation.end_time=3.0"]);
    let mut sim = scene.build().unwrap();
    // The contact floor is the water's edge, r above the floor's boundary particles, and contacts keep one
    // spacing of water between the shapes (scene::bodies).
    let resting = R + 2.0 * R + HALF;
    run_to(&mut sim, 2.0);
    let first = glam::Vec3::from_array(sim.body_poses()[0].translation);
    // At rest from t = 2 s to 3 s: at the resting height all along, and it does not wander. (Its
    // instantaneous velocity jitters by a few cm/s in the contact, docs/rigid-bodies.md.)
    let mut worst = 0.0f32;
    for k in 1..=10 {
        run_to(&mut sim, 2.0 + 0.1 * k as f64);
        let p = glam::Vec3::from_array(sim.body_poses()[0].translation);
        assert!(
            (p.y as f64 - resting).abs() < 0.005,
            "t = {:.1}: box centre at y = {:.4}, resting on the floor means {resting:.4}",
            sim.time,
            p.y
        );
        worst = worst.max((p - first).length());
    }
    eprintln!("resting centre y within 5 mm of {resting:.4}; moved at most {worst:.4} m in the last second");
    assert!(
        worst < 0.005,
        "the box wandered {worst} m in its last second: not at rest"
    );
}

#[test]
fn a_scripted_paddle_raises_a_wave_in_front_of_it() {
    let toml = format!(
        r#"
[simulation]
particle_radius = {R}
end_time = 0.8
[container]
min = [0.0, 0.0, 0.0]
max = [1.2, 0.6, 0.15]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [1.2, 0.24, 0.15]
[[rigid_bodies]]
name = "paddle"
box = {{ min = [0.06, 0.015, 0.0], max = [0.12, 0.45, 0.15] }}
kinematic = true
velocity = [0.5, 0.0, 0.0]
end = 0.6
"#
    );
    let scene = common::scene(&toml, &[]);
    let mut sim = scene.build().unwrap();
    let level_in = |sim: &Simulation, lo: f32, hi: f32| {
        sim.fluid
            .x
            .iter()
            .filter(|p| p.x > lo && p.x < hi)
            .map(|p| p.y)
            .fold(f32::MIN, f32::max)
    };
    let before = level_in(&sim, 0.45, 0.6);
    // The water's pressure holds it off the paddle up to grazing contacts (as
    // moving_bodies_keep_the_water_out_up_to_grazing_contacts).
    while 0.6 - sim.time > 1e-9 {
        let st = sim.step(0.6 - sim.time).expect("the run stays finite");
        assert!(
            st.pushed_out_depth <= 0.25 * R,
            "at t = {:.4} s a particle was {:.3} r inside the paddle",
            sim.time,
            st.pushed_out_depth / R
        );
    }
    let paddle = sim.body_poses()[0].translation[0];
    assert!(
        (paddle - (0.09 + 0.3)).abs() < 1e-3,
        "the paddle moved to x = {paddle}, its script says 0.39"
    );
    let front = level_in(&sim, paddle + 0.05, paddle + 0.25);
    assert!(
        front > before + 0.03,
        "water in front of the paddle at {front:.3} m, {before:.3} m before it moved: no wave"
    );
}

/// A kinematic paddle pushing water at 1 m/s (0.4 m in 0.4 s) and a box of twice the water's density
/// dropped from 0.2 m above the surface into a tank: the two moving-body scenes of docs/rigid-bodies.md.
fn moving_body_scene(which: &str) -> String {
    let (tank, fluid_top, body) = match which {
        "paddle" => (
            "max = [1.2, 0.6, 0.15]",
            0.24,
            "name = \"paddle\"\nbox = { min = [0.06, 0.015, 0.0], max = [0.12, 0.45, 0.15] }\n\
             kinematic = true\nvelocity = [1.0, 0.0, 0.0]\nend = 0.4",
        ),
        _ => (
            "max = [0.9, 0.8, 0.3]",
            0.3,
            "name = \"crate\"\nbox = { min = [0.33, 0.5, 0.06], max = [0.57, 0.62, 0.24] }\n\
             density = 2000.0",
        ),
    };
    let x_max = if which == "paddle" { 1.2 } else { 0.9 };
    let z_max = if which == "paddle" { 0.15 } else { 0.3 };
    format!(
        "[simulation]\nparticle_radius = {R}\nend_time = 1.0\n[container]\nmin = [0.0, 0.0, 0.0]\n{tank}\n\
         [[fluid]]\nmin = [0.0, 0.0, 0.0]\nmax = [{x_max}, {fluid_top}, {z_max}]\n[[rigid_bodies]]\n{body}\n"
    )
}

/// The water's own pressure keeps it out of moving bodies up to grazing contacts: on every step the
/// non-penetration step (sph::collision) moves no particle further than a quarter radius. It does act:
/// under-dense water (the wake behind the paddle, the surface the box lands on) has no pressure to stop it
/// while it is below ρ_0, and then enters a few hundredths of r (docs/validation.md gives the counts;
/// `pushed_out == 0`, the non-penetration target, holds for neither solver).
#[test]
fn moving_bodies_keep_the_water_out_up_to_grazing_contacts() {
    for which in ["paddle", "drop"] {
        for solver in ["hysph", "dfsph"] {
            let end = if which == "paddle" { 0.5 } else { 1.0 };
            let mut sim = common::scene(
                &moving_body_scene(which),
                &[&format!("simulation.solver={solver}")],
            )
            .build()
            .unwrap();
            let (mut moved, mut steps_with, mut deepest, mut steps) = (0, 0, 0.0f64, 0);
            while end - sim.time > 1e-9 {
                let st = sim.step(end - sim.time).unwrap();
                steps += 1;
                moved += st.pushed_out;
                steps_with += (st.pushed_out > 0) as usize;
                deepest = deepest.max(st.pushed_out_depth);
                assert!(
                    st.pushed_out_depth <= 0.25 * R,
                    "{which}, {solver}: at t = {:.4} s a particle was {:.4} r inside a body",
                    sim.time,
                    st.pushed_out_depth / R
                );
            }
            eprintln!(
                "{which}, {solver}: {moved} particle moves in {steps_with} of {steps} steps, deepest {:.3} r",
                deepest / R
            );
        }
    }
}

/// A drop at rest, without gravity, in the path of a plate scripted to move at 3 m/s. A box body's
/// particles lie r inside its box, and the pressure stops a lone drop only about r/2 from them, so without
/// the non-penetration step (sph::collision) the drop would ride inside the plate's box.
fn swept_drop(solver: &str) {
    let toml = r#"
[simulation]
particle_radius = 0.01
gravity = [0.0, 0.0, 0.0]
end_time = 0.15
[container]
min = [0.0, 0.0, 0.0]
max = [1.2, 1.0, 1.0]
[[fluid]]
min = [0.58, 0.48, 0.48]
max = [0.62, 0.52, 0.52]
[[rigid_bodies]]
name = "plate"
box = { min = [0.27, 0.3, 0.3], max = [0.33, 0.7, 0.7] }
kinematic = true
velocity = [3.0, 0.0, 0.0]
end = 0.15
"#;
    let mut sim = common::scene(toml, &[&format!("simulation.solver={solver}")])
        .build()
        .unwrap();
    assert_eq!(sim.fluid.len(), 1);
    let mut pushed = 0;
    while 0.15 - sim.time > 1e-9 {
        let st = sim.step(0.15 - sim.time).unwrap();
        pushed += st.pushed_out;
        let (x, plate) = (sim.fluid.x[0].x, sim.body_poses()[0].translation[0]);
        assert!(
            x - plate >= 0.03,
            "{solver}: at t = {} the drop is {} m in front of the plate's centre, inside its box (half \
             thickness 0.03 m)",
            sim.time,
            x - plate
        );
    }
    assert!(pushed > 0, "{solver}: the plate never reached the drop");
    let vx = sim.fluid.v[0].x;
    assert!(
        vx >= 3.0 - 1e-4,
        "{solver}: the drop moves at {vx} m/s, slower than the plate pushing it"
    );
}

#[test]
fn a_moving_plate_pushes_a_drop_ahead_without_it_entering() {
    for solver in ["hysph", "dfsph"] {
        swept_drop(solver);
    }
}

#[test]
fn bakes_with_bodies_are_deterministic_and_resume_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("tank.toml");
    fs::write(&scene, tank(500.0)).unwrap();
    let sets = ["simulation.end_time=0.6", "simulation.checkpoint_every=4"];
    let dir = crate::common::assert_bodies_bake_deterministic_and_resumable(&scene, "tank", &sets);
    let poses: serde_json::Value =
        serde_json::from_slice(&fs::read(dir.join("bodies_0013.json")).unwrap()).unwrap();
    assert_eq!(poses["bodies"][0]["name"], "crate");
    assert!((poses["time"].as_f64().unwrap() - 0.6).abs() < 1e-9);
}

/// A spar buoy from the generated OBJ (a closed mesh body, Poisson-disk samples) dropped into a small tank
/// floats: after 1.5 s it rests near the surface, stays upright, and no water particle is inside it. Its
/// ballast sits 3 cm above the foot: at 6 cm the buoy, floating high on its particle shell, leaned over
/// slowly with every solver (docs/rigid-bodies.md).
#[test]
fn a_mesh_body_floats_upright_and_keeps_the_water_out() {
    let toml = format!(
        r#"
[simulation]
particle_radius = 0.02
end_time = 1.5
[container]
min = [-0.4, 0.0, -0.4]
max = [0.4, 1.0, 0.4]
[[fluid]]
min = [-0.4, 0.0, -0.4]
max = [0.4, 0.48, 0.4]
[[rigid_bodies]]
name = "buoy"
mesh = "{}"
scale = 0.5
translate = [0.0, 0.3, 0.0]
density = 400.0
centre_of_mass = [0.0, 0.03, 0.0]
"#,
        common::root().join("assets/meshes/spar_buoy.obj").display()
    );
    let scene = common::scene(&toml, &[]);
    let mut sim = scene.build().unwrap();
    let local = hysph::scene::bodies::body_mesh(&scene, 0).unwrap();
    let mut moved = 0;
    for t in [0.5, 1.0, 1.5] {
        while t - sim.time > 1e-9 {
            moved += sim
                .step(t - sim.time)
                .expect("the run stays finite")
                .pushed_out;
        }
        let pose = &sim.body_poses()[0];
        let rotation = glam::Quat::from_array(pose.rotation);
        let translation = glam::Vec3::from_array(pose.translation);
        let posed = hysph::geometry::Mesh::new(
            local
                .vertices
                .iter()
                .map(|v| glam::Vec3A::from(rotation * glam::Vec3::from(*v) + translation))
                .collect(),
            local.triangles.clone(),
        );
        let solid = hysph::scene::sampling::Solid::new(&posed);
        let inside = sim
            .fluid
            .x
            .iter()
            .filter(|p| solid.contains(glam::Vec3::from(**p)))
            .count();
        assert_eq!(
            inside, 0,
            "t = {t}: {inside} water particles inside the buoy"
        );
        let tilt = rotation.angle_between(glam::Quat::IDENTITY);
        let up = rotation * glam::Vec3::Y;
        assert!(
            up.y > 0.9,
            "t = {t}: the buoy leans by {tilt} rad (axis {up})"
        );
    }
    // The buoy's particle shell kept the water out by itself: the non-penetration step never acted.
    assert_eq!(
        moved, 0,
        "the non-penetration step moved {moved} particles out of the buoy"
    );
    // Density 400 of a buoy 0.6 m tall: it floats, its foot neither on the floor nor out of the water.
    let y = sim.body_poses()[0].translation[1];
    assert!(
        (0.1..0.45).contains(&y),
        "the buoy's foot is at y = {y}: it should float with the foot under the surface (0.48 m)"
    );
}

/// Bad bodies are refused by `hysph check` with the scene file, the key and what is allowed.
#[test]
fn bad_bodies_give_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    fs::write(
        tmp.path().join("open.obj"),
        "v 0 0 0\nv 0.2 0 0\nv 0 0.2 0\nf 1 2 3\n",
    )
    .unwrap();
    let base = "[simulation]\nparticle_radius = 0.02\n[container]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 1.0, 1.0]\n[[fluid]]\nmin = [0.0, 0.0, 0.0]\nmax = [1.0, 0.3, 1.0]\n[[rigid_bodies]]\n";
    let cases = [
        ("mesh = \"open.obj\"\ntranslate = [0.5, 0.5, 0.5]\ndensity = 500.0\n", "rigid_bodies[0].mesh", "must be closed to be a rigid body"),
        ("mesh = \"missing.obj\"\ndensity = 500.0\n", "rigid_bodies[0].mesh", "missing.obj"),
        ("box = { min = [0.4, 0.4, 0.4], max = [0.6, 0.6, 0.6] }\n", "rigid_bodies[0].density", "exactly one of density"),
        ("box = { min = [0.4, 0.4, 0.4], max = [0.6, 0.6, 0.6] }\nmesh = \"open.obj\"\ndensity = 1.0\n", "rigid_bodies[0].box", "exactly one of box"),
        ("box = { min = [0.4, 0.4, 0.4], max = [1.6, 0.6, 0.6] }\ndensity = 500.0\n", "rigid_bodies[0].box", "inside the container"),
        ("box = { min = [0.4, 0.4, 0.4], max = [0.6, 0.6, 0.6] }\nkinematic = true\ndensity = 500.0\n", "rigid_bodies[0].density", "a kinematic body takes no density"),
        ("box = { min = [0.4, 0.4, 0.4], max = [0.6, 0.6, 0.6] }\ndensity = -5.0\n", "rigid_bodies[0].density", "positive"),
    ];
    for (body, key, message) in cases {
        let scene = tmp.path().join("scene.toml");
        fs::write(&scene, format!("{base}{body}")).unwrap();
        let o = run(hysph().arg("check").arg(&scene));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{body}: accepted");
        assert!(
            err.contains(&scene.display().to_string())
                && err.contains(key)
                && err.contains(message),
            "{body}: the error\n{err}\nshould name the scene, {key} and say `{message}`"
        );
    }
}

/// Newton's third law through the coupling: a box shot through a free, weightless, viscous blob of water
/// (touching no wall) hands its momentum to the water — pressure and viscous friction alike — and the
/// total of body and water stays what the body started with.
#[test]
fn body_and_water_exchange_momentum_exactly() {
    let toml = r#"
[simulation]
particle_radius = 0.02
end_time = 0.25
gravity = [0.0, 0.0, 0.0]
viscosity = 0.01
[container]
min = [0.0, 0.0, 0.0]
max = [2.0, 2.0, 2.0]
[[fluid]]
min = [0.6, 0.6, 0.6]
max = [1.4, 1.4, 1.4]
[[rigid_bodies]]
name = "shot"
box = { min = [0.8, 0.9, 0.9], max = [1.0, 1.1, 1.1] }
density = 1000.0
velocity = [0.5, 0.0, 0.0]
"#;
    let scene = common::scene(toml, &[]);
    let mut sim = scene.build().unwrap();
    let body_mass = 1000.0 * 0.2f64.powi(3);
    let momentum = |sim: &Simulation| {
        let m = sim.particle_mass() as f64;
        let water: glam::DVec3 = sim.fluid.v.iter().map(|v| v.as_dvec3() * m).sum();
        let body = glam::Vec3::from_array(sim.body_poses()[0].velocity).as_dvec3() * body_mass;
        (water, body)
    };
    let start = momentum(&sim).1;
    run_to(&mut sim, 0.25);
    let (water, body) = momentum(&sim);
    assert!(
        body.x < 0.8 * start.x,
        "the body kept {:.3} of its momentum: the water did not slow it",
        body.x / start.x
    );
    let error = (water + body - start).length() / start.length();
    assert!(
        error < 1e-3,
        "momentum of body + water changed by {error:.2e} of the start (water {water}, body {body}, start {start})"
    );
    eprintln!(
        "body kept {:.3} of its momentum; body + water conserved to {error:.1e}",
        body.x / start.x
    );
}
