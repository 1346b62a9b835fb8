//! The simulation stage as a farm uses it: a run killed with SIGKILL at random moments and started again
//! ends with frames byte-identical to an uninterrupted run; a corrupted frame is named by `verify` and
//! re-made by `run`; an unchanged scene is served from the cache; a changed one keeps the old bake aside.

use crate::common;
use common::{hysph, run};
use rand::{Rng, SeedableRng};
use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The shared small dam break, run for 3 s with a checkpoint every third frame.
fn scene_text() -> String {
    common::SMALL_DAM_BREAK
        .replace("end_time = 0.2\n", "end_time = 3.0\n")
        .replace("fps = 30.0\n", "fps = 30.0\ncheckpoint_every = 3\n")
}

fn frames(dir: &Path) -> Vec<(String, Vec<u8>)> {
    common::ply_files(dir)
}

fn simulate(scene: &Path, out: &Path, sets: &[&str]) -> std::process::Output {
    let mut cmd = hysph();
    cmd.arg("run").arg(scene).arg("--out").arg(out);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = run(&mut cmd);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn setup() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("scene.toml");
    fs::write(&scene, scene_text()).unwrap();
    (tmp, scene)
}

#[test]
fn killed_runs_resume_to_identical_frames() {
    let (tmp, scene) = setup();
    let reference = tmp.path().join("ref");
    let t0 = Instant::now();
    simulate(&scene, &reference, &[]);
    let wall = t0.elapsed();
    let expected = frames(&reference.join("small/sim"));
    assert_eq!(expected.len(), 91);

    let out = tmp.path().join("out");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut killed = 0;
    // Each attempt is killed at a random moment within the first quarter of a whole run's time, so the
    // resumed runs (which have less left to do) are still interrupted; stop after three kills.
    let quarter = (wall.as_millis() as u64 / 4).max(40);
    for _ in 0..10 {
        let mut child = hysph()
            .arg("run")
            .arg(&scene)
            .arg("--out")
            .arg(&out)
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(rng.gen_range(10..quarter)));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL
            killed += 1;
        }
        child.wait().unwrap();
        if killed == 3 {
            break;
        }
    }
    assert!(
        killed >= 2,
        "the test must interrupt runs (killed {killed})"
    );
    let o = simulate(&scene, &out, &[]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains("from the cache"), "{said}");
    assert_eq!(
        frames(&out.join("small/sim")),
        expected,
        "resumed frames differ from the uninterrupted run"
    );
    let v = run(hysph().arg("verify").arg(&out));
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
}

#[test]
fn a_corrupted_frame_is_named_and_remade() {
    let (tmp, scene) = setup();
    let out = tmp.path().join("out");
    simulate(&scene, &out, &[]);
    let sim = out.join("small/sim");
    let expected = frames(&sim);
    let victim = sim.join("frame_0040.ply");
    let mut bytes = fs::read(&victim).unwrap();
    let at = bytes.len() - 100;
    bytes[at] ^= 0x40;
    fs::write(&victim, &bytes).unwrap();

    let v = run(hysph().arg("verify").arg(&out));
    let text = String::from_utf8_lossy(&v.stdout);
    assert!(!v.status.success());
    assert!(
        text.contains("frame_0040.ply")
            && text.contains("corrupted")
            && !text.contains("frame_0041"),
        "{text}"
    );
    let st = run(hysph().arg("status").arg(&out));
    assert!(String::from_utf8_lossy(&st.stdout).contains("damaged"));

    let o = simulate(&scene, &out, &[]);
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("resuming after frame 39"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(frames(&sim), expected, "the re-made frames differ");
    assert!(run(hysph().arg("verify").arg(&out)).status.success());
}

#[test]
fn unchanged_scenes_come_from_the_cache_and_changed_ones_keep_the_old_bake() {
    let (tmp, scene) = setup();
    let out = tmp.path().join("out");
    simulate(&scene, &out, &["simulation.end_time=0.5"]);
    let sim = out.join("small/sim");
    let first = frames(&sim);
    let o = simulate(&scene, &out, &["simulation.end_time=0.5"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("0 steps, 16 frames (16 from the cache)"));
    assert_eq!(frames(&sim), first);

    // A checkpoint interval is not part of the key.
    let o = simulate(
        &scene,
        &out,
        &["simulation.end_time=0.5", "simulation.checkpoint_every=5"],
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("(16 from the cache)"));

    // Gravity changes the simulation: re-run, with the old bake kept beside it until `clean`.
    simulate(
        &scene,
        &out,
        &["simulation.end_time=0.5", "simulation.gravity=[0, -5, 0]"],
    );
    assert_ne!(frames(&sim), first);
    let aside: Vec<PathBuf> = fs::read_dir(out.join("small"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().unwrap().to_string_lossy().starts_with("sim@"))
        .collect();
    assert_eq!(aside.len(), 1);
    assert_eq!(frames(&aside[0]), first);
    let c = run(hysph().arg("clean").arg(&out));
    assert!(c.status.success());
    assert!(!aside[0].exists() && sim.exists());
    let st = run(hysph().arg("status").arg(&out));
    assert!(
        String::from_utf8_lossy(&st.stdout).contains("cached, valid: 16/16 frames"),
        "{}",
        String::from_utf8_lossy(&st.stdout)
    );
}

#[test]
fn only_the_stages_a_change_touches_run_again() {
    let (tmp, scene) = setup();
    let out = tmp.path().join("out");
    let base = ["simulation.end_time=0.3"];
    simulate(&scene, &out, &base);
    let fluid = out.join("small/import/fluid.bin");
    let mtime = |p: &Path| fs::metadata(p).unwrap().modified().unwrap();
    let imported = mtime(&fluid);
    let aside = |stage: &str| {
        fs::read_dir(out.join("small"))
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with(&format!("{stage}@"))
            })
            .count()
    };

    // A simulation parameter the settled start does not depend on (the frame rate): the import stays,
    // the simulation is made again.
    std::thread::sleep(Duration::from_millis(20));
    let o = simulate(
        &scene,
        &out,
        &["simulation.end_time=0.3", "simulation.fps=20"],
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("(0 from the cache)"));
    assert_eq!(mtime(&fluid), imported, "the import stage ran again");
    assert_eq!((aside("import"), aside("sim")), (0, 1));

    // A sampling parameter: both stages are made again.
    simulate(
        &scene,
        &out,
        &[
            "simulation.end_time=0.3",
            "simulation.particle_radius=0.025",
        ],
    );
    assert_ne!(mtime(&fluid), imported);
    assert_eq!((aside("import"), aside("sim")), (1, 2));
    let st = run(hysph().arg("status").arg(&out));
    let text = String::from_utf8_lossy(&st.stdout);
    assert!(
        text.contains("import     cached, valid: 2/2 files")
            && text.contains("sim        cached, valid: 10/10 frames"),
        "{text}"
    );
}
