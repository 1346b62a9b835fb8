//! Wave makers and beaches (docs/waves.md): the `[[wave_maker]]` and `[[beach]]` rules, a coarse flume whose
//! piston follows its Biesel signal without drift, and a beach that keeps the water above its slope.

use hysph::ocean::wavemaker;
use hysph::sph::Simulation;
use std::path::Path;

/// A coarse flume: 0.3 m of water at r = 0.015 (10 spacings; H = 0.15 m is 5), a piston at x = 0 and a
/// 1:3 beach from x = 1.0 m (out of the water at x = 1.9 m), with `extra` appended (overrides come after).
fn flume(wave: &str, extra: &str) -> String {
    format!(
        r#"
name = "flume"
[simulation]
particle_radius = 0.015
end_time = 1.0
fps = 20.0
[container]
min = [-0.25, 0.0, 0.0]
max = [2.0, 0.6, 0.09]
[[fluid]]
min = [-0.04, 0.0, 0.0]
max = [2.0, 0.3, 0.09]
[[wave_maker]]
kind = "piston"
box = {{ min = [-0.12, 0.0, 0.0], max = [-0.035, 0.55, 0.09] }}
direction = "+x"
level = 0.3
start = 0.1
ramp = 0.3
wave = {wave}
[[beach]]
toe = 1.0
slope = 0.3333333333333333
rising = "+x"
{extra}"#
    )
}

const REGULAR: &str = r#"{ type = "regular", height = 0.15, period = 1.4 }"#;

fn parse(text: &str, sets: &[&str]) -> Result<hysph::scene::LoadedScene, String> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    hysph::scene::parse(text, "flume.toml", Path::new("flume.toml"), &sets)
        .map_err(|e| e.to_string())
}

fn rejected(text: &str, sets: &[&str], key: &str, words: &[&str]) {
    let e = parse(text, sets)
        .err()
        .unwrap_or_else(|| panic!("accepted {sets:?}"));
    assert!(e.contains(key), "{e}");
    for w in words {
        assert!(e.contains(w), "{e} (no {w:?})");
    }
}

#[test]
fn wave_maker_and_beach_rules_name_the_key() {
    let ok = flume(REGULAR, "");
    parse(&ok, &[]).expect("the coarse flume is valid");
    // Miche: T = 0.5 s over 0.3 m is L ≈ 0.39 m, so the highest wave is ≈ 0.055 m.
    rejected(
        &ok,
        &["wave_maker[0].wave.period=0.5"],
        "wave_maker[0].wave.height",
        &["Miche", "0.142 tanh(kd)"],
    );
    // Fewer than 5 spacings (2r = 0.03 m) per height.
    rejected(
        &ok,
        &["wave_maker[0].wave.height=0.1"],
        "wave_maker[0].wave.height",
        &["SPH cannot carry", "5"],
    );
    rejected(
        &flume(r#"{ type = "still" }"#, ""),
        &[],
        "wave_maker[0].wave.type",
        &["regular", "jonswap"],
    );
    rejected(
        &ok,
        &["wave_maker[0].ramp=-1"],
        "wave_maker[0].ramp",
        &["≥ 0"],
    );
    rejected(
        &ok,
        &["wave_maker[0].level=0.7"],
        "wave_maker[0].level",
        &["below its top"],
    );
    rejected(
        &ok,
        &["wave_maker[0].wave.period=0"],
        "wave_maker[0].wave.period",
        &["> 0"],
    );
    // The stroke (S/2 ≈ 0.087 m at kd ≈ 0.8) would push the paddle from x = −0.12 through a back
    // wall at x = −0.2.
    rejected(
        &ok,
        &["container.min=[-0.2, 0.0, 0.0]"],
        "wave_maker[0].box",
        &["stroke", "out of the container"],
    );
    let js = flume(r#"{ type = "jonswap", hs = 0.12, tp = 1.5 }"#, "");
    rejected(&js, &[], "wave_maker[0].wave.hs", &["SPH cannot carry"]);
    rejected(
        &ok,
        &["wave_maker[0].second_order=true"],
        "wave_maker[0].second_order",
        &["not implemented"],
    );
    rejected(&ok, &["beach[0].slope=1.5"], "beach[0].slope", &["≤ 1"]);
    rejected(&ok, &["beach[0].slope=0"], "beach[0].slope", &["> 0"]);
    rejected(
        &ok,
        &["beach[0].toe=2.5"],
        "beach[0].toe",
        &["inside the container"],
    );
}

/// Runs `sim` to time `t`.
fn run_to(sim: &mut Simulation, t: f64) {
    while t - sim.time > 1e-9 {
        sim.step(t - sim.time).expect("the run stays finite");
    }
}

#[test]
fn a_piston_follows_its_signal_and_the_beach_holds_the_water() {
    let ls = parse(&flume(REGULAR, ""), &[]).unwrap();
    let signal = hysph::scene::bodies::wave_maker_signal(&ls.scene, 0).unwrap();
    // Biesel's stroke for this wave.
    let k = ls.scene.wave_maker[0].level; // depth: the floor is at 0
    let kd = hysph::ocean::wavenumber(2.0 * std::f64::consts::PI / 1.4, k) * k;
    assert!((2.0 * signal.strokes[0].amplitude * wavemaker::piston_ratio(kd) - 0.15).abs() < 1e-12);
    let mut sim = ls.build().unwrap();
    let r = 0.015f32;
    // No water under the beach: sampled a spacing above its slope, and none comes within r/2 of it.
    // Perpendicular distance above the slope y = (x − 1.0)/3.
    let cos = 3.0 / 10f32.sqrt();
    let above = |p: &glam::Vec3A| (p.y - (p.x - 1.0) / 3.0) * cos;
    assert!(
        sim.fluid
            .x
            .iter()
            .filter(|p| p.x > 1.0)
            .all(|p| above(p) > 0.999 * 2.0 * r),
        "sampled within a spacing of the slope"
    );
    let below = |sim: &Simulation| {
        sim.fluid
            .x
            .iter()
            .filter(|p| p.x > 1.0 && above(p) < 0.5 * r)
            .map(|p| format!("{p}"))
            .collect::<Vec<_>>()
    };
    let rest = -0.0775f64; // the paddle box's centre
    for t in [0.05, 0.2, 0.35, 0.5] {
        run_to(&mut sim, t);
        let x = sim.body_poses()[0].translation[0] as f64;
        let want = rest + signal.displacement(t);
        // The pose is the script's at every step's end (f32 poses: a few 1e-7 m).
        assert!(
            (x - want).abs() < 2e-6,
            "t = {t}: paddle at {x}, the signal says {want}"
        );
        let v = sim.body_poses()[0].velocity[0] as f64;
        assert!((v - signal.velocity(t)).abs() < 1e-5 * (1.0 + signal.velocity(t).abs()));
        let inside = below(&sim);
        assert!(
            inside.is_empty(),
            "t = {t}: particles inside the beach: {inside:?}"
        );
    }
    assert!(signal.displacement(0.5) > 0.05, "the paddle hardly moved");
}

/// A flume bake with a moving piston is the same bytes on 1 and 2 threads, and resumed from its frame-8
/// checkpoint (the paddle mid-stroke) it continues bit for bit.
#[test]
fn a_flume_bake_is_deterministic_and_resumes_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("flume.toml");
    std::fs::write(&scene, flume(REGULAR, "")).unwrap();
    let sets = [
        "simulation.end_time=0.6",
        "simulation.checkpoint_every=4",
        "wave_maker[0].start=0.0",
    ];
    let dir = crate::common::assert_bodies_bake_deterministic_and_resumable(&scene, "flume", &sets);
    let poses: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("bodies_0013.json")).unwrap()).unwrap();
    assert_eq!(poses["bodies"][0]["name"], "wave_maker0");
    // Mid-stroke at 0.6 s: the piston has left its rest position.
    let x = poses["bodies"][0]["translation"][0].as_f64().unwrap();
    assert!((x + 0.0775).abs() > 0.02, "the paddle is at {x}");
}

/// A flap turns about its hinge on the floor by θ = atan(X/l), l = level − floor, and its centre moves
/// on the circle about the hinge.
#[test]
fn a_flap_turns_about_its_hinge_by_its_signal() {
    // A flap's stroke amplitude for this wave is ≈ 0.16 m at the level, 0.3 m at the box's top.
    let sets = [
        "wave_maker[0].kind=\"flap\"",
        "container.min=[-0.6, 0.0, 0.0]",
    ];
    let ls = parse(&flume(REGULAR, ""), &sets).unwrap();
    let signal = hysph::scene::bodies::wave_maker_signal(&ls.scene, 0).unwrap();
    let mut sim = ls.build().unwrap();
    let (rest, hinge, lever) = ([-0.0775f64, 0.275], [-0.0775f64, 0.0], 0.3f64);
    for t in [0.2, 0.4] {
        run_to(&mut sim, t);
        let pose = &sim.body_poses()[0];
        let q = pose.rotation;
        // Positive θ tips the top towards +x: a turn about up × axis = −z.
        let theta = 2.0 * (-q[2] as f64).atan2(q[3] as f64);
        let want = signal.displacement(t).atan2(lever);
        assert!(
            (theta - want).abs() < 1e-5,
            "t = {t}: θ = {theta}, the signal says {want}"
        );
        let (s, c) = want.sin_cos();
        let (dx, dy) = (rest[0] - hinge[0], rest[1] - hinge[1]);
        let centre = [hinge[0] + c * dx + s * dy, hinge[1] - s * dx + c * dy];
        for a in 0..2 {
            assert!(
                (pose.translation[a] as f64 - centre[a]).abs() < 1e-5,
                "t = {t}: centre {:?}, want {centre:?}",
                pose.translation
            );
        }
    }
    assert!(
        signal.displacement(0.4).abs() > 0.02,
        "the flap hardly moved"
    );
}
