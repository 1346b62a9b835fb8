//! `hysph bench` as a user runs it: the solver bench's children run on the thread count asked for, the
//! SPlisHSPlasH peer (pipeline/peers/setup.sh, which the test command's setup runs) runs the same dam break in
//! the same bench and lands in the report next to ours; the reconstruction bench answers to its old name
//! too.

use crate::common;
use common::{hysph, root, run};
use std::fs;

#[test]
fn bench_runs_its_solvers_on_the_thread_count_asked_for() {
    let tmp = tempfile::tempdir().unwrap();
    let report = tmp.path().join("benchmarks.md");
    let o = run(hysph()
        .current_dir(root())
        .env_remove("RAYON_NUM_THREADS")
        .args([
            "--threads",
            "1",
            "bench",
            "--scene",
            "assets/scenes/dam_break_12k.toml",
        ])
        .args(["--end-time", "0.02", "--solvers", "hysph,dfsph", "--report"])
        .arg(&report));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = fs::read_to_string(&report).unwrap();
    // The bench succeeds only if every child reports the count it was given (they used to take all
    // cores), and the header gives that count.
    assert!(md.contains(" cores, 1 worker threads."), "{md}");
}

#[test]
fn the_splishsplash_peer_runs_the_same_dam_break_in_the_same_bench() {
    let tmp = tempfile::tempdir().unwrap();
    let report = tmp.path().join("benchmarks.md");
    let o = run(hysph()
        .current_dir(root())
        .args([
            "bench",
            "--scene",
            "assets/scenes/dam_break_12k.toml",
            "--end-time",
            "0.1",
        ])
        .args(["--solvers", "hysph", "--peer", "splishsplash", "--out"])
        .arg(tmp.path().join("out"))
        .arg("--report")
        .arg(&report));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{}\n{stdout}",
        String::from_utf8_lossy(&o.stderr)
    );
    let md = fs::read_to_string(&report).unwrap();
    // The bench's own `time_step = "cfl"` (SPlisHSPlasH's step rule) is said in the header, not taken for
    // a user override: the scene keeps its section.
    assert!(
        md.contains("<!-- bench:solvers-dam_break_12k -->")
            && md.contains("(`time_step = \"cfl\"`)"),
        "{md}"
    );
    assert!(!md.contains("Overrides for every run"), "{md}");
    let row = md
        .lines()
        .find(|l| l.starts_with("| SPlisHSPlasH"))
        .unwrap_or_else(|| panic!("no peer row in\n{md}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    // The same fluid block: 23³ particles on its lattice as on ours.
    assert_eq!(cells[2], "12167", "{row}");
    let steps: usize = cells[3].parse().unwrap();
    assert!(steps >= 20, "0.1 s at Δt ≤ 5 ms: {row}");
    // It converges: a scene mapped wrongly into its terms (another particle volume, walls it does not
    // see) leaves its density solve at the iteration limit we give it, 100.
    let iterations: f64 = cells[5].parse().unwrap();
    assert!(
        iterations < 50.0,
        "its density solve converges well below its limit of 100: {row}"
    );
    // Its actual density error, on our measure from its density field: converged water, compressed a
    // little (a dam break's first 0.1 s: 0.0055 % measured); a field read wrongly (its reserved capacity, another
    // element type, another ρ_0) gives 0 or a large error.
    let error: f64 = cells[8].parse().unwrap();
    assert!(
        error > 0.0 && error < 0.1,
        "its actual average density error {error} % is not that of converged water: {row}"
    );
    // Its fluid neighbours: 23³ particles on a 2r lattice with h = 4r have about 25 (32 inside, fewer at
    // the faces); our own row of the same run is within 20 % of it.
    let neighbours: f64 = cells[7].parse().unwrap();
    let ours_row = md
        .lines()
        .find(|l| l.starts_with("| hysph"))
        .unwrap_or_else(|| panic!("no hysph row in\n{md}"));
    let ours: f64 = ours_row
        .split('|')
        .map(str::trim)
        .nth(7)
        .unwrap()
        .split(['(', ')'])
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (15.0..35.0).contains(&neighbours) && (neighbours / ours - 1.0).abs() < 0.2,
        "its {neighbours} fluid neighbours against our {ours}: {row}\n{ours_row}"
    );
    assert!(stdout.contains("ratio hysph/SPlisHSPlasH: "), "{stdout}");
}

#[test]
fn the_peer_refuses_a_scene_beyond_boxes_before_running_anything() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("dome.toml");
    fs::write(
        &scene,
        "[simulation]\nparticle_radius = 0.05\nend_time = 0.05\n\
         [container]\nmin = [-1, 0, -1]\nmax = [1, 2, 1]\n\
         [[fluid]]\nmin = [-0.9, 0.1, -0.9]\nmax = [-0.2, 0.8, 0.9]\n\
         [[hemisphere]]\ncenter = [0.5, 0, 0]\nradius = 0.3\n",
    )
    .unwrap();
    let report = tmp.path().join("benchmarks.md");
    let o = run(hysph()
        .current_dir(root())
        .arg("bench")
        .arg("--scene")
        .arg(&scene)
        .args(["--solvers", "hysph", "--peer", "splishsplash", "--out"])
        .arg(tmp.path().join("out"))
        .arg("--report")
        .arg(&report));
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("dome.toml") && err.contains("`hemisphere`"),
        "{err}"
    );
    assert!(!err.contains("with hysph for"), "no solver ran: {err}");
    assert!(!report.exists());
}

/// `hysph bench reconstruct` reconstructs the scene's own frame at the time asked for (0.1 s: frame 3 at
/// 20 fps) with each of our methods; its earlier name `surface` still runs it and says the new name on
/// stderr.
#[test]
fn the_reconstruction_bench_runs_under_its_name_and_its_earlier_one() {
    let tmp = tempfile::tempdir().unwrap();
    for (kind, note) in [
        ("reconstruct", None),
        (
            "surface",
            Some("note: `hysph bench surface` is now `hysph bench reconstruct`"),
        ),
    ] {
        let o = run(hysph()
            .current_dir(root())
            .args(["bench", kind, "--scene", "tests/golden/tiny.toml"])
            .args(["--end-time", "0.1", "--report", "-", "--out"])
            .arg(tmp.path().join(kind)));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{kind}: {err}");
        let notes: Vec<&str> = err.lines().filter(|l| l.starts_with("note:")).collect();
        assert_eq!(notes, note.as_slice(), "{kind}: {err}");
        let said = String::from_utf8_lossy(&o.stdout);
        assert!(
            said.contains("tiny/sim/frame_0003.ply (t = 0.1 s, 210 particles) isotropic: "),
            "{kind}: {said}"
        );
    }
}
