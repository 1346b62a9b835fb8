//! VDB output (`hysph::io::vdb`), read back by independent readers: OpenVDB's `vdb_print` (Debian
//! libopenvdb-tools) and `pyopenvdb` under /usr/bin/python3 (Debian python3-openvdb). Both are installed by
//! `pipeline/setup.sh`; a missing reader fails the test with the package to install.

use crate::common;

use glam::Vec3A;
use hysph::io::vdb::{Compression, VdbError, VdbFile};
use serde_json::{json, Value};
use std::path::Path;
use std::process::Command;
use std::sync::Mutex;

const VOXEL: f64 = 0.01;
const ORIGIN: [f64; 3] = [0.1, -0.2, 0.3];
const HALF_WIDTH: f32 = 3.0;
/// The ball of particles: centre (world; voxel CENTRE_IJK), radius, lattice spacing, and the radius of the
/// spheres rasterised around the particles (5 voxels, so voxels within 2 voxels of a particle are "inside").
const CENTRE: [f64; 3] = [0.6, 0.3, 0.8];
const CENTRE_IJK: [i32; 3] = [50, 50, 50];
const BALL_R: f64 = 0.201;
const SPACING: f64 = 0.04;
const RASTER_R: f64 = 0.05;

/// TBB's thread limit is process-wide, so the tests that rasterise particles take turns.
static RASTER: Mutex<()> = Mutex::new(());

fn sphere_particles() -> Vec<Vec3A> {
    let d = SPACING;
    let n = (BALL_R / d).ceil() as i32;
    let mut x = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            for k in -n..=n {
                let p = [i as f64 * d, j as f64 * d, k as f64 * d];
                if (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() <= BALL_R {
                    x.push(Vec3A::new(
                        (CENTRE[0] + p[0]) as f32,
                        (CENTRE[1] + p[1]) as f32,
                        (CENTRE[2] + p[2]) as f32,
                    ));
                }
            }
        }
    }
    x
}

fn density() -> Vec<([i32; 3], f32)> {
    vec![
        ([0, 0, 0], 1000.0),
        ([1, 2, 3], 998.5),
        ([-4, 7, 100], 1012.25),
    ]
}

fn velocity() -> Vec<([i32; 3], [f32; 3])> {
    vec![
        ([0, 0, 0], [0.0, -1.5, 0.25]),
        ([10, -3, 2], [1.0, 2.0, -3.0]),
    ]
}

fn vorticity() -> Vec<([i32; 3], f32)> {
    vec![([5, 5, 5], 0.5), ([6, 5, 5], 2.75)]
}

/// The test file: a level set from the particle sphere and three grids at known voxels.
fn write_scene(path: &Path, compression: Compression) {
    let _turn = RASTER.lock().unwrap_or_else(|e| e.into_inner());
    let mut vdb = VdbFile::new(VOXEL).with_origin(ORIGIN);
    vdb.level_set_from_particles("surface", &sphere_particles(), RASTER_R, HALF_WIDTH)
        .unwrap()
        .fog("density", &density())
        .unwrap()
        .vec3("velocity", &velocity())
        .unwrap()
        .fog("vorticity", &vorticity())
        .unwrap();
    assert!(vdb.active_voxels("surface").unwrap() > 1000);
    vdb.write(path, compression).unwrap();
}

fn read_with_pyopenvdb(path: &Path, probes: &Value) -> Value {
    let out = Command::new("/usr/bin/python3")
        .arg(common::root().join("tests/helpers/read_vdb.py"))
        .arg(path)
        .arg(probes.to_string())
        .output()
        .expect("/usr/bin/python3 runs (install Debian python3: apt-get install python3-openvdb)");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("No module named 'pyopenvdb'"),
        "pyopenvdb is missing: apt-get install python3-openvdb (or run pipeline/setup.sh)"
    );
    assert!(
        out.status.success(),
        "pyopenvdb could not read {}: {stderr}",
        path.display()
    );
    serde_json::from_slice(&out.stdout).expect("reader prints JSON")
}

fn vdb_print(path: &Path) -> String {
    let out = match Command::new("vdb_print")
        .arg(path)
        .args(["-l", "-m"])
        .output()
    {
        Ok(out) => out,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            panic!(
                "vdb_print is missing: apt-get install libopenvdb-tools (or run pipeline/setup.sh)"
            )
        }
        Err(e) => panic!("vdb_print does not run: {e}"),
    };
    assert!(
        out.status.success(),
        "vdb_print could not read {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("vdb_print prints text")
}

fn grid<'a>(file: &'a Value, name: &str) -> &'a Value {
    file["grids"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["name"] == name)
        .unwrap_or_else(|| panic!("no grid {name} in {file}"))
}

fn close(a: &Value, b: f64, tol: f64) -> bool {
    (a.as_f64().unwrap() - b).abs() <= tol
}

#[test]
fn pyopenvdb_reads_names_classes_transform_and_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fluid_0001.vdb");
    write_scene(&path, Compression::Blosc);

    let c = CENTRE_IJK;
    let inside = [c[0] + 8, c[1], c[2]]; // 0.08 from the centre, on a particle
    let band = [c[0] + 25, c[1], c[2]]; // 0.25: the surface around the outermost particle
    let outside = [c[0] + 29, c[1], c[2]]; // 0.29: beyond the band (0.25 + 3 voxels)
    let ijk = |v: &[([i32; 3], f32)]| v.iter().map(|(c, _)| json!(c)).collect::<Vec<_>>();
    let mut vel_probes: Vec<Value> = velocity().iter().map(|(c, _)| json!(c)).collect();
    vel_probes.push(json!([1, 1, 1]));
    let mut density_probes = ijk(&density());
    density_probes.push(json!([2, 2, 2]));
    let probes = json!({
        "surface": [c, inside, band, outside],
        "density": density_probes,
        "velocity": vel_probes,
        "vorticity": ijk(&vorticity()),
    });
    let file = read_with_pyopenvdb(&path, &probes);

    let mut names: Vec<&str> = file["grids"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["name"].as_str().unwrap())
        .collect();
    names.sort_unstable(); // pyopenvdb lists grids by name, not in file order
    assert_eq!(names, ["density", "surface", "velocity", "vorticity"]);
    for (name, class, ty) in [
        ("surface", "level set", "float"),
        ("density", "fog volume", "float"),
        ("velocity", "unknown", "vec3s"),
        ("vorticity", "fog volume", "float"),
    ] {
        let g = grid(&file, name);
        assert_eq!(g["class"], class, "{name}");
        assert_eq!(g["type"], ty, "{name}");
        for (axis, v) in g["voxel_size"].as_array().unwrap().iter().enumerate() {
            assert!(close(v, VOXEL, 1e-12), "{name} voxel size {axis}: {v}");
        }
        for (axis, v) in g["origin"].as_array().unwrap().iter().enumerate() {
            assert!(close(v, ORIGIN[axis], 1e-12), "{name} origin {axis}: {v}");
        }
    }

    // Fog and vector grids: exactly the voxels given, background 0 elsewhere.
    for (name, voxels) in [("density", density()), ("vorticity", vorticity())] {
        let g = grid(&file, name);
        assert_eq!(g["background"], 0.0);
        assert_eq!(g["active_voxels"], voxels.len());
        for ((ijk, v), probe) in voxels.iter().zip(g["probes"].as_array().unwrap()) {
            assert_eq!(probe["ijk"], json!(ijk));
            assert_eq!(
                probe["value"].as_f64().unwrap(),
                *v as f64,
                "{name} at {ijk:?}"
            );
            assert_eq!(probe["active"], true);
        }
    }
    let off = &grid(&file, "density")["probes"][3];
    assert_eq!(
        (off["value"].as_f64(), off["active"].as_bool()),
        (Some(0.0), Some(false))
    );
    let g = grid(&file, "velocity");
    assert_eq!(g["active_voxels"], velocity().len());
    for ((ijk, v), probe) in velocity().iter().zip(g["probes"].as_array().unwrap()) {
        let got: Vec<f64> = probe["value"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_f64().unwrap())
            .collect();
        assert_eq!(got, v.map(f64::from), "velocity at {ijk:?}");
        assert_eq!(probe["active"], true);
    }
    assert_eq!(g["probes"][2]["value"], json!([0.0, 0.0, 0.0]));

    // The level set: background = half width in world units, −background near particles deep inside,
    // +background outside, and a small signed distance on the ball's surface.
    let g = grid(&file, "surface");
    let bg = HALF_WIDTH as f64 * VOXEL;
    assert!(
        close(&g["background"], bg, 1e-7),
        "background {}",
        g["background"]
    );
    let p = g["probes"].as_array().unwrap();
    assert!(close(&p[0]["value"], -bg, 1e-7), "centre {}", p[0]);
    assert!(close(&p[1]["value"], -bg, 1e-7), "inside {}", p[1]);
    assert!(
        p[2]["value"].as_f64().unwrap().abs() < 2.0 * VOXEL && p[2]["active"] == true,
        "band {}",
        p[2]
    );
    assert!(close(&p[3]["value"], bg, 1e-7), "outside {}", p[3]);
}

#[test]
fn vdb_print_lists_the_grids() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fluid_0001.vdb");
    // OpenVDB never zips level sets and fog volumes (its Archive drops ZIP for those classes); Blosc
    // applies to every grid.
    for (compression, scalar, vector) in [
        (
            Compression::Blosc,
            "blosc + active values",
            "blosc + active values",
        ),
        (Compression::Zip, "active values", "zip + active values"),
    ] {
        write_scene(&path, compression);
        let text = vdb_print(&path);
        for (name, class) in [
            ("surface", "level set"),
            ("density", "fog volume"),
            ("velocity", "unknown"),
            ("vorticity", "fog volume"),
        ] {
            let block = text
                .split("Name: ")
                .find(|b| b.starts_with(&format!("{name}\n")))
                .unwrap_or_else(|| panic!("vdb_print shows no grid {name}:\n{text}"));
            assert!(
                block.contains(&format!("class: {class}")),
                "{name} is not a {class}:\n{block}"
            );
            assert!(
                block.contains("voxel size: 0.01"),
                "{name} voxel size:\n{block}"
            );
            assert!(
                block.contains("[0.1, -0.2, 0.3, 1]"),
                "{name} origin:\n{block}"
            );
            let c = if name == "velocity" { vector } else { scalar };
            assert!(
                block.contains(&format!("file_compression: {c}\n")),
                "{compression:?} {name}:\n{block}"
            );
        }
        assert_eq!(text.matches("Name: ").count(), 4, "{text}");
    }
}

#[test]
fn rewrites_are_byte_identical_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    for compression in [Compression::Blosc, Compression::Zip] {
        let mut files = Vec::new();
        for (run, threads) in [1, 1, 2, 2].into_iter().enumerate() {
            let path = dir.path().join(format!("run{run}_{threads}.vdb"));
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| write_scene(&path, compression));
            files.push(std::fs::read(&path).unwrap());
        }
        for (i, f) in files.iter().enumerate().skip(1) {
            assert!(
                f == &files[0],
                "{compression:?}: write {i} differs from write 0"
            );
        }
    }
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[test]
fn errors_name_the_problem() {
    let mut vdb = VdbFile::new(VOXEL);
    vdb.fog("density", &density()).unwrap();
    let e = vdb.fog("density", &density()).unwrap_err();
    assert!(e.to_string().contains("already in the file"), "{e}");
    let e = vdb.fog("nan", &[([0, 0, 0], f32::NAN)]).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    let e = vdb
        .level_set_from_particles("surface", &sphere_particles(), VOXEL, HALF_WIDTH)
        .unwrap_err();
    assert!(
        matches!(e, VdbError::OpenVdb { .. }) && e.to_string().contains("1.5 voxels"),
        "{e}"
    );
    let e = VdbFile::new(-1.0).fog("density", &density()).unwrap_err();
    assert!(e.to_string().contains("voxel size"), "{e}");

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("missing/fluid_0001.vdb");
    let e = vdb.write(&path, Compression::Blosc).unwrap_err();
    assert!(e.to_string().contains("missing"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
