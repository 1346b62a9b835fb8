//! Guidance (crate::sph::forces::guide; docs/waves.md, "Guidance"): the water near the solids is free on
//! every step, the weight reaches the frames, bakes are deterministic and resumable, and bad `[guide]`
//! keys are errors naming the key.

use crate::common;
use glam::Vec3A;

/// A 1.6 × 0.5 × 0.3 m tank at r = 0.02 m, water 0.24 m deep moving at 0.2 m/s along +x, a dome of radius
/// 0.12 m and a box body pushed along −x at 0.25 m/s; `guide` is appended (TOML).
pub fn tank(guide: &str) -> String {
    format!(
        r#"
[simulation]
particle_radius = 0.02
end_time = 0.6
fps = 20.0
[container]
min = [0.0, 0.0, 0.0]
max = [1.6, 0.5, 0.3]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [1.6, 0.24, 0.3]
velocity = [0.2, 0.0, 0.0]
[[hemisphere]]
center = [0.35, 0.0, 0.15]
radius = 0.12
[[rigid_bodies]]
name = "float"
box = {{ min = [1.2, 0.16, 0.1], max = [1.3, 0.32, 0.2] }}
kinematic = true
velocity = [-0.25, 0.0, 0.0]
{guide}
"#
    )
}

pub const GUIDE: &str = r#"
[guide]
target = { type = "still" }
level = 0.24
tau = 0.1
free_distance = 0.06
blend_distance = 0.08
"#;

/// The distance from `p` to the box of half extents `half` centred at `c`.
fn box_distance(p: Vec3A, c: Vec3A, half: Vec3A) -> f32 {
    ((p - c).abs() - half).max(Vec3A::ZERO).length()
}

/// Every step, each fluid particle within `free_distance` of the dome or of the moving box (at its pose
/// when the step starts) has w = 0, and the water far from both is guided fully: the weight sees the body
/// where it is, not where it started.
#[test]
fn the_water_near_the_solids_is_free_on_every_step() {
    let ls = common::scene(&tank(GUIDE), &[]);
    let mut sim = ls.build().unwrap();
    let (dome, radius) = (Vec3A::new(0.35, 0.0, 0.15), 0.12f32);
    let half = Vec3A::new(0.05, 0.08, 0.05);
    let (mut free, mut guided, mut steps) = (0usize, 0usize, 0);
    let mut body_moved = 0.0f32;
    let start = sim.body_poses()[0].translation[0];
    while 0.4 - sim.time > 1e-9 {
        let x = sim.fluid.in_scene_order(&sim.fluid.x);
        let pose = sim.body_poses()[0].translation;
        let centre = Vec3A::from(pose);
        body_moved = start - pose[0];
        sim.step(0.4 - sim.time).expect("the tank stays stable");
        steps += 1;
        let curl = vec![Vec3A::ZERO; x.len()];
        let props = sim.frame_properties(&curl);
        let w = &props
            .iter()
            .find(|p| p.name == "guide_weight")
            .expect("the frames carry guide_weight")
            .values;
        for (p, &w) in x.iter().zip(w) {
            let d_dome = ((*p - dome).length() - radius).max(0.0);
            let d_box = box_distance(*p, centre, half);
            if d_dome.min(d_box) < 0.06 {
                assert_eq!(
                    w, 0.0,
                    "step {steps}: w = {w} at {p}, within 0.06 m of a solid"
                );
                free += 1;
            }
            if d_dome.min(d_box) > 0.06 + 0.08 + 0.15 {
                assert!(
                    w > 0.999,
                    "step {steps}: w = {w} at {p}, far from the solids"
                );
                guided += 1;
            }
        }
    }
    assert!(body_moved > 0.09, "the body moved {body_moved} m");
    assert!(
        free > 100 * steps && guided > 100 * steps,
        "{free} free and {guided} guided samples"
    );
}

/// Guidance towards still water everywhere (`solids = []`) takes the motion out at the rate 1/τ: 0.3 s
/// after the unsettled start (τ = 0.1 s), the water's Σ|v|² is a small part of the unguided run's at
/// the same time (both start with the same current and collapse from the same lattice).
#[test]
fn guided_water_relaxes_towards_its_target() {
    let kinetic_after = |guide: &str| {
        let mut sim = common::scene(&tank(guide), &[]).build().unwrap();
        while 0.3 - sim.time > 1e-9 {
            sim.step(0.3 - sim.time).unwrap();
        }
        sim.fluid
            .v
            .iter()
            .map(|v| v.length_squared() as f64)
            .sum::<f64>()
    };
    let free = kinetic_after("");
    let guided = kinetic_after(&GUIDE.replace("tau = 0.1", "tau = 0.1\nsolids = []"));
    assert!(
        guided < 0.15 * free,
        "Σ|v|² guided {guided:.3} against {free:.3} unguided"
    );
}

/// The guided tank bakes to the same bytes on 1 and 2 threads, and resumes from a checkpoint to them;
/// its frames carry `guide_weight` in [0, 1] as a vertex property an outside reader sees.
#[test]
fn guided_bakes_are_deterministic_resumable_and_carry_the_weight() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::write_scene(tmp.path(), &tank(GUIDE));
    let sim = common::assert_bodies_bake_deterministic_and_resumable(
        &scene,
        "scene",
        &["simulation.checkpoint_every=4"],
    );
    let frame = common::read_ply_outside(&sim.join("frame_0010.ply"));
    let column = (frame["properties"].as_array().unwrap().iter())
        .position(|p| p[0] == "guide_weight")
        .expect("frame_0010.ply has guide_weight");
    let w: Vec<f64> = (frame["rows"].as_array().unwrap().iter())
        .map(|row| row[column].as_f64().unwrap())
        .collect();
    assert!(w.iter().all(|&w| (0.0..=1.0).contains(&w)));
    assert!(w.contains(&0.0) && w.iter().any(|&w| w > 0.999));
}

/// `hysph sim` on `text` fails before writing anything, with a message holding every `needle`.
fn rejects(text: &str, needles: &[&str]) {
    common::assert_rejected("sim", Some(text), &[], needles);
}

#[test]
fn bad_guides_name_their_key_and_write_nothing() {
    let with = |from: &str, to: &str| {
        let t = tank(GUIDE);
        assert!(t.contains(from), "{from} is in the guide");
        t.replace(from, to)
    };
    rejects(&with("tau = 0.1", "tau = 0.0"), &["guide.tau", "> 0"]);
    rejects(&with("tau = 0.1", "tau = -2.0"), &["guide.tau", "> 0"]);
    rejects(
        &with("free_distance = 0.06", "free_distance = 1.7"),
        &["guide.free_distance", "longest side, 1.6 m"],
    );
    rejects(
        &with("target = { type = \"still\" }\n", ""),
        &["guide.target", "needs a target"],
    );
    rejects(
        &with(
            "target = { type = \"still\" }",
            "target = { type = \"ocean\" }",
        ),
        &["guide.target.type", "[ocean]"],
    );
    rejects(
        &with("level = 0.24\n", ""),
        &["guide.level", "still water level"],
    );
    rejects(
        &with("blend_distance = 0.08", "blend_distance = 0.0"),
        &["guide.blend_distance", "> 0"],
    );
    rejects(
        &with("tau = 0.1", "tau = 0.1\nfree_depth = 0.3"),
        &["guide.free_depth", "less than the water's, 0.24 m"],
    );
    rejects(
        &with(
            "tau = 0.1",
            "tau = 0.1\nsolids = [\"hemisphere[0]\", \"lighthouse\"]",
        ),
        &[
            "guide.solids[1]",
            "\"lighthouse\" names no solid",
            "hemisphere[0], rigid_bodies[0]",
        ],
    );
    rejects(
        &with("tau = 0.1", "tau = 0.1\nfree_radius = 0.1"),
        &["free_radius"],
    );
}

/// `solids` picks what is free: with only the body named, the dome's water is guided.
#[test]
fn solids_name_what_the_water_is_free_near() {
    let only_body = tank(&GUIDE.replace("tau = 0.1", "tau = 0.1\nsolids = [\"float\"]"));
    let mut sim = common::scene(&only_body, &[]).build().unwrap();
    let x = sim.fluid.in_scene_order(&sim.fluid.x);
    sim.step(1.0).unwrap();
    let props = sim.frame_properties(&vec![Vec3A::ZERO; x.len()]);
    let w = &props
        .iter()
        .find(|p| p.name == "guide_weight")
        .unwrap()
        .values;
    let dome = Vec3A::new(0.35, 0.0, 0.15);
    let near_dome: Vec<f32> = (x.iter().zip(w))
        .filter(|(p, _)| ((**p - dome).length() - 0.12) < 0.05 && p.x < 0.6)
        .map(|(_, &w)| w)
        .collect();
    assert!(!near_dome.is_empty());
    assert!(
        near_dome.iter().all(|&w| w > 0.999),
        "the dome is not a guided solid, yet w = {:?}",
        near_dome.iter().cloned().fold(1.0f32, f32::min)
    );
}

/// `[preview] color_by = "guide_weight"` colours the pictures by the weight instead of the speed; a
/// property the frames do not carry, or one without a range, is an error naming the key.
#[test]
fn the_preview_colours_by_the_guide_weight() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::write_scene(tmp.path(), &tank(GUIDE));
    let out = tmp.path().join("out");
    let short = "simulation.end_time=0.1";
    common::run_stage("preview", &scene, &out, "2", &[short]);
    let by_speed = std::fs::read(out.join("scene/preview/frame_0003.png")).unwrap();
    let weighted = tmp.path().join("weighted");
    common::run_stage(
        "preview",
        &scene,
        &weighted,
        "2",
        &[short, "preview.color_by=\"guide_weight\""],
    );
    let by_weight = std::fs::read(weighted.join("scene/preview/frame_0003.png")).unwrap();
    assert_ne!(by_speed, by_weight, "the weight's picture is the speed's");
    // Far from the solids w = 1, the top of the colour map (near white in "ocean"); the water moves at
    // a tenth of the speed bar's top, so the speed picture has none of it. The colour bar (the right
    // fifth) is left out of the count.
    let whitish = |png: &str| {
        let (info, rgb) = common::read_png_outside(&tmp.path().join(png));
        let w = info["width"].as_u64().unwrap() as usize;
        (rgb.chunks(3).enumerate())
            .filter(|(i, p)| i % w < 4 * w / 5 && p.iter().all(|&c| c > 200))
            .count()
    };
    let (speed_white, weight_white) = (
        whitish("out/scene/preview/frame_0003.png"),
        whitish("weighted/scene/preview/frame_0003.png"),
    );
    assert!(
        weight_white > 100 && speed_white < weight_white / 10,
        "{weight_white} near-white pixels by weight, {speed_white} by speed"
    );
    common::assert_rejected(
        "preview",
        Some(&tank(GUIDE)),
        &["preview.color_by=\"omega_x\""],
        &[
            "preview.color_by",
            "\"omega_x\" is not a property",
            "\"guide_weight\"",
        ],
    );
    common::assert_rejected(
        "preview",
        Some(&tank(GUIDE)),
        &["preview.color_by=\"density\""],
        &["preview.range", "needs the values"],
    );
}

/// `hysph waves --follow X,Z --runup` on a guided tank with a dome: a line per point with the RMS
/// difference and both RMS elevations (the ocean's is the ramped linear sea at the frame times), and the
/// run-up on the dome; a point that is not X,Z is an error naming it.
#[test]
fn waves_follow_and_runup_report_the_guided_tank() {
    let text = r#"
name = "gt"
[simulation]
particle_radius = 0.02
end_time = 0.5
fps = 30.0
[container]
min = [0.0, 0.0, 0.0]
max = [1.0, 0.6, 0.3]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [1.0, 0.3, 0.3]
[[hemisphere]]
center = [0.6, 0.0, 0.15]
radius = 0.15
[guide]
target = { type = "ocean" }
tau = 0.05
free_distance = 0.04
start = 0.1
ramp = 0.1
[ocean]
hs = 0.05
tp = 1.0
tile_size = 2.0
resolution = 32
extent = 4.0
level = 0.3
"#;
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::write_scene(tmp.path(), text);
    let out = tmp.path().join("out");
    common::run_stage("sim", &scene, &out, "2", &[]);
    let dir = out.join("gt");
    let o = common::run(
        common::hysph()
            .arg("waves")
            .arg(&dir)
            .args(["--follow", "0.2,0.15", "--runup", "--from", "0.2"]),
    );
    let said = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{said}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let line = said
        .lines()
        .find(|l| l.starts_with("follow (0.2, 0.15)"))
        .unwrap_or_else(|| panic!("no follow line: {said}"));
    let number_after = |key: &str| -> f64 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
        rest.trim_start()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    // The ocean's RMS elevation at the point, from the library's sea at the frames' times from 0.2 s.
    let ls = hysph::scene::load(&scene, &[]).unwrap();
    let kin = hysph::scene::ocean::kinematics(ls.scene.ocean.as_ref().unwrap());
    let times: Vec<f64> = (0..16)
        .map(|f| f as f64 / 30.0)
        .filter(|&t| t >= 0.2)
        .collect();
    let sea = (times.iter())
        .map(|&t| {
            let s = hysph::scene::waves::ramp_factor(t, 0.1, 0.1);
            (s * kin.elevation(0.2, 0.15, t)).powi(2)
        })
        .sum::<f64>()
        / times.len() as f64;
    let printed = number_after("RMS η_ocean");
    assert!(
        (printed - sea.sqrt()).abs() < 1e-4,
        "RMS η_ocean {printed} against {}",
        sea.sqrt()
    );
    assert!(number_after("RMS η_SPH").is_finite() && number_after("=").is_finite());
    assert!(
        said.contains(&format!("follow (0.2, 0.15): {} samples", times.len())),
        "{said}"
    );
    let runup = said
        .lines()
        .find(|l| l.starts_with("run-up:"))
        .expect("a run-up line");
    assert!(runup.contains("of 1 solids"), "{runup}");
    // --to ends the window: the frames from 0.2 to 0.3 s.
    let window = common::run(
        common::hysph()
            .arg("waves")
            .arg(&dir)
            .args(["--follow", "0.2,0.15", "--to", "0.3"]),
    );
    let within = times.iter().filter(|&&t| t <= 0.3).count();
    let window = String::from_utf8_lossy(&window.stdout).into_owned();
    assert!(
        within < times.len() && window.contains(&format!("follow (0.2, 0.15): {within} samples")),
        "{window}"
    );
    let bad = common::run(
        common::hysph()
            .arg("waves")
            .arg(&dir)
            .args(["--follow", "0.2"]),
    );
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("\"0.2\" is not X,Z"));
}

/// A guide that leaves no water free near the scene's solids is warned about (naming the key), and one
/// with a free distance, or with no solids named, is not.
#[test]
fn a_guide_without_a_free_distance_is_warned_about() {
    let warned = |text: &str| {
        let tmp = tempfile::tempdir().unwrap();
        let scene = common::write_scene(tmp.path(), text);
        let o = common::run(common::hysph().arg("check").arg(&scene));
        assert!(o.status.success());
        String::from_utf8_lossy(&o.stderr).contains("guide.free_distance = 0")
    };
    assert!(warned(&tank(
        &GUIDE.replace("free_distance = 0.06", "free_distance = 0.0")
    )));
    assert!(!warned(&tank(GUIDE)));
    assert!(!warned(&tank(&GUIDE.replace(
        "free_distance = 0.06",
        "free_distance = 0.0\nsolids = []"
    ))));
}
