//! The whitewater stage (docs/whitewater.md): a resting pool makes nothing; the 12K dam break makes whitewater at
//! its impact on the far wall; the stage gives the same bytes on 1 and 2 threads and after a resume; a
//! changed `[whitewater]` re-makes only this stage; bad settings are rejected naming the key.

use crate::common::{self, assert_rejected, hysph, root};
use hysph::io::diffuse;
use hysph::whitewater::Kind;
use std::path::Path;

/// `hysph whitewater SCENE --out OUT` on `threads` threads with `sets`; it must succeed. Returns stderr.
fn whitewater(scene: &Path, out: &Path, threads: &str, sets: &[&str]) -> String {
    common::run_stage("whitewater", scene, out, threads, sets)
}

/// The rows of `counts.csv` as numbers (the wall time column left out).
fn counts(dir: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(dir.join("counts.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            v[..9].to_vec()
        })
        .collect()
}

/// Every file of the whitewater folder, by name.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    common::bake_files(dir)
}

#[test]
fn a_resting_pool_makes_no_whitewater_over_two_seconds() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = root().join("assets/scenes/still_pool.toml");
    let sets = ["simulation.end_time=2.0", "whitewater.seed=0"];
    whitewater(&scene, tmp.path(), "2", &sets);
    let dir = tmp.path().join("still_pool/whitewater");
    let rows = counts(&dir);
    assert_eq!(rows.len(), 41, "frames 1–41 at 20 fps");
    for r in &rows {
        assert_eq!(r[5], 0.0, "diffuse particles made at t = {} s", r[1]);
    }
    for f in 1..=41 {
        assert!(diffuse::read(&dir.join(format!("whitewater_{f:04}.ply")))
            .unwrap()
            .is_empty());
    }
}

/// The 12K dam break to 1.4 s: its front reaches the far wall (x = 2 m) at about 0.75 s.
const DAM_BREAK: [&str; 2] = ["simulation.end_time=1.4", "whitewater.seed=0"];

/// Diffuse particles at x > 1 m (the far third of the tank) and those of them made in the last frame.
fn far_side(dir: &Path, frame: usize) -> (usize, usize) {
    let p = diffuse::read(&dir.join(format!("whitewater_{frame:04}.ply"))).unwrap();
    let far: Vec<_> = p.iter().filter(|d| d.x.x > 1.0).collect();
    let new = far.iter().filter(|d| d.age <= 1.0 / 30.0 + 1e-6).count();
    (far.len(), new)
}

/// The water's front at frame `f`: its largest x, m.
fn front_x(sim: &Path, f: usize) -> f32 {
    let p = hysph::io::ply::read_particles(&sim.join(format!("frame_{f:04}.ply"))).unwrap();
    p.x.iter().map(|x| x.x).fold(f32::MIN, f32::max)
}

/// The impact on the far wall: the first frame whose fluid reaches x ≥ 1.9 m.
fn impact_frame(sim: &Path) -> usize {
    (1..)
        .find(|&f| {
            let p = hysph::io::ply::read_particles(&sim.join(format!("frame_{f:04}.ply"))).unwrap();
            p.x.iter().any(|x| x.x >= 1.9)
        })
        .unwrap()
}

#[test]
fn the_dam_break_makes_whitewater_at_its_impact_deterministically_and_resumably() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = root().join("assets/scenes/dam_break_12k.toml");
    let (one, two) = (tmp.path().join("one"), tmp.path().join("two"));
    whitewater(&scene, &one, "1", &DAM_BREAK);
    let dir = one.join("dam_break_12k/whitewater");
    let sim = one.join("dam_break_12k/sim");
    let frames = 43;
    let rows = counts(&dir);
    assert_eq!(rows.len(), frames);

    // Before the impact, whitewater reaches the far side only with the surge that carries it: none there
    // before the water is, and none ahead of the water's front. Its making there peaks within 0.3 s of
    // the impact.
    let impact = impact_frame(&sim);
    let t_impact = (impact - 1) as f64 / 30.0;
    assert!((0.6..=0.85).contains(&t_impact), "impact at {t_impact} s");
    for f in 1..impact {
        let front = front_x(&sim, f);
        let p = diffuse::read(&dir.join(format!("whitewater_{f:04}.ply"))).unwrap();
        let far: Vec<f32> = p.iter().map(|d| d.x.x).filter(|&x| x > 1.0).collect();
        assert!(
            far.is_empty() || front > 1.0,
            "whitewater on the far side at frame {f}, before the water (front at x = {front} m)"
        );
        // By more than a spacing (2r = 0.042 m).
        let ahead = far.iter().filter(|&&x| x > front + 0.042).count();
        assert_eq!(
            ahead, 0,
            "{ahead} diffuse particles ahead of the front (x = {front} m) at frame {f}"
        );
    }
    // The burst's time: the first frame that makes 90 % of the most any frame makes there. The making
    // plateaus for several frames after the impact (943, 1034, 1006, 1044 at 1.0–1.1 s in one run), so
    // the single largest frame moves by frames with any change of the start, its onset does not.
    let made: Vec<usize> = (1..=frames).map(|f| far_side(&dir, f).1).collect();
    let most = made.iter().copied().max().unwrap();
    let peak = made.iter().position(|&m| 10 * m >= 9 * most).unwrap() + 1;
    let t_peak = (peak - 1) as f64 / 30.0;
    assert!(made[peak - 1] > 0);
    assert!(
        t_peak >= t_impact - 1e-9 && t_peak - t_impact <= 0.3 + 1e-9,
        "far-side making peaks at {t_peak} s, impact at {t_impact} s: {made:?}"
    );
    // All three kinds exist at the end.
    let last = diffuse::read(&dir.join(format!("whitewater_{frames:04}.ply"))).unwrap();
    for k in Kind::ALL {
        assert!(
            last.iter().any(|d| d.kind == k),
            "no {} at the end",
            k.name()
        );
    }

    // The same bytes on 2 threads (the simulation copied, so only the whitewater stage runs).
    std::fs::create_dir_all(two.join("dam_break_12k")).unwrap();
    let copy = |from: &Path, to: &Path| {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let p = e.unwrap().path();
            if p.is_file() {
                std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
            }
        }
    };
    copy(&sim, &two.join("dam_break_12k/sim"));
    copy(
        &one.join("dam_break_12k/import"),
        &two.join("dam_break_12k/import"),
    );
    let err = whitewater(&scene, &two, "2", &DAM_BREAK);
    assert!(
        err.contains("frames cached"),
        "the copied simulation was not reused: {err}"
    );
    let a = files(&dir);
    assert_eq!(a.len(), frames + 2, "frames, counts.csv and the manifest");
    assert!(
        a == files(&two.join("dam_break_12k/whitewater")),
        "1 and 2 threads differ"
    );
    assert_eq!(rows, counts(&two.join("dam_break_12k/whitewater")));

    // A run cut after frame 30 (later frames gone, frame 31 damaged) resumes to the same bytes.
    let wdir = two.join("dam_break_12k/whitewater");
    for f in 32..=frames {
        std::fs::remove_file(wdir.join(format!("whitewater_{f:04}.ply"))).unwrap();
    }
    let p31 = wdir.join("whitewater_0031.ply");
    let mut bytes = std::fs::read(&p31).unwrap();
    let n = bytes.len();
    bytes[n - 5] ^= 0x40;
    std::fs::write(&p31, bytes).unwrap();
    let err = whitewater(&scene, &two, "2", &DAM_BREAK);
    assert!(err.contains("resuming after frame 30"), "{err}");
    assert!(a == files(&wdir), "the resumed run differs");

    // Another lifetime re-makes the whitewater stage only: the simulation stays cached.
    let mut sets = DAM_BREAK.to_vec();
    sets.push("whitewater.lifetime=0.5");
    let err = whitewater(&scene, &two, "2", &sets);
    assert!(
        err.contains("frames cached") && !err.contains("[sim] frame"),
        "{err}"
    );
    assert!(a != files(&wdir), "a shorter lifetime changed nothing");
    assert!(std::fs::read_dir(two.join("dam_break_12k"))
        .unwrap()
        .any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with("whitewater@")));
}

/// Thresholds low enough that the tiny golden scene's collapse makes diffuse particles within a few frames.
const TINY: [&str; 4] = [
    "whitewater.seed=0",
    "whitewater.kinetic_energy=[0.05, 1.0]",
    "whitewater.trapped_air=[0.5, 4.0]",
    "whitewater.wave_crest=[0.5, 4.0]",
];

/// The foam grid holds the foam particles: its active values sum to their number (each particle's
/// trilinear weights sum to 1), read by pyopenvdb, and a foam particle's voxel is active.
#[test]
fn the_foam_grid_holds_the_foam_particles() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = root().join("tests/golden/tiny.toml");
    let mut sets = TINY.to_vec();
    sets.push("whitewater.foam_vdb=true");
    whitewater(&scene, tmp.path(), "2", &sets);
    let dir = tmp.path().join("tiny/whitewater");
    let frames = counts(&dir).len();
    let particles = diffuse::read(&dir.join(format!("whitewater_{frames:04}.ply"))).unwrap();
    let foam: Vec<_> = particles.iter().filter(|d| d.kind == Kind::Foam).collect();
    assert!(foam.len() > 50, "{} foam particles", foam.len());
    let loaded = hysph::scene::load(&scene, &[]).unwrap();
    let voxel = 2.0 * loaded.scene.simulation.particle_radius;
    // The voxel whose centre is nearest to the first foam particle.
    let ijk: Vec<i64> = [foam[0].x.x, foam[0].x.y, foam[0].x.z]
        .iter()
        .map(|c| (*c as f64 / voxel - 0.5).round() as i64)
        .collect();
    let out = std::process::Command::new("/usr/bin/python3")
        .arg(root().join("tests/helpers/read_vdb.py"))
        .arg(dir.join(format!("foam_{frames:04}.vdb")))
        .arg(serde_json::json!({ "foam": [ijk] }).to_string())
        .output()
        .expect("python3 with pyopenvdb (pipeline/setup.sh)");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let grid = &v["grids"][0];
    assert_eq!(grid["name"], "foam");
    assert!((grid["voxel_size"][0].as_f64().unwrap() - voxel).abs() < 1e-9);
    let sum = grid["active_sum"].as_f64().unwrap();
    assert!(
        (sum - foam.len() as f64).abs() < 1e-3 * foam.len() as f64,
        "the grid sums to {sum} for {} foam particles",
        foam.len()
    );
    let probe = &grid["probes"][0];
    assert!(
        probe["active"].as_bool().unwrap() && probe["value"].as_f64().unwrap() > 0.0,
        "{probe}"
    );
}

/// A `hysph whitewater` killed with SIGKILL part-way resumes to the bytes of an uninterrupted run.
#[test]
fn a_killed_run_resumes_to_the_same_bytes() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = root().join("tests/golden/tiny.toml");
    // 41 frames of 8 substeps: long enough to be killed part-way.
    let mut sets = TINY.to_vec();
    sets.extend(["simulation.end_time=2.0", "whitewater.substeps=8"]);
    let (whole, killed) = (tmp.path().join("whole"), tmp.path().join("killed"));
    whitewater(&scene, &whole, "2", &sets);
    let dir = whole.join("tiny/whitewater");
    let reference = files(&dir);
    // The same simulation, then a whitewater run killed once a few frames are written.
    common::bake(&scene, &killed, "2", &sets);
    let kdir = killed.join("tiny/whitewater");
    let mut cmd = hysph();
    cmd.arg("whitewater").arg(&scene).arg("--out").arg(&killed);
    for s in &sets {
        cmd.args(["--set", s]);
    }
    let mut child = cmd
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let written = |n: usize| (1..=n).all(|f| kdir.join(format!("whitewater_{f:04}.ply")).exists());
    let start = std::time::Instant::now();
    while !written(3) && start.elapsed().as_secs() < 120 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(kdir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(
        manifest["complete"], false,
        "the run finished before it was killed"
    );
    let err = whitewater(&scene, &killed, "1", &sets);
    assert!(err.contains("resuming after frame"), "{err}");
    assert!(reference == files(&kdir), "the resumed run differs");
}

/// A scripted paddle pushed through a pool at 1 m/s: the whitewater it makes never lies inside the paddle
/// as the frame's `bodies_NNNN.json` places it (particles it sweeps over are removed as inside a solid).
#[test]
fn diffuse_particles_stay_out_of_a_moving_body() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::write_scene(
        tmp.path(),
        r#"
name = "paddle"
[simulation]
particle_radius = 0.0125
end_time = 0.6
fps = 30.0
[container]
min = [0.0, 0.0, 0.0]
max = [1.2, 0.6, 0.15]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [1.2, 0.24, 0.15]
[[rigid_bodies]]
name = "paddle"
box = { min = [0.06, 0.015, 0.0], max = [0.12, 0.45, 0.15] }
kinematic = true
velocity = [1.0, 0.0, 0.0]
end = 0.6
"#,
    );
    let out = tmp.path().join("out");
    whitewater(&scene, &out, "2", &TINY);
    let dir = out.join("paddle/whitewater");
    let rows = counts(&dir);
    let made: f64 = rows.iter().map(|r| r[5]).sum();
    let left: f64 = rows.iter().map(|r| r[7]).sum();
    assert!(made > 100.0, "the paddle made {made} diffuse particles");
    assert!(left > 0.0, "none left the water or entered a solid");
    // The paddle's box in its own frame: half extents about the centre.
    let half = glam::Vec3A::new(0.03, 0.2175, 0.075);
    for f in 2..=rows.len() {
        let poses: serde_json::Value = serde_json::from_slice(
            &std::fs::read(out.join(format!("paddle/sim/bodies_{f:04}.json"))).unwrap(),
        )
        .unwrap();
        let t = &poses["bodies"][0]["translation"];
        let centre = glam::Vec3A::new(
            t[0].as_f64().unwrap() as f32,
            t[1].as_f64().unwrap() as f32,
            t[2].as_f64().unwrap() as f32,
        );
        for d in diffuse::read(&dir.join(format!("whitewater_{f:04}.ply"))).unwrap() {
            let local = (glam::Vec3A::from(d.x) - centre).abs();
            assert!(
                local.cmpgt(half).any(),
                "frame {f}: a diffuse particle at {} is inside the paddle at {centre}",
                d.x
            );
        }
    }
}

#[test]
fn bad_whitewater_settings_are_rejected_naming_the_key() {
    let scene = "[container]\nmin = [0.0, 0.0, 0.0]\nmax = [0.5, 0.5, 0.5]\n[[fluid]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.5, 0.2, 0.5]\n[whitewater]\n";
    for (set, key) in [
        (
            "whitewater.trapped_air=[-1.0, 5.0]",
            "whitewater.trapped_air",
        ),
        ("whitewater.wave_crest=[8.0, 2.0]", "whitewater.wave_crest"),
        (
            "whitewater.kinetic_energy=[3.0, 3.0]",
            "whitewater.kinetic_energy",
        ),
        ("whitewater.lifetime=0", "whitewater.lifetime"),
        ("whitewater.lifetime=-2", "whitewater.lifetime"),
        ("whitewater.max_particles=0", "whitewater.max_particles"),
    ] {
        assert_rejected("whitewater", Some(scene), &[set], &[key]);
        assert_rejected("run", Some(scene), &[set], &[key]);
    }
    // A scene without the section has nothing for the stage.
    let plain = scene.replace("[whitewater]\n", "");
    assert_rejected("whitewater", Some(&plain), &[], &["[whitewater]"]);
}
