//! Helpers shared by the integration tests.
#![allow(dead_code)]

use hysph::scene::{self, LoadedScene};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A 0.6 m block of water without gravity in the middle of a 2 m box, far from the walls (momentum and
/// turbulence tests).
pub const FREE_BLOCK: &str = r#"
[simulation]
particle_radius = 0.02
gravity = [0.0, 0.0, 0.0]
end_time = 0.05
[container]
min = [-1.0, -1.0, -1.0]
max = [1.0, 1.0, 1.0]
[[fluid]]
min = [-0.3, -0.3, -0.3]
max = [0.3, 0.3, 0.3]
"#;

/// A small, fast dam break: a 0.4 m water cube (9 × 9 × 9 = 729 particles, r = 0.02 m) at the left end of a
/// 1 × 0.8 × 0.5 m tank, 0.2 s at 30 fps (command-line, cache and resume tests).
pub const SMALL_DAM_BREAK: &str = r#"
name = "small"
[simulation]
particle_radius = 0.02
end_time = 0.2
fps = 30.0
[container]
min = [-0.5, 0.0, -0.25]
max = [0.5, 0.8, 0.25]
[[fluid]]
min = [-0.5, 0.0, -0.2]
max = [-0.1, 0.4, 0.2]
"#;

/// The small dam break (729 particles, 4 frames at 30 fps) with a 0.2 m relaxation band on +x, in a 2 m tile of
/// 32² repeated over 4 m.
pub const OCEAN_TANK: &str = r#"
name = "oc"
[simulation]
particle_radius = 0.02
end_time = 0.1
fps = 30.0
[container]
min = [-0.5, 0.0, -0.25]
max = [0.5, 0.8, 0.25]
[[fluid]]
min = [-0.5, 0.0, -0.2]
max = [-0.1, 0.4, 0.2]
[[relaxation_zone]]
wall = "+x"
level = 0.3
target = { type = "still" }
box = { min = [0.3, 0.0, -0.25], max = [0.5, 0.8, 0.25] }
[ocean]
hs = 0.05
tp = 1.0
tile_size = 2.0
resolution = 32
extent = 4.0
level = 0.3
output = "both"
"#;

/// A scene from TOML text with overrides.
pub fn scene(toml: &str, sets: &[&str]) -> LoadedScene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scene::parse(toml, "test.toml", Path::new("test.toml"), &sets).expect("test scene is valid")
}

/// The solves of `steps` (consecutive steps of a settled state) left an actual average density error
/// within the density tolerance `tol`, measured on the densities each following step starts from
/// ([`hysph::sph::StepStats::density_error`], not the solver's own estimate), without hitting the
/// iteration limit `max_iterations`.
pub fn assert_converged(
    label: &str,
    steps: &[hysph::sph::StepStats],
    tol: f64,
    max_iterations: u32,
) {
    assert!(steps.len() >= 2, "{label}: no step follows a solve");
    for pair in steps.windows(2) {
        let (solved, next) = (&pair[0], &pair[1]);
        assert!(
            next.density_error.avg <= tol,
            "{label}: the solve of step {} left an actual average density error {} > {tol} (its own \
             estimate {}) at t = {}",
            solved.step,
            next.density_error.avg,
            solved.pressure.estimate.avg,
            solved.time
        );
        assert!(
            solved.pressure.iterations < max_iterations,
            "{label}: hit the iteration limit at t = {}",
            solved.time
        );
    }
}

/// The hysph binary built for these tests.
pub fn hysph() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hysph"))
}

pub fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("hysph runs")
}

/// The repository root (for assets/).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Reads a PLY with the independent Python reader; returns its JSON answer.
pub fn read_ply_outside(path: &Path) -> serde_json::Value {
    let out = Command::new("python3")
        .arg(root().join("tests/helpers/read_ply.py"))
        .arg(path)
        .output()
        .expect("python3 runs (CI installs it with plyfile: pipeline/setup.sh)");
    assert!(
        out.status.success(),
        "plyfile could not read {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("reader prints JSON")
}

/// The raw RGB rows of a PNG as the standard-library reader tests/helpers/read_png.py decodes them, with its
/// JSON answer.
pub fn read_png_outside(path: &Path) -> (serde_json::Value, Vec<u8>) {
    let raw = path.with_extension("raw");
    let out = Command::new("python3")
        .arg(root().join("tests/helpers/read_png.py"))
        .arg(path)
        .arg(&raw)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "read_png.py could not read {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let json = serde_json::from_slice(&out.stdout).expect("read_png.py prints JSON");
    (json, std::fs::read(&raw).unwrap())
}

/// The `.ply` files of a folder with their bytes, sorted by name.
pub fn ply_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ply"))
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Reads a mesh PLY with the independent Python reader (tests/helpers/read_mesh.py); returns its JSON.
pub fn read_mesh_outside(path: &Path) -> serde_json::Value {
    let out = Command::new("python3")
        .arg(root().join("tests/helpers/read_mesh.py"))
        .arg(path)
        .output()
        .expect("python3 runs (pipeline/setup.sh installs it with plyfile)");
    assert!(
        out.status.success(),
        "plyfile could not read {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `hysph STAGE SCENE --out OUT` on `threads` threads with the overrides `sets`; it must succeed. Returns
/// its stderr.
pub fn run_stage(stage: &str, scene: &Path, out: &Path, threads: &str, sets: &[&str]) -> String {
    let mut cmd = hysph();
    cmd.arg(stage)
        .arg(scene)
        .arg("--out")
        .arg(out)
        .env("RAYON_NUM_THREADS", threads);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = run(&mut cmd);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    err
}

/// `hysph sim SCENE --out OUT` on `threads` threads with the overrides `sets`; it must succeed.
pub fn bake(scene: &Path, out: &Path, threads: &str, sets: &[&str]) {
    run_stage("sim", scene, out, threads, sets);
}

/// Every file of a stage folder (frames, bodies, tables, manifest; not its subfolders), by name.
pub fn bake_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    out.sort();
    out
}

/// Bakes the scene file `scene` (cache folder `name`, with bodies) as `sets` say (they must give 13
/// frames and body files, e.g. end_time 0.6 s at 20 fps, and a checkpoint every 4 frames) on 1 and 2 threads and asserts
/// the same bytes; then cuts the 1-thread bake back to its frame-8 checkpoint, resumes it on 2 threads and
/// asserts the same bytes again. Returns the 1-thread bake's sim folder.
pub fn assert_bodies_bake_deterministic_and_resumable(
    scene: &Path,
    name: &str,
    sets: &[&str],
) -> PathBuf {
    let root = scene.parent().unwrap();
    let (one, two) = (root.join("one"), root.join("two"));
    bake(scene, &one, "1", sets);
    bake(scene, &two, "2", sets);
    let dir = one.join(name).join("sim");
    let a = bake_files(&dir);
    let b = bake_files(&two.join(name).join("sim"));
    assert_eq!(
        a.len(),
        13 + 13 + 3,
        "frames, bodies, stats.csv, frames.csv, manifest"
    );
    for ((na, fa), (nb, fb)) in a.iter().zip(&b) {
        assert_eq!(na, nb);
        assert!(fa == fb, "{na} differs between 1 and 2 threads");
    }
    for f in 9..=13 {
        std::fs::remove_file(dir.join(format!("frame_{f:04}.ply"))).unwrap();
    }
    std::fs::remove_file(dir.join("bodies_0011.json")).unwrap();
    bake(scene, &one, "2", sets);
    let c = bake_files(&dir);
    assert_eq!(a.len(), c.len());
    for ((na, fa), (nc, fc)) in a.iter().zip(&c) {
        assert_eq!(na, nc);
        assert!(fa == fc, "{na} differs after resuming");
    }
    dir
}

/// Writes `text` as `dir/scene.toml` and returns its path.
pub fn write_scene(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("scene.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `hysph <command> scene.toml --out OUT` with the overrides `sets` on the scene `text` (`None`: a
/// scene file that does not exist) and expects a failure whose message contains every `needle`, with
/// nothing written.
pub fn assert_rejected(command: &str, text: Option<&str>, sets: &[&str], needles: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let scene = match text {
        Some(t) => write_scene(tmp.path(), t),
        None => tmp.path().join("missing.toml"),
    };
    let out = tmp.path().join("out");
    let mut cmd = hysph();
    cmd.arg(command).arg(&scene).arg("--out").arg(&out);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let o = run(&mut cmd);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "accepted: {sets:?} on {text:?}");
    for n in needles {
        assert!(err.contains(n), "error does not mention {n:?}: {err}");
    }
    assert!(
        !out.exists(),
        "something was written for a bad input: {err}"
    );
}

/// The scene's simulation at t = 0 from its settled start, as the import stage makes it (`[settle]`).
pub fn settled(ls: &LoadedScene) -> hysph::sph::Simulation {
    let p = ls.prepare().expect("the scene samples");
    let (p, _) = ls.settle(p, None, &mut |_| {}).expect("the scene settles");
    ls.build_from(p).expect("the scene builds")
}
