//! Fault injection: each stage (sim, whitewater, surface, vdb, ocean, preview) is killed with SIGKILL at
//! seeded pseudo-random instants measured from the run's start and spread over a whole uninterrupted
//! run's wall time (scene loading, every frame, the files between them and the manifest writes), then
//! run again; every file of the stage's folder must then be the bytes of the uninterrupted run, with no
//! temporary left behind, and `hysph verify` must pass. 10 kills per stage; `HYSPH_FAULT_KILLS=50` (or any
//! count) is the slow mode of docs/pipeline.md.

use crate::common::{self, hysph, root};
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The golden tiny dam break for 2 s (41 frames) with every stage in use: `[whitewater]` with its foam
/// volumes and a small `[ocean]`.
fn scene_text() -> String {
    let tiny = std::fs::read_to_string(root().join("tests/golden/tiny.toml")).unwrap();
    let tiny = tiny
        .replace("name = \"tiny\"", "name = \"faults\"")
        .replace("end_time = 0.3\n", "end_time = 2.0\n");
    format!(
        "{tiny}[whitewater]\nseed = 0\nfoam_vdb = true\nsubsteps = 4\n\
         [ocean]\nhs = 0.05\ntp = 1.0\ntile_size = 2.0\nresolution = 128\n"
    )
}

/// Kills per stage: `HYSPH_FAULT_KILLS`, else 10.
fn kills() -> usize {
    std::env::var("HYSPH_FAULT_KILLS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10)
}

/// A finished cache of every stage, made once for all the tests of this file: (its temp folder, the
/// scene file, the cache root).
fn base() -> &'static (tempfile::TempDir, PathBuf, PathBuf) {
    static BASE: OnceLock<(tempfile::TempDir, PathBuf, PathBuf)> = OnceLock::new();
    BASE.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let scene = common::write_scene(tmp.path(), &scene_text());
        let out = tmp.path().join("base");
        let o = common::run(
            hysph()
                .args(["--threads", "2", "run"])
                .arg(&scene)
                .arg("--out")
                .arg(&out),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (tmp, scene, out)
    })
}

/// The folders of the scene's cache that a run of `stage` makes (and the test compares).
fn made_by(stage: &str) -> Vec<&str> {
    match stage {
        // The simulation runs the import and writes the resolved scene.
        "sim" => vec!["import", "sim"],
        s => vec![s],
    }
}

/// Copies the base cache into `out`, without what `stage` makes (and, for the simulation, without the
/// resolved scene, the sampled meshes and the timings, which it writes too).
fn prepare(out: &Path, stage: &str) {
    let (_, _, base) = base();
    if out.exists() {
        std::fs::remove_dir_all(out).unwrap();
    }
    let from = base.join("faults");
    let to = out.join("faults");
    std::fs::create_dir_all(&to).unwrap();
    let skip = made_by(stage);
    for e in std::fs::read_dir(&from).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let sim_owned = ["scene.resolved.toml", "meshes", "timings"].contains(&name.as_str());
        if skip.contains(&name.as_str()) || (stage == "sim" && sim_owned) {
            continue;
        }
        copy(&p, &to.join(&name));
    }
}

fn copy(from: &Path, to: &Path) {
    if from.is_dir() {
        std::fs::create_dir_all(to).unwrap();
        for e in std::fs::read_dir(from).unwrap() {
            let p = e.unwrap().path();
            copy(&p, &to.join(p.file_name().unwrap()));
        }
    } else {
        std::fs::copy(from, to).unwrap();
    }
}

/// Every file under the folders `stage` makes, by path relative to the scene folder.
fn files(out: &Path, stage: &str) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, rel: &str, into: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let name = format!("{rel}/{}", p.file_name().unwrap().to_string_lossy());
            if p.is_dir() {
                walk(&p, &name, into);
            } else {
                into.insert(name, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut all = BTreeMap::new();
    for d in made_by(stage) {
        walk(&out.join("faults").join(d), d, &mut all);
    }
    all
}

/// `hysph --threads T STAGE scene --out OUT`.
fn command(stage: &str, out: &Path, threads: &str) -> Command {
    let (_, scene, _) = base();
    let mut cmd = hysph();
    cmd.args(["--threads", threads, stage])
        .arg(scene)
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    cmd
}

/// Runs `stage` to the end (it must succeed); returns its wall time.
fn run_whole(stage: &str, out: &Path, threads: &str) -> Duration {
    let t = Instant::now();
    let o = command(stage, out, threads).output().unwrap();
    assert!(
        o.status.success(),
        "{stage}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    t.elapsed()
}

/// The stage killed at `kills()` seeded instants spread over an uninterrupted run's wall time, each
/// resumed and compared with the uninterrupted run's bytes.
fn killed_anywhere_resumes_to_the_same_bytes(stage: &str, seed: u64) {
    let tmp = tempfile::tempdir().unwrap();
    let reference = tmp.path().join("reference");
    prepare(&reference, stage);
    let whole = run_whole(stage, &reference, "1");
    let expected = files(&reference, stage);
    assert!(expected.len() > 10, "{stage}: {} files", expected.len());
    // The uninterrupted base run made the same bytes.
    assert!(
        files(&base().2, stage) == expected,
        "{stage}: two uninterrupted runs differ"
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let span = whole.as_micros() as u64;
    let (mut killed, n) = (0, kills());
    let work = tmp.path().join("work");
    for k in 0..n {
        let at = Duration::from_micros(rng.gen_range(0..span));
        prepare(&work, stage);
        // Killed on one thread, resumed on two: the bytes may depend on neither.
        let mut child = command(stage, &work, "1").spawn().unwrap();
        std::thread::sleep(at);
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL
            killed += 1;
        }
        child.wait().unwrap();
        run_whole(stage, &work, "2");
        let got = files(&work, stage);
        let differ: Vec<&String> = (expected.keys().chain(got.keys()))
            .filter(|name| expected.get(*name) != got.get(*name))
            .collect();
        assert!(
            differ.is_empty(),
            "{stage}: kill {k} at {at:?} of {whole:?}: the resumed run differs in {differ:?}"
        );
        let v = common::run(hysph().arg("verify").arg(&work));
        assert!(
            v.status.success(),
            "{stage}: kill {k} at {at:?}: {}",
            String::from_utf8_lossy(&v.stdout)
        );
    }
    eprintln!(
        "{stage}: {killed} of {n} runs killed part-way over {whole:?}; every resume the same bytes"
    );
    // An instant past the end of a killed run that went faster than the timed one finds it finished;
    // most must find it running.
    assert!(
        4 * killed >= n,
        "{stage}: only {killed} of {n} runs were still going at their instant"
    );
}

#[test]
fn sim_killed_anywhere_resumes_to_the_same_bytes() {
    killed_anywhere_resumes_to_the_same_bytes("sim", 1);
}

#[test]
fn whitewater_killed_anywhere_resumes_to_the_same_bytes() {
    killed_anywhere_resumes_to_the_same_bytes("whitewater", 2);
}

#[test]
fn surface_killed_anywhere_resumes_to_the_same_bytes() {
    killed_anywhere_resumes_to_the_same_bytes("surface", 3);
}

#[test]
fn vdb_killed_anywhere_resumes_to_the_same_bytes() {
    killed_anywhere_resumes_to_the_same_bytes("vdb", 4);
}

#[test]
fn ocean_killed_anywhere_resumes_to_the_same_bytes() {
    killed_anywhere_resumes_to_the_same_bytes("ocean", 5);
}

#[test]
fn preview_killed_anywhere_resumes_to_the_same_bytes() {
    killed_anywhere_resumes_to_the_same_bytes("preview", 6);
}

/// Every file of each stage's folder (import, sim, whitewater, surface, vdb, ocean, preview) is listed in
/// its manifest; `hysph verify` names any one of them with a byte flipped (at a seeded position), and the
/// first frame file of each stage cut short or missing. A flipped byte of a manifest makes it unreadable.
#[test]
fn verify_names_every_flipped_byte_cut_and_missing_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    copy(&base().2, &out);
    let scene_dir = out.join("faults");
    let verify = || {
        let o = common::run(hysph().arg("verify").arg(&out));
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stdout).into_owned(),
        )
    };
    assert!(verify().0, "{}", verify().1);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut checked = 0;
    for stage in [
        "import",
        "sim",
        "whitewater",
        "surface",
        "vdb",
        "ocean",
        "preview",
    ] {
        let dir = scene_dir.join(stage);
        let manifest: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
        let listed: Vec<String> = ["frames", "checkpoints", "bodies", "tables"]
            .iter()
            .filter_map(|k| manifest[k].as_array())
            .flatten()
            .map(|e| e["file"].as_str().unwrap().to_string())
            .collect();
        let on_disk: Vec<String> = files(&out, stage)
            .into_keys()
            .filter_map(|k| k.strip_prefix(&format!("{stage}/")).map(str::to_string))
            .collect();
        for f in &on_disk {
            assert!(
                f == "manifest.json" || listed.contains(f),
                "{stage}/{f} is in the folder but not in its manifest"
            );
        }
        for f in &on_disk {
            let path = dir.join(f);
            let bytes = std::fs::read(&path).unwrap();
            let at = rng.gen_range(0..bytes.len());
            let mut flipped = bytes.clone();
            flipped[at] ^= 1 << rng.gen_range(0..8);
            std::fs::write(&path, &flipped).unwrap();
            let (ok, said) = verify();
            let named = match f.as_str() {
                "manifest.json" => {
                    said.contains(&format!("{}: no readable manifest.json", dir.display()))
                }
                _ => said.contains(&format!("{}: ", path.display())),
            };
            assert!(!ok && named, "{stage}/{f} with byte {at} flipped: {said}");
            std::fs::write(&path, &bytes).unwrap();
            checked += 1;
        }
        let first = listed.iter().find(|f| !f.contains("checkpoints/")).unwrap();
        let path = dir.join(first);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
        let (ok, said) = verify();
        assert!(
            !ok && said.contains(&format!(
                "{}: has {} bytes",
                path.display(),
                bytes.len() - 1
            )),
            "{stage}/{first} cut by a byte: {said}"
        );
        std::fs::remove_file(&path).unwrap();
        let (ok, said) = verify();
        assert!(
            !ok && said.contains(&format!("{}: cannot be read", path.display())),
            "{stage}/{first} missing: {said}"
        );
        std::fs::write(&path, &bytes).unwrap();
    }
    assert!(verify().0, "{}", verify().1);
    eprintln!("verify named each of {checked} files with a byte flipped");
    assert!(checked > 300, "{checked} files flipped");
}
