//! The command line as a user meets it: frames byte-identical on 1 and 2 threads and across re-runs, read
//! back by an independent PLY reader, frames landing on frame times, and every bad input rejected with a
//! clear error, a non-zero exit and nothing written.

use crate::common::{self, SMALL_DAM_BREAK as SMALL};
use common::{hysph, run, write_scene};
use std::fs;
use std::path::Path;

fn frames(dir: &Path) -> Vec<(String, Vec<u8>)> {
    common::ply_files(dir)
}

fn sim(scene: &Path, out: &Path, threads: &str, solver: &str) {
    let o = run(hysph()
        .env("RAYON_NUM_THREADS", threads)
        .args(["sim"])
        .arg(scene)
        .arg("--out")
        .arg(out)
        .args(["--set", &format!("simulation.solver={solver}")]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn frames_are_deterministic_on_any_thread_count_and_rerun() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), SMALL);
    for solver in ["hysph", "dfsph"] {
        let (a, b, c) = (
            tmp.path().join(format!("{solver}1")),
            tmp.path().join(format!("{solver}2")),
            tmp.path().join(format!("{solver}r")),
        );
        sim(&scene, &a, "1", solver);
        sim(&scene, &b, "2", solver);
        sim(&scene, &c, "2", solver);
        let fa = frames(&a.join("small/sim"));
        assert_eq!(fa.len(), 7, "t = 0, 1/30, …, 0.2 s");
        assert_eq!(fa, frames(&b.join("small/sim")), "{solver}: 1 vs 2 threads");
        assert_eq!(fa, frames(&c.join("small/sim")), "{solver}: re-run");
        // Particles moved: the frames are not all the same.
        assert_ne!(fa[0].1, fa[6].1);
    }
}

#[test]
fn frames_read_back_by_plyfile_and_land_on_frame_times() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), SMALL);
    let out = tmp.path().join("out");
    sim(&scene, &out, "2", "hysph");
    let sim = out.join("small/sim");
    let loaded = common::scene(SMALL, &[]);
    let mut initial = common::settled(&loaded);
    let density = initial.current_density();

    let first = common::read_ply_outside(&sim.join("frame_0001.ply"));
    assert_eq!(first["format"], "format binary_little_endian 1.0");
    let props: Vec<(String, String)> = serde_json::from_value(first["properties"].clone()).unwrap();
    let names: Vec<&str> = props.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["x", "y", "z", "vx", "vy", "vz", "density"]);
    assert!(
        props.iter().all(|(_, t)| t == "f4"),
        "all float32: {props:?}"
    );
    assert_eq!(first["count"], 729);
    // Frame 1 is t = 0: the settled particles at rest, in scene order, with the densities the solver
    // computes there (at most 1 % above ρ_0).
    let rows: Vec<Vec<f64>> = serde_json::from_value(first["rows"].clone()).unwrap();
    for ((row, x), rho) in rows.iter().zip(&initial.fluid.x).zip(&density) {
        assert_eq!(
            [row[0] as f32, row[1] as f32, row[2] as f32],
            [x.x, x.y, x.z]
        );
        assert_eq!(&row[3..6], &[0.0, 0.0, 0.0]);
        assert_eq!(row[6] as f32, *rho);
        assert!(row[6] < 1010.0, "density {}", row[6]);
    }
    let last = common::read_ply_outside(&sim.join("frame_0007.ply"));
    let rows: Vec<Vec<f64>> = serde_json::from_value(last["rows"].clone()).unwrap();
    let fallen = rows.iter().map(|r| r[4]).fold(0.0f64, f64::min);
    assert!(
        fallen < -0.5,
        "water is moving by t = 0.2 s (min vy {fallen})"
    );

    // stats.csv holds every step; steps end exactly on each frame time (F − 1)/30.
    let stats = fs::read_to_string(sim.join("stats.csv")).unwrap();
    let mut lines = stats.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert!(header.contains(&"avg_density_error_pct") && header.contains(&"density_iterations"));
    let times: Vec<f64> = lines
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    for f in 1..7 {
        let t = f as f64 / 30.0;
        assert!(
            times.iter().any(|&s| (s - t).abs() < 1e-6),
            "no step ends at frame time {t}"
        );
    }
    let resolved = fs::read_to_string(out.join("small/scene.resolved.toml")).unwrap();
    assert!(resolved.contains("support_factor = 4.0") && resolved.contains("solver = \"hysph\""));
}

/// Runs `sim` on `text` (plus `sets`) and expects a failure whose message contains every `needle`.
fn rejects(text: Option<&str>, sets: &[&str], needles: &[&str]) {
    crate::common::assert_rejected("sim", text, sets, needles);
}

#[test]
fn bad_inputs_are_rejected_with_clear_errors() {
    rejects(
        Some(SMALL),
        &["simulation.particle_radius=0"],
        &["particle_radius", "> 0"],
    );
    rejects(
        Some(SMALL),
        &["simulation.particle_radius=-0.01"],
        &["particle_radius", "> 0"],
    );
    let negative = SMALL.replace("particle_radius = 0.02", "particle_radius = -0.02");
    rejects(
        Some(&negative),
        &[],
        &["scene.toml:4:", "simulation.particle_radius", "> 0"],
    );
    let outside = SMALL.replace("min = [-0.5, 0.0, -0.2]", "min = [-0.7, 0.0, -0.2]");
    rejects(
        Some(&outside),
        &[],
        &["scene.toml:", "fluid[0].min", "inside the container"],
    );
    let none: String = SMALL
        .lines()
        .take_while(|l| !l.starts_with("[[fluid]]"))
        .collect::<Vec<_>>()
        .join("\n");
    rejects(Some(&none), &[], &["no fluid"]);
    rejects(
        Some(SMALL),
        &["simulation.solver=sphx"],
        &["sphx", "hysph", "dfsph", "wcsph"],
    );
    let solver = SMALL.replace("end_time = 0.2", "end_time = 0.2\nsolver = \"pcisph\"");
    rejects(
        Some(&solver),
        &[],
        &["scene.toml:6:", "pcisph", "expected one of"],
    );
    rejects(
        Some(SMALL),
        &["simulation.end_time=nan"],
        &["end_time", "finite"],
    );
    let inf = SMALL.replace("max = [0.5, 0.8, 0.25]", "max = [inf, 0.8, 0.25]");
    rejects(Some(&inf), &[], &["scene.toml:", "container", "finite"]);
    let unknown = SMALL.replace("fps = 30.0", "fps = 30.0\nvisocity = 0.1");
    rejects(
        Some(&unknown),
        &[],
        &["scene.toml:7:", "unknown field `visocity`"],
    );
    rejects(
        Some(SMALL),
        &["simulation.fsp=3"],
        &["--set", "unknown field `fsp`"],
    );
    rejects(
        Some(SMALL),
        &["simulation.end_time"],
        &["--set", "KEY=VALUE"],
    );
    rejects(Some("this is [not toml"), &[], &["scene.toml:1:"]);
    rejects(None, &[], &["missing.toml", "cannot read"]);
}

#[test]
fn a_blow_up_stops_with_step_time_and_particle_and_keeps_earlier_frames() {
    let tmp = tempfile::tempdir().unwrap();
    // Water thrown at 1000 m/s with a fixed 1 ms step leaves the tank in the first step after frame 1.
    let fast = SMALL.replace(
        "max = [-0.1, 0.4, 0.2]",
        "max = [-0.1, 0.4, 0.2]\nvelocity = [1000.0, 0.0, 0.0]",
    );
    let scene = write_scene(tmp.path(), &fast);
    let out = tmp.path().join("out");
    let o = run(hysph().arg("sim").arg(&scene).arg("--out").arg(&out).args([
        "--set",
        "simulation.dt_min=0.001",
        "--set",
        "simulation.dt_max=0.001",
    ]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("step 1,")
            && err.contains("t = 0.001")
            && err.contains("fluid particle")
            && err.contains("left the container"),
        "{err}"
    );
    let first = out.join("small/sim/frame_0001.ply");
    assert_eq!(
        common::read_ply_outside(&first)["count"],
        729,
        "frame 1 stays valid"
    );
    assert!(!out.join("small/sim/frame_0002.ply").exists());
    let stats = fs::read_to_string(out.join("small/sim/stats.csv")).unwrap();
    assert_eq!(
        stats.lines().count(),
        1,
        "only the header: no step completed"
    );
}

#[test]
fn check_prints_the_resolved_scene_with_overrides() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), SMALL);
    let o = run(hysph().arg("check").arg(&scene).args([
        "--set",
        "simulation.solver=dfsph",
        "--set",
        "fluid[0].velocity=[1, 0, 0]",
    ]));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    assert!(
        text.contains("solver = \"dfsph\"") && text.contains("velocity = [1.0, 0.0, 0.0]"),
        "{text}"
    );
    assert!(
        o.stderr.is_empty(),
        "no warning for plain water: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let help = run(hysph().arg("--help"));
    let help = String::from_utf8_lossy(&help.stdout);
    let listed: Vec<&str> = help
        .lines()
        .filter_map(|l| l.strip_prefix("  ")?.split_whitespace().next())
        .collect();
    for sub in [
        "run", "import", "sim", "surface", "vdb", "preview", "check", "bench",
    ] {
        assert!(listed.contains(&sub), "--help lists {sub}: {help}");
    }
    for old in ["simulate", "reconstruct", "export"] {
        assert!(
            !listed.contains(&old),
            "--help lists the old name {old}: {help}"
        );
    }
}

/// The stage commands' earlier names still run their stage and say the new name, in one line on stderr;
/// the new names say nothing of the kind.
#[test]
fn the_old_stage_command_names_still_work_and_name_the_new_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::root().join("tests/golden/tiny.toml");
    let stage = |name: &str, out: &str| {
        let o = run(hysph()
            .arg(name)
            .arg(&scene)
            .arg("--out")
            .arg(tmp.path().join(out)));
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{name}: {err}");
        (String::from_utf8_lossy(&o.stdout).into_owned(), err)
    };
    for (old, new, folder) in [
        ("simulate", "sim", "sim"),
        ("reconstruct", "surface", "surface"),
        ("export", "vdb", "vdb"),
    ] {
        let (said, err) = stage(old, "old");
        let note = format!("note: `hysph {old}` is now `hysph {new}`");
        let notes: Vec<&str> = err.lines().filter(|l| l.starts_with("note:")).collect();
        assert_eq!(notes, [note.as_str()], "{old}: {err}");
        assert!(
            said.contains(&format!("tiny/{folder}")),
            "{old} ran the {folder} stage: {said}"
        );
        let (said_new, err) = stage(new, "new");
        assert!(!err.contains("note:"), "{new}: {err}");
        assert!(said_new.contains(&format!("tiny/{folder}")), "{said_new}");
    }
    for (old, new) in [
        ("simulate", "sim"),
        ("reconstruct", "surface"),
        ("export", "vdb"),
    ] {
        let o = run(hysph().args([old, "--help"]));
        assert!(o.status.success());
        assert!(
            String::from_utf8_lossy(&o.stdout).contains(&format!("earlier name of `{new}`")),
            "{old} --help"
        );
    }
    // The same files under either name: each stage's manifest lists the same frame files and hashes.
    let hashes = |run: &str, folder: &str| -> Vec<String> {
        let path = tmp
            .path()
            .join(run)
            .join("tiny")
            .join(folder)
            .join("manifest.json");
        let m: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap();
        let frames = m["frames"].as_array().unwrap();
        frames
            .iter()
            .map(|f| format!("{} {}", f["file"], f["blake3"]))
            .collect()
    };
    for folder in ["sim", "surface", "vdb"] {
        let old = hashes("old", folder);
        assert!(!old.is_empty(), "{folder}");
        assert_eq!(old, hashes("new", folder), "{folder}");
    }
}

#[test]
fn clean_takes_the_stage_names() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = run(hysph()
        .arg("import")
        .arg(common::root().join("tests/golden/tiny.toml"))
        .arg("--out")
        .arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for stage in [
        "import",
        "sim",
        "whitewater",
        "surface",
        "vdb",
        "preview",
        "ocean",
    ] {
        let o = run(hysph().arg("clean").arg(&out).args(["--stage", stage]));
        assert!(
            o.status.success(),
            "{stage}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(!out.join("tiny/import").exists());
    let o = run(hysph().arg("clean").arg(&out).args(["--stage", "simulate"]));
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("unknown stage `simulate`; stages: import, sim, whitewater, surface, vdb, preview, ocean"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The paper's micropolar form is valid input but gains energy: check (and sim, run) say so on
/// stderr, naming the file and keys, and still succeed; the default (adjoint) and conservative forms get
/// no warning.
#[test]
fn the_energy_gaining_micropolar_form_is_warned_about() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), SMALL);
    let o = run(hysph().arg("check").arg(&scene).args([
        "--set",
        "simulation.turbulence=micropolar",
        "--set",
        "simulation.micropolar_form=paper",
    ]));
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in [
        "warning:",
        scene.to_str().unwrap(),
        "micropolar_form = \"paper\"",
        "adds energy",
        "docs/turbulence.md",
    ] {
        assert!(err.contains(needle), "{needle:?} in {err}");
    }
    for form in [None, Some("simulation.micropolar_form=conservative")] {
        let mut cmd = hysph();
        cmd.arg("check")
            .arg(&scene)
            .args(["--set", "simulation.turbulence=micropolar"]);
        if let Some(f) = form {
            cmd.args(["--set", f]);
        }
        let o = run(&mut cmd);
        assert!(o.status.success() && o.stderr.is_empty(), "{form:?}");
    }
}

#[test]
fn json_log_has_one_object_per_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), SMALL);
    let o = run(hysph()
        .args(["--log-format", "json", "run"])
        .arg(&scene)
        .arg("--out")
        .arg(tmp.path().join("out")));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("every line is JSON"))
        .collect();
    // Per stage: 7 frames and its summary (sim, then the per-frame stages).
    assert_eq!(lines.len(), 32);
    for (i, l) in lines[..7].iter().enumerate() {
        assert_eq!(l["stage"], "sim");
        assert_eq!(l["frame"], i + 1);
        assert_eq!(l["frames"], 7);
        assert!(l["dt_ms"].as_f64().unwrap() >= 0.0 && l["density_iterations"].is_number());
    }
    assert!(lines[7]["done"].as_str().unwrap().contains("7 frames"));
    for (k, stage) in ["surface", "vdb", "preview"].iter().enumerate() {
        let group = &lines[8 * (k + 1)..8 * (k + 2)];
        for (i, l) in group[..7].iter().enumerate() {
            assert_eq!(l["stage"], *stage);
            assert_eq!(l["frame"], i + 1);
            assert_eq!(l["of"], 7);
            assert_eq!(l["cached"], false);
        }
        assert_eq!(group[7]["stage"], *stage);
        assert!(group[7]["done"].as_str().unwrap().contains("7 made"));
    }
}

#[test]
fn the_import_stage_runs_alone_and_comes_from_the_cache() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let import = || {
        let o = run(hysph()
            .arg("import")
            .arg(common::root().join("tests/golden/tiny.toml"))
            .arg("--out")
            .arg(&out));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    assert!(import().contains("(made)"));
    assert!(import().contains("(from the cache)"));
    let st = run(hysph().arg("status").arg(&out));
    let text = String::from_utf8_lossy(&st.stdout);
    assert!(
        text.contains("import     cached, valid: 2/2 files") && text.contains("sim        missing"),
        "{text}"
    );
}

/// A value f32 cannot hold is an error at its key's line (or of its `--set`), not an infinite density.
#[test]
fn a_value_beyond_f32_names_its_key() {
    use hysph::scene::parse;
    use hysph::sph::SimConfig;
    const SCENE: &str = "[simulation]\nrest_density = 1e300\n[container]\nmin = [0.0, 0.0, 0.0]\n\
                         max = [1.0, 1.0, 1.0]\n[[fluid]]\nmin = [0.0, 0.0, 0.0]\nmax = [0.5, 0.5, 0.5]\n";
    let e = parse(SCENE, "t.toml", Path::new("t.toml"), &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("t.toml:2:1: simulation.rest_density: 1e300 is too large"),
        "{e}"
    );
    let fine = SCENE.replace("1e300", "1000.0");
    let set = ["simulation.rest_density=1e300".to_string()];
    let e = parse(&fine, "t.toml", Path::new("t.toml"), &set)
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("--set simulation.rest_density=1e300: simulation.rest_density: 1e300"),
        "{e}"
    );
    let ls = parse(&fine, "t.toml", Path::new("t.toml"), &[]).unwrap();
    assert_eq!(SimConfig::try_from(&ls).unwrap().rest_density, 1000.0);
}

/// `hysph check` warns (and does not refuse) when a scene's wave is too coarse to cross its tank losing
/// less than 5 % of its height: the zone flume, 5 spacings per wave height (docs/waves.md, "Resolution").
#[test]
fn a_coarse_wave_is_warned_about_not_refused() {
    let scene = common::root().join("assets/scenes/zone_flume.toml");
    let o = run(hysph().arg("check").arg(&scene));
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    for needle in [
        "warning:",
        "relaxation_zone[0].target",
        "5.0 particle spacings high",
        "per wavelength",
        "docs/waves.md",
    ] {
        assert!(err.contains(needle), "{needle:?} in {err}");
    }
}
