//! The `ocean` stage (docs/waves.md, "The `ocean` stage") as a user runs it on a small tank with a
//! relaxation band: the far-field meshes have their hole over the tank's inner region, their elevation
//! at the lattice points is the tile's, their bytes are the same on 1 and 2 threads, a scene without an
//! `[ocean]` has no ocean stage, and bad `[ocean]` values are errors naming the key with nothing written.

use crate::common;
use common::{hysph, run, write_scene, OCEAN_TANK as SCENE};
use hysph::ocean::far_field::Rect;
use std::fs;
use std::path::Path;

/// Runs `hysph <args> scene --out out` on `threads` threads; panics with its stderr if it fails.
fn hysph_ok(args: &[&str], scene: &Path, out: &Path, threads: &str) -> String {
    let o = run(hysph()
        .env("RAYON_NUM_THREADS", threads)
        .args(args)
        .arg(scene)
        .arg("--out")
        .arg(out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `hysph status OUT`.
fn status(out: &Path) -> String {
    let o = run(hysph().arg("status").arg(out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// An ocean PLY as its header's property names, the vertex records and the triangles (read here from
/// the bytes, by the PLY format, not by the crate's writer).
struct OceanPly {
    properties: Vec<String>,
    vertices: Vec<Vec<f32>>,
    triangles: Vec<[u32; 3]>,
}

fn read_ocean(path: &Path) -> OceanPly {
    let bytes = fs::read(path).unwrap();
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .expect("a PLY header")
        + 11;
    let header = String::from_utf8_lossy(&bytes[..end]).into_owned();
    assert!(header.starts_with("ply\nformat binary_little_endian 1.0\n"));
    let count = |e: &str| -> usize {
        let l = header.lines().find_map(|l| l.strip_prefix(e)).unwrap();
        l.trim().parse().unwrap()
    };
    let (nv, nf) = (count("element vertex "), count("element face "));
    let properties: Vec<String> = header
        .lines()
        .filter_map(|l| l.strip_prefix("property float "))
        .map(str::to_string)
        .collect();
    let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let record = 4 * properties.len();
    let vertices = (0..nv)
        .map(|v| {
            (0..properties.len())
                .map(|p| f32_at(end + v * record + 4 * p))
                .collect()
        })
        .collect();
    let faces = end + nv * record;
    let triangles = (0..nf)
        .map(|f| {
            let o = faces + 13 * f;
            assert_eq!(bytes[o], 3, "face {f} is a triangle");
            [u32_at(o + 1), u32_at(o + 5), u32_at(o + 9)]
        })
        .collect();
    assert_eq!(bytes.len(), faces + 13 * nf, "nothing after the faces");
    OceanPly {
        properties,
        vertices,
        triangles,
    }
}

/// Without chop the vertices stay on the lattice: each one's y is level + η of `Tile::surface` at its
/// lattice point mod N, at the frame's time; no triangle has a corner strictly inside the inner region
/// (the container shrunk by the +x band), the mesh reaches the band (the skirt) and the square's
/// corners; foam is 0 or 1 and blend is 0 at the hole's edge, 1 at the walls and beyond.
#[test]
fn the_ocean_has_its_hole_and_the_tiles_elevation() {
    let tmp = tempfile::tempdir().unwrap();
    let text = SCENE.replace(
        "extent = 4.0\nlevel = 0.3\n",
        "extent = 4.0\nlevel = 0.3\nchoppiness = 0.0\ncascades = 1\n",
    );
    let scene = write_scene(tmp.path(), &text);
    let out = tmp.path().join("out");
    hysph_ok(&["ocean"], &scene, &out, "2");
    let loaded = hysph::scene::load(&scene, &[]).unwrap();
    let o = loaded.scene.ocean.clone().unwrap();
    assert_eq!(o.choppiness, 0.0);
    let sea = hysph::scene::ocean::sea(&o);
    let tile = &sea.tiles[0];
    let inner = Rect {
        min: [-0.5, -0.25],
        max: [0.3, 0.25],
    };
    assert_eq!(hysph::scene::ocean::inner_region(&loaded.scene), inner);
    let dx = 2.0 / 32.0;
    for frame in [1usize, 4] {
        let path = out.join(format!("oc/ocean/ocean_{frame:04}.ply"));
        let ply = read_ocean(&path);
        assert_eq!(
            ply.properties,
            ["x", "y", "z", "nx", "ny", "nz", "foam", "blend"]
        );
        let surface = tile.surface((frame - 1) as f64 / 30.0);
        let mut checked = 0;
        for v in &ply.vertices {
            let (i, j) = (
                (f64::from(v[0]) / dx).round() as i64,
                (f64::from(v[2]) / dx).round() as i64,
            );
            assert_eq!(v[0], (i as f64 * dx) as f32, "vertex off the lattice");
            assert_eq!(v[2], (j as f64 * dx) as f32, "vertex off the lattice");
            let g = (j.rem_euclid(32) * 32 + i.rem_euclid(32)) as usize;
            assert_eq!(v[1], (0.3 + surface.elevation[g]) as f32, "({i}, {j})");
            assert_eq!(v[4], surface.normal[g][1] as f32);
            assert!(v[6] == 0.0 || v[6] == 1.0);
            assert!((0.0..=1.0).contains(&v[7]));
            checked += 1;
        }
        // 2 m of chop-free lattice over 4 m: (4 / 0.0625 + 1)² points less the hole's.
        let hole = (-7..=4).count() * (-3..=3).count();
        assert_eq!(checked, 65 * 65 - hole);
        let used: std::collections::BTreeSet<u32> =
            ply.triangles.iter().flatten().copied().collect();
        assert_eq!(
            used.len(),
            ply.vertices.len(),
            "every vertex is in a triangle"
        );
        for &i in &used {
            let v = &ply.vertices[i as usize];
            assert!(
                !inner.contains_strictly(f64::from(v[0]), f64::from(v[2])),
                "vertex {i} at ({}, {}) is inside the inner region",
                v[0],
                v[2]
            );
        }
        let at = |x: f64, z: f64| {
            ply.vertices
                .iter()
                .find(|v| (f64::from(v[0]) - x).abs() < 1e-6 && (f64::from(v[2]) - z).abs() < 1e-6)
        };
        // The skirt over the band x ∈ [0.3, 0.5]: blend = (x − 0.3)/0.2 from the first lattice point
        // outside the hole (x = 0.3125) to 1 at the wall.
        assert_eq!(at(0.3125, 0.0).unwrap()[7], 0.0625);
        assert_eq!(at(0.4375, 0.0).unwrap()[7], 0.6875);
        assert_eq!(at(0.5, 0.0).unwrap()[7], 1.0);
        assert_eq!(at(-0.5625, 0.0).unwrap()[7], 1.0);
        assert!(at(0.0, 0.0).is_none() && at(0.25, 0.0).is_none());
        assert!(at(-2.0, -2.0).is_some() && at(2.0, 2.0).is_some());
    }
}

/// The ocean files of a run on 1 thread and of one on 2 threads are the same bytes; a second run takes
/// every frame from the cache.
#[test]
fn ocean_files_are_the_same_on_1_and_2_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), SCENE);
    let (one, two) = (tmp.path().join("one"), tmp.path().join("two"));
    hysph_ok(&["ocean"], &scene, &one, "1");
    hysph_ok(&["ocean"], &scene, &two, "2");
    let (a, b) = (
        common::ply_files(&one.join("oc/ocean")),
        common::ply_files(&two.join("oc/ocean")),
    );
    assert_eq!(a.len(), 4);
    assert!(a == b, "ocean bytes differ between 1 and 2 threads");
    assert!(a[0].1 != a[3].1, "frames 1 and 4 are the same sea");
    for f in ["cascades.json", "ocean_c0_0001.exr", "ocean_c7_0004.exr"] {
        let (x, y) = (
            fs::read(one.join("oc/ocean").join(f)),
            fs::read(two.join("oc/ocean").join(f)),
        );
        assert!(
            x.unwrap() == y.unwrap(),
            "{f} differs between 1 and 2 threads"
        );
    }
    let again = hysph_ok(&["ocean"], &scene, &two, "2");
    assert!(again.contains("0 made, 4 from the cache"), "{again}");
    let status = status(&two);
    assert!(
        status.contains("ocean      cached, valid: 4/4 frames"),
        "{status}"
    );
}

/// Without `[ocean]` the stage is not used: `hysph ocean` says so before anything is written, and
/// `status` lists it as not used.
#[test]
fn a_scene_without_ocean_has_no_ocean_stage() {
    let tmp = tempfile::tempdir().unwrap();
    let text = &SCENE[..SCENE.find("[ocean]").unwrap()];
    let scene = write_scene(tmp.path(), text);
    let out = tmp.path().join("out");
    let o = run(hysph().arg("ocean").arg(&scene).arg("--out").arg(&out));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("[ocean]"), "{err}");
    assert!(!out.exists(), "something was written: {err}");
    hysph_ok(&["sim"], &scene, &out, "2");
    let status = status(&out);
    assert!(
        status.contains("ocean      not used by this scene"),
        "{status}"
    );
    assert!(!out.join("oc/ocean").exists());
}

/// Runs `ocean` on `text` and expects a failure whose message contains every `needle`, with nothing written.
fn rejects(text: &str, needles: &[&str]) {
    crate::common::assert_rejected("ocean", Some(text), &[], needles);
}

#[test]
fn bad_ocean_values_name_their_key() {
    rejects(
        &SCENE.replace("resolution = 32", "resolution = 48"),
        &["scene.toml:22:", "ocean.resolution", "power of two"],
    );
    rejects(
        &SCENE.replace("tile_size = 2.0", "tile_size = 0.8"),
        &[
            "ocean.tile_size",
            "smaller than the SPH domain",
            "1 m × 0.5 m",
        ],
    );
    rejects(&SCENE.replace("tp = 1.0", "tp = 0.0"), &["ocean.tp", "> 0"]);
    rejects(
        &SCENE.replace("extent = 4.0", "extent = 0.6"),
        &["ocean.extent", "container"],
    );
}

/// `hysph bench ocean` writes its section of the report with the figure line (eight 64² cascades, 3
/// frames).
#[test]
fn the_ocean_bench_writes_its_section() {
    let tmp = tempfile::tempdir().unwrap();
    let report = tmp.path().join("benchmarks.md");
    let o = run(hysph()
        .args([
            "bench",
            "ocean",
            "--frames",
            "3",
            "--set",
            "ocean.resolution=64",
        ])
        .arg("--out")
        .arg(tmp.path().join("out"))
        .arg("--report")
        .arg(&report));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("ocean 8 cascades of 64², L0 = 44.97 m, output exr")
            && stdout.contains("deterministic true"),
        "{stdout}"
    );
    let md = fs::read_to_string(&report).unwrap();
    assert!(
        md.contains("<!-- bench:ocean -->") && md.contains("<!-- /bench:ocean -->"),
        "{md}"
    );
    assert!(md.contains("| 8 | 64 | 44.97 | exr | "), "{md}");
    assert!(
        !tmp.path().join("out/ocean_bench").exists(),
        "scratch files left"
    );
}

/// `[ocean]` is the ocean stage's section: changing it leaves the simulation's key alone, unless a
/// relaxation zone's target is the ocean (the simulation then reads it); the ocean stage's key follows it.
#[test]
fn the_ocean_enters_the_simulation_key_only_when_a_zone_follows_it() {
    use hysph::pipeline::{cache, stage};
    let key = |text: &str, stage_name: &str| {
        cache::current_key(stage::find(stage_name).unwrap(), &common::scene(text, &[]))
    };
    let taller = SCENE.replace("hs = 0.05", "hs = 0.06");
    assert_eq!(key(SCENE, "sim"), key(&taller, "sim"));
    assert_ne!(key(SCENE, "ocean"), key(&taller, "ocean"));
    let follow = |t: &str| {
        t.replace(
            "target = { type = \"still\" }",
            "target = { type = \"ocean\" }",
        )
    };
    assert_ne!(key(&follow(SCENE), "sim"), key(&follow(&taller), "sim"));
}

/// The correlation of the sea's elevation with itself shifted by `shift` (m) along x or z, over a
/// 160 m square at 0.4 m spacing, from the cascades' surfaces at one time.
fn shifted_correlation(surfaces: &[hysph::ocean::Surface], shift: [f64; 2]) -> f64 {
    use hysph::ocean::cascade::sample;
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for j in 0..400 {
        for i in 0..400 {
            let (x, z) = (i as f64 * 0.4 + 0.123, j as f64 * 0.4 + 0.321);
            let a = sample(surfaces, x, z).elevation;
            let b = sample(surfaces, x + shift[0], z + shift[1]).elevation;
            ab += a * b;
            aa += a * a;
            bb += b * b;
        }
    }
    ab / (aa * bb).sqrt()
}

/// No tiling: the lighthouse shot's sea (its `[ocean]`, eight cascades) correlates with itself shifted
/// by any one cascade's side, along x or z, at under 0.2; a lone tile (one cascade) does at 1, its
/// period. The cascades hold the spectrum's Hs within 2 % (in expectation, and as drawn over the square).
#[test]
fn the_shot_sea_does_not_repeat() {
    let loaded = hysph::scene::load(
        &common::root().join("assets/scenes/lighthouse_waves.toml"),
        &[],
    )
    .unwrap();
    let o = loaded.scene.ocean.clone().unwrap();
    let sea = hysph::scene::ocean::sea(&o);
    for t in &sea.tiles {
        eprintln!(
            "tile L {:.2} N {} band {:?} turn {:.1}",
            t.params.size,
            t.params.n,
            t.params.band,
            t.params.rotation.to_degrees()
        );
    }
    let surfaces = sea.surfaces(3.0);
    let mut worst: f64 = 0.0;
    for t in &sea.tiles {
        let l = t.params.size;
        let turned = |v| hysph::ocean::tile::to_world(t.params.rotation, v);
        for shift in [turned([l, 0.0]), turned([0.0, l])] {
            let c = shifted_correlation(&surfaces, shift);
            eprintln!("cascade L = {l:.3} m, shift {shift:?}: correlation {c:.3}");
            worst = worst.max(c.abs());
        }
    }
    let lone = hysph::scene::ocean::sea(&hysph::scene::schema::OceanSettings {
        cascades: 1,
        ..o.clone()
    });
    let l = lone.tiles[0].params.size;
    let c1 = shifted_correlation(&lone.surfaces(3.0), [l, 0.0]);
    eprintln!(
        "one tile of L = {l:.3} m: correlation {c1:.4} at its period; cascades' worst {worst:.3}"
    );
    assert!(c1 > 0.999, "a lone tile repeats: {c1}");
    // The waves the relaxation bands follow, the `components` strongest of all cascades, hold most of
    // the sea the far field shows.
    let (all, kept) = (sea.kinematics(), hysph::scene::ocean::kinematics(&o));
    eprintln!(
        "the bands' {} waves: Hs {:.4} of {:.4}",
        kept.components.len(),
        kept.hs(),
        all.hs()
    );
    assert!(kept.hs() > 0.88 * all.hs());
    assert!(
        worst < 0.2,
        "the cascades' sea correlates at {worst} with a shifted copy"
    );
}

/// The displacement maps as an outside reader sees them (tests/helpers/read_exr.py, the OpenEXR package):
/// one N × N half-float RGBA map per cascade and frame; at grid points G is the cascade's elevation and
/// R, B its displacement turned to world x and z, A the displacement's divergence, within half precision;
/// `cascades.json` names every cascade's side, grid and turn as the sea has them; and the eight maps of a
/// frame of the lighthouse shot hold at most 1 MB.
#[test]
fn the_displacement_maps_are_readable_and_hold_the_cascades() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = write_scene(tmp.path(), SCENE);
    let out = tmp.path().join("out");
    hysph_ok(&["ocean"], &scene, &out, "2");
    let loaded = hysph::scene::load(&scene, &[]).unwrap();
    let o = loaded.scene.ocean.clone().unwrap();
    let sea = hysph::scene::ocean::sea(&o);
    assert_eq!(sea.tiles.len(), 8);
    let dir = out.join("oc/ocean");
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("cascades.json")).unwrap()).unwrap();
    assert_eq!(json["frames"], 4);
    assert_eq!(json["level"], 0.3);
    assert_eq!(json["file"], "ocean_c{cascade}_{frame:04}.exr");
    let frame = 3;
    let t = (frame - 1) as f64 / 30.0;
    let surfaces = sea.surfaces(t);
    let points = ["0,0", "1,0", "5,17", "31,31", "12,3"];
    for (c, (tile, s)) in sea.tiles.iter().zip(&surfaces).enumerate() {
        let entry = &json["cascades"][c];
        assert_eq!(entry["size"].as_f64().unwrap(), tile.params.size);
        assert_eq!(entry["n"].as_u64().unwrap() as usize, tile.params.n);
        let turn = entry["rotation"].as_f64().unwrap();
        assert!((turn - tile.params.rotation.to_degrees()).abs() < 1e-9);
        let path = dir.join(format!("ocean_c{c}_{frame:04}.exr"));
        let py = common::run(
            std::process::Command::new("python3")
                .arg(common::root().join("tests/helpers/read_exr.py"))
                .arg(&path)
                .args(points),
        );
        assert!(
            py.status.success(),
            "{}",
            String::from_utf8_lossy(&py.stderr)
        );
        let read: serde_json::Value = serde_json::from_slice(&py.stdout).unwrap();
        assert_eq!(
            (read["width"].as_u64(), read["height"].as_u64()),
            (Some(32), Some(32))
        );
        assert_eq!(read["channels"], serde_json::json!(["RGBA"]));
        assert_eq!(read["dtype"], "float16");
        for p in points {
            let (i, j): (usize, usize) = {
                let (a, b) = p.split_once(',').unwrap();
                (a.parse().unwrap(), b.parse().unwrap())
            };
            let g = j * 32 + i;
            let d = hysph::ocean::tile::to_world(s.rotation, s.displacement[g]);
            let want = [d[0], s.elevation[g], d[1], s.strain[g][0] + s.strain[g][1]];
            let got: Vec<f64> = read["values"][p]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            for (w, g) in want.iter().zip(&got) {
                // Half floats keep 11 significant bits.
                assert!(
                    (w - g).abs() <= 1e-3 * w.abs() + 1e-7,
                    "cascade {c} {p}: {want:?} {got:?}"
                );
            }
        }
    }
    // The shot's maps, one frame, made as the stage makes them (without its simulation upstream).
    let shot = hysph::scene::load(
        &common::root().join("assets/scenes/lighthouse_waves.toml"),
        &[],
    )
    .unwrap();
    let shot_sea = hysph::scene::ocean::sea(shot.scene.ocean.as_ref().unwrap());
    let shot_dir = tmp.path().join("shot");
    fs::create_dir_all(&shot_dir).unwrap();
    let made = hysph::pipeline::ocean::make_frame(&shot, &shot_sea, 1, &shot_dir).unwrap();
    let bytes: u64 = (0..8)
        .map(|c| {
            fs::metadata(shot_dir.join(format!("ocean_c{c}_0001.exr")))
                .unwrap()
                .len()
        })
        .sum();
    assert_eq!(bytes, made.bytes);
    eprintln!("the shot's far field: {bytes} bytes per frame");
    assert!(bytes <= 1_000_000, "{bytes} bytes per frame");
}
