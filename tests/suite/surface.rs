//! The surface stage end to end: meshes an outside reader accepts (closed, triangles, normals), the same
//! bytes on 1 and 2 threads, frame ranges from concurrent processes merged into one manifest, cache keys
//! that re-run only what a change touches, and corrupted meshes named and re-made.

use crate::common;
use common::{hysph, root, run};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;

/// tiny.toml for 0.3 s at 20 fps: 7 frames.
fn tiny() -> PathBuf {
    root().join("tests/golden/tiny.toml")
}

fn stage(cmd: &str, out: &Path, extra: &[&str]) -> Output {
    let o = run(hysph()
        .arg(cmd)
        .arg(tiny())
        .arg("--out")
        .arg(out)
        .args(extra));
    assert!(
        o.status.success(),
        "{cmd} {extra:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn meshes(dir: &Path) -> Vec<(String, Vec<u8>)> {
    common::ply_files(dir)
}

#[test]
fn run_makes_closed_meshes_that_plyfile_reads() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    stage("run", &out, &[]);
    let dir = out.join("tiny/surface");
    assert_eq!(meshes(&dir).len(), 7);
    for frame in [1, 7] {
        let m = common::read_mesh_outside(&dir.join(format!("surface_{frame:04}.ply")));
        assert_eq!(m["format"], "format binary_little_endian 1.0");
        assert_eq!(
            m["properties"],
            serde_json::json!(["x", "y", "z", "nx", "ny", "nz"])
        );
        assert_eq!(m["triangles_only"], true);
        assert!(m["faces"].as_u64().unwrap() > 1000, "{m}");
        // Closed: every edge shared by exactly two triangles.
        assert_eq!(m["bad_edges"], 0, "frame {frame}: {m}");
        // At t = 0 the water is a block of particles, each standing for (2r)³; the mesh's volume is that
        // less what the rounded edges and corners of a small block cut off (the closed-ball test in
        // src/surface holds the 3 % bound).
        if frame == 1 {
            let v = m["volume"].as_f64().unwrap();
            let n = common::read_ply_outside(&out.join("tiny/sim/frame_0001.ply"))["count"]
                .as_f64()
                .unwrap();
            let particles = n * 0.05f64.powi(3);
            eprintln!("frame 1: mesh volume {v:.5} m³, particles' {particles:.5} m³");
            assert!(
                (v / particles - 1.0).abs() < 0.1,
                "volume {v} vs {particles}"
            );
        }
    }
}

#[test]
fn meshes_are_identical_on_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    stage("surface", &a, &["--threads", "1"]);
    stage("surface", &b, &["--threads", "2"]);
    let (ma, mb) = (
        meshes(&a.join("tiny/surface")),
        meshes(&b.join("tiny/surface")),
    );
    assert_eq!(ma.len(), 7);
    assert!(ma == mb, "surface meshes differ between 1 and 2 threads");
}

#[test]
fn concurrent_disjoint_ranges_fill_one_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    stage("sim", &out, &[]);
    let children: Vec<_> = ["1-2", "3-4", "5-7"]
        .iter()
        .map(|r| {
            hysph()
                .arg("surface")
                .arg(tiny())
                .arg("--out")
                .arg(&out)
                .args(["--frames", r, "--threads", "1"])
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let m: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("tiny/surface/manifest.json")).unwrap())
            .unwrap();
    let frames: Vec<u64> = m["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["frame"].as_u64().unwrap())
        .collect();
    assert_eq!(frames, [1, 2, 3, 4, 5, 6, 7]);
    assert_eq!(m["complete"], true);
    let v = run(hysph().arg("verify").arg(&out));
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stdout));
    // The same meshes as one process making them all.
    let single = tmp.path().join("single");
    stage("surface", &single, &[]);
    assert!(meshes(&out.join("tiny/surface")) == meshes(&single.join("tiny/surface")));
    // A range past the end is refused.
    let o = run(hysph()
        .arg("surface")
        .arg(tiny())
        .arg("--out")
        .arg(&out)
        .args(["--frames", "6-9"]));
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("the scene has frames 1-7"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn a_surface_change_reruns_only_the_surface_and_bad_meshes_are_remade() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    stage("run", &out, &[]);
    let mtime = |p: &Path| fs::metadata(p).unwrap().modified().unwrap();
    let frame = out.join("tiny/sim/frame_0003.ply");
    let simulated = mtime(&frame);
    let before = meshes(&out.join("tiny/surface"));

    // A reconstruction parameter: the simulation comes from the cache, the meshes are made again.
    let o = stage("run", &out, &["--set", "surface.cube_size=0.75"]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("7 from the cache)") && said.contains("(7 made, 0 from the cache)"),
        "{said}"
    );
    assert_eq!(mtime(&frame), simulated, "the simulation ran again");
    assert_ne!(meshes(&out.join("tiny/surface")), before);
    let kept = fs::read_dir(out.join("tiny"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("surface@")
        })
        .count();
    assert_eq!(kept, 1, "the previous meshes are kept aside");

    // Back to the defaults, then a byte flipped in a mesh: verify names it, run re-makes only it.
    stage("run", &out, &[]);
    let mesh = out.join("tiny/surface/surface_0004.ply");
    let mut bytes = fs::read(&mesh).unwrap();
    let n = bytes.len();
    bytes[n - 5] ^= 0x40;
    fs::write(&mesh, &bytes).unwrap();
    let v = run(hysph().arg("verify").arg(&out));
    assert!(!v.status.success());
    assert!(String::from_utf8_lossy(&v.stdout).contains("surface_0004.ply"));
    let o = stage("surface", &out, &[]);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("(1 made, 6 from the cache)"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(
        meshes(&out.join("tiny/surface")) == before,
        "the re-made mesh differs"
    );

    // Gravity: simulation and surface both run again.
    let o = stage("run", &out, &["--set", "simulation.gravity=[0, -5, 0]"]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains("(0 from the cache)") && said.contains("(7 made, 0 from the cache)"),
        "{said}"
    );
}

#[test]
fn obj_on_request_holds_the_same_mesh() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    stage(
        "surface",
        &out,
        &["--set", "surface.obj=true", "--frames", "2"],
    );
    let dir = out.join("tiny/surface");
    let obj = fs::read_to_string(dir.join("surface_0002.obj")).unwrap();
    let count = |prefix: &str| obj.lines().filter(|l| l.starts_with(prefix)).count();
    let ply = common::read_mesh_outside(&dir.join("surface_0002.ply"));
    assert_eq!(count("v ") as u64, ply["vertices"].as_u64().unwrap());
    assert_eq!(count("vn ") as u64, ply["vertices"].as_u64().unwrap());
    assert_eq!(count("f ") as u64, ply["faces"].as_u64().unwrap());
    // Both files are in the manifest.
    let m = fs::read_to_string(dir.join("manifest.json")).unwrap();
    assert!(m.contains("surface_0002.obj") && m.contains("surface_0002.ply"));
}

/// The still pool (assets/scenes/still_pool.toml, 0.5 × 0.5 m, 0.2 m deep at r = 0.01 m) after 1.5 s: the
/// default surface's top face, 10 r from the walls, is a mirror (mean tilt of the upward normals ≤ 1°,
/// height spread ≤ 0.05 r) and the closed mesh holds the particles' volume within 2 %. The isotropic
/// kernels with Taubin smoothing (the surface before anisotropic kernels) are printed beside it.
#[test]
fn the_still_pool_is_a_mirror() {
    use hysph::surface::{quality, reconstruct, Method, Parameters};
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let scene = root().join("assets/scenes/still_pool.toml");
    let o = run(hysph().arg("sim").arg(&scene).arg("--out").arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let loaded = hysph::scene::load(&scene, &[]).unwrap();
    let pool = hysph::lab::surface::pool_of(&loaded.scene).expect("a pool");
    let r = loaded.scene.simulation.particle_radius as f32;
    let frame = hysph::io::ply::read_particles(&out.join("still_pool/sim/frame_0031.ply")).unwrap();
    let measure = |p: &Parameters| {
        let mesh = reconstruct(&frame.x, r, p);
        let f = quality::flatness(&mesh, &pool).expect("a top face");
        let v = quality::volume_ratio(&mesh, frame.x.len(), r);
        eprintln!(
            "{:?}, weighted smoothing {}: tilt {:.2}°, height std {:.3} r over {} vertices, volume ratio {v:.4}",
            p.method,
            p.smoothing_weights,
            f.mean_tilt_deg,
            f.height_std / r as f64,
            f.vertices
        );
        (f, v)
    };
    measure(&Parameters {
        method: Method::Isotropic,
        smoothing_weights: false,
        smoothing_iterations: 5,
        ..Default::default()
    });
    let (f, v) = measure(&Parameters::default());
    assert!(f.vertices > 1000, "{f:?}");
    assert!(f.mean_tilt_deg <= 1.0, "mean tilt {:.2}°", f.mean_tilt_deg);
    assert!(
        f.height_std <= 0.05 * r as f64,
        "height std {:.3} r",
        f.height_std / r as f64
    );
    assert!((v - 1.0).abs() < 0.02, "volume ratio {v}");
}

/// `[surface] method` re-makes the meshes and the VDB volumes, whose grids come from the same kernels,
/// and takes the simulation and the previews from the cache.
#[test]
fn a_method_change_remakes_the_meshes_and_volumes_only() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    stage("run", &out, &[]);
    let before = meshes(&out.join("tiny/surface"));
    let o = stage("run", &out, &["--set", "surface.method=isotropic"]);
    let said = String::from_utf8_lossy(&o.stdout).into_owned();
    let line = |stage: &str| {
        said.lines()
            .find(|l| l.contains(stage) && l.contains("from the cache)"))
            .unwrap_or_else(|| panic!("no summary of {stage} in:\n{said}"))
            .to_string()
    };
    assert!(line("tiny/sim").contains("7 from the cache)"), "{said}");
    assert!(
        line("surface:").contains("(7 made, 0 from the cache)"),
        "{said}"
    );
    assert!(
        line("vdb:").contains("(7 made, 0 from the cache)"),
        "{said}"
    );
    assert!(
        line("preview:").contains("(0 made, 7 from the cache)"),
        "{said}"
    );
    assert_ne!(meshes(&out.join("tiny/surface")), before);
}
