//! `hysph batch`: a jobs file expands into every combination of its varied keys, each variant runs into its
//! own cache folder, and a second run serves them all from the cache.

use crate::common;
use common::{hysph, run};
use std::fs;

#[test]
fn a_sweep_runs_every_variant_once() {
    let tmp = tempfile::tempdir().unwrap();
    let golden = common::root().join("tests/golden/tiny.toml");
    let jobs = tmp.path().join("jobs.toml");
    fs::write(
        &jobs,
        format!(
            r#"
out = "cache"
[[job]]
scene = "{}"
set = ["simulation.end_time=0.1"]
[job.vary]
"simulation.solver" = ["hysph", "dfsph"]
"simulation.viscosity" = [0.0, 0.01]
"#,
            golden.display()
        ),
    )
    .unwrap();
    let o = run(hysph().arg("batch").arg(&jobs));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut dirs: Vec<String> = fs::read_dir(tmp.path().join("cache"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    dirs.sort();
    assert_eq!(
        dirs,
        [
            "tiny-solver_dfsph-viscosity_0.0",
            "tiny-solver_dfsph-viscosity_0.01",
            "tiny-solver_hysph-viscosity_0.0",
            "tiny-solver_hysph-viscosity_0.01"
        ]
    );
    let resolved = fs::read_to_string(
        tmp.path()
            .join("cache/tiny-solver_dfsph-viscosity_0.01/scene.resolved.toml"),
    )
    .unwrap();
    assert!(
        resolved.contains("solver = \"dfsph\"")
            && resolved.contains("viscosity = 0.01")
            && resolved.contains("end_time = 0.1")
    );
    let again = run(hysph().arg("batch").arg(&jobs));
    assert_eq!(
        String::from_utf8_lossy(&again.stdout)
            .matches("0 steps, 3 frames (3 from the cache)")
            .count(),
        4
    );
    assert!(run(hysph().arg("verify").arg(tmp.path().join("cache")))
        .status
        .success());
}

#[test]
fn bad_jobs_files_are_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let jobs = tmp.path().join("jobs.toml");
    let check = |text: &str, needles: &[&str]| {
        fs::write(&jobs, text).unwrap();
        let o = run(hysph().arg("batch").arg(&jobs));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        for n in needles {
            assert!(err.contains(n), "{n:?} not in: {err}");
        }
        assert!(!tmp.path().join("out").exists());
    };
    check(
        "[[job]]\nscene = \"missing.toml\"\n",
        &["jobs.toml", "job[0]", "missing.toml", "cannot read"],
    );
    check(
        "[[job]]\nsceen = \"a.toml\"\n",
        &["jobs.toml:2:", "unknown field `sceen`"],
    );
    let golden = common::root().join("tests/golden/tiny.toml");
    check(
        &format!(
            "[[job]]\nscene = \"{}\"\n[job.vary]\n\"simulation.solver\" = [\"hysph\", \"sphx\"]\n",
            golden.display()
        ),
        &["job[0]", "sphx"],
    );
}
