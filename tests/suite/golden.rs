//! Golden checksums: the BLAKE3 of every per-frame file of tests/golden/tiny.toml — particle frames, surface
//! meshes, VDB volumes, preview pictures — as the stages' manifests record them, must equal
//! tests/golden/tiny.hashes on 1 and 2 threads: the "checksum tests on cached frames" our users run. (The
//! preview's plots are left out: their text is drawn with the machine's fonts.)
//! When the physics changes on purpose, regenerate with `HYSPH_BLESS=1 cargo test --release --test suite golden::`
//! and commit the new file with the reason.

use crate::common;
use common::{hysph, run};
use std::fs;

fn frame_hashes(threads: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::root().join("tests/golden/tiny.toml");
    let o = run(hysph()
        .env("RAYON_NUM_THREADS", threads)
        .arg("run")
        .arg(&scene)
        .arg("--out")
        .arg(tmp.path()));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut lines = String::new();
    for stage in ["sim", "surface", "vdb", "preview"] {
        let manifest: serde_json::Value = serde_json::from_str(
            &fs::read_to_string(tmp.path().join(format!("tiny/{stage}/manifest.json"))).unwrap(),
        )
        .unwrap();
        for f in manifest["frames"].as_array().unwrap() {
            if f["frame"] == 0 {
                continue;
            }
            lines.push_str(&format!(
                "{stage}/{} {} {}\n",
                f["file"].as_str().unwrap(),
                f["bytes"],
                f["blake3"].as_str().unwrap()
            ));
        }
    }
    lines
}

#[test]
fn frame_checksums_match_the_golden_file() {
    let golden = common::root().join("tests/golden/tiny.hashes");
    let one = frame_hashes("1");
    if std::env::var("HYSPH_BLESS").is_ok() {
        fs::write(&golden, &one).unwrap();
    }
    let expected =
        fs::read_to_string(&golden).expect("tests/golden/tiny.hashes (HYSPH_BLESS=1 makes it)");
    assert_eq!(one.lines().count(), 4 * 7);
    assert_eq!(
        one, expected,
        "1 thread: frames differ from the golden checksums"
    );
    assert_eq!(
        frame_hashes("2"),
        expected,
        "2 threads: frames differ from the golden checksums"
    );
}
