//! The vdb stage end to end: `hysph vdb` writes one VDB per frame that Debian's pyopenvdb (an outside
//! reader) opens with the four grids of docs/vdb.md — names, classes, voxel size — and the values our sampler
//! computed at known voxels; the files are byte-identical on 1 and 2 threads.

use crate::common;
use common::{hysph, root, run};
use hysph::surface::volume::{self, VolumeSettings};
use serde_json::{json, Value};
use std::fs;
use std::path::Path;
use std::process::Command;

fn export(out: &Path, threads: &str) {
    let o = run(hysph()
        .arg("vdb")
        .arg(root().join("tests/golden/tiny.toml"))
        .arg("--out")
        .arg(out)
        .args(["--threads", threads]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn read_vdb_outside(path: &Path, probes: &Value) -> Value {
    let out = Command::new("/usr/bin/python3")
        .arg(root().join("tests/helpers/read_vdb.py"))
        .arg(path)
        .arg(probes.to_string())
        .output()
        .expect("/usr/bin/python3 runs (pipeline/setup.sh installs python3-openvdb)");
    assert!(
        out.status.success(),
        "pyopenvdb could not read {} (apt-get install python3-openvdb): {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn volumes_have_the_four_grids_and_our_values() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    export(&out, "2");
    let vdb = out.join("tiny/vdb/fluid_0005.vdb");
    // Our own sampling of the same frame, to know what the file must hold.
    let frame = hysph::io::ply::read_particles(&out.join("tiny/sim/frame_0005.ply")).unwrap();
    let r = 0.025f32;
    let s = VolumeSettings {
        voxel_size: r,
        iso: 0.5,
        half_width: 3.0,
        min_density: 0.01,
    };
    // The scene's kernels: tiny.toml keeps the default [surface].
    let kernels = hysph::surface::kernels(&frame.x, r, &Default::default());
    let f = volume::sample(&kernels, &frame.v, &s);
    let pick = |n: usize, len: usize| [0, len / 3, len / 2, len - 1].map(|k| k.min(len - 1))[n];
    let density: Vec<_> = (0..4)
        .map(|n| f.density[pick(n, f.density.len())])
        .collect();
    let velocity: Vec<_> = (0..4)
        .map(|n| f.velocity[pick(n, f.velocity.len())])
        .collect();
    let surface: Vec<_> = (0..4)
        .map(|n| f.surface[pick(n, f.surface.len())])
        .collect();
    let outside = [10_000, 10_000, 10_000];
    let probes = json!({
        "density": density.iter().map(|e| e.0).chain([outside]).collect::<Vec<_>>(),
        "velocity": velocity.iter().map(|e| e.0).collect::<Vec<_>>(),
        "surface": surface.iter().map(|e| e.0).collect::<Vec<_>>(),
        "vorticity": [f.vorticity[0].0],
    });
    let got = read_vdb_outside(&vdb, &probes);
    let grids = got["grids"].as_array().unwrap();
    let grid = |name: &str| {
        grids
            .iter()
            .find(|g| g["name"] == name)
            .unwrap_or_else(|| panic!("no grid {name}: {got}"))
    };
    assert_eq!(grids.len(), 4);
    assert_eq!(grid("surface")["class"], "level set");
    assert_eq!(grid("density")["class"], "fog volume");
    assert_eq!(grid("vorticity")["class"], "fog volume");
    assert_eq!(grid("velocity")["type"], "vec3s");
    for g in grids {
        let v = g["voxel_size"].as_array().unwrap();
        assert!(
            v.iter()
                .all(|x| (x.as_f64().unwrap() - r as f64).abs() < 1e-9),
            "{g}"
        );
    }
    assert_eq!(grid("density")["active_voxels"], f.density.len());
    assert_eq!(grid("velocity")["active_voxels"], f.velocity.len());
    let probe = |g: &Value, k: usize| g["probes"][k].clone();
    for (k, (_, value)) in density.iter().enumerate() {
        let p = probe(grid("density"), k);
        assert_eq!(p["active"], true);
        assert_eq!(
            p["value"].as_f64().unwrap() as f32,
            *value,
            "density at {p}"
        );
    }
    let far = probe(grid("density"), 4);
    assert_eq!(
        (far["value"].as_f64().unwrap(), far["active"].clone()),
        (0.0, json!(false))
    );
    for (k, (_, value)) in velocity.iter().enumerate() {
        let p = probe(grid("velocity"), k);
        let read: Vec<f32> = p["value"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        assert_eq!(read, value.to_vec(), "velocity at {p}");
    }
    for (k, (_, value)) in surface.iter().enumerate() {
        let p = probe(grid("surface"), k);
        assert_eq!(
            p["value"].as_f64().unwrap() as f32,
            *value,
            "surface at {p}"
        );
    }
    // The level set's background is the band's half width, negative inside after the flood fill.
    let bg = grid("surface")["background"].as_f64().unwrap();
    assert!((bg - 3.0 * r as f64).abs() < 1e-6, "{bg}");
}

#[test]
fn volumes_are_identical_on_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    export(&a, "1");
    export(&b, "2");
    for frame in 1..=7 {
        let name = format!("tiny/vdb/fluid_{frame:04}.vdb");
        assert!(
            fs::read(a.join(&name)).unwrap() == fs::read(b.join(&name)).unwrap(),
            "{name} differs between 1 and 2 threads"
        );
    }
}
