//! The Blender side (pipeline/blender/, docs/blender.md) end to end on the tiny scene: `import.py` builds a
//! .blend from the cache, a fresh bpy process that runs no script from the file finds one water mesh per
//! frame (a different one on frames 1 and 3) loaded by geometry nodes and the VDB sequence, and `render.py`
//! renders PNGs in which the water changes the pixels where the particles project and little elsewhere;
//! a plain `render(animation=True)` of three frames in which the water and the far field (EXR cascades)
//! move; OpenImageDenoise flattening a flat patch; rigid bodies, the ocean, and the whitewater of the 12K
//! dam break's impact, which brightens it in Cycles. Needs Blender 4.5 as the Python module bpy in
//! target/blender-venv (pipeline/setup.sh installs it).

use crate::common;
use common::{hysph, root, run};
use glam::{Vec3, Vec3A};
use hysph::io::ply::read_particles;
use hysph::preview::render::project;
use hysph::preview::{Camera, RgbImage};
use hysph::whitewater::Kind;
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const W: u32 = 160;
const H: u32 = 90;

/// The Python of the virtual environment that pipeline/setup.sh makes with `bpy==4.5.*` (Blender as a module).
fn bpy_python() -> PathBuf {
    root().join("target/blender-venv/bin/python")
}

/// Runs `script` (a path) with `args` under bpy; returns its standard output.
fn bpy(script: &str, args: &[&str]) -> String {
    let t = Instant::now();
    let out = Command::new(bpy_python())
        .arg(script)
        .arg("--")
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run {} ({e}): install Blender 4.5 as bpy with pipeline/setup.sh",
                bpy_python().display()
            )
        });
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{script} {args:?} failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let name = Path::new(script).file_name().unwrap().to_string_lossy();
    eprintln!("bpy {name}: {:.1} s", t.elapsed().as_secs_f64());
    text
}

fn helper(name: &str) -> String {
    root()
        .join("tests/helpers")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn script(name: &str) -> String {
    root()
        .join("pipeline/blender")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// Runs `import.py` on `cache` into `blend` with `extra` arguments; returns its log.
fn import_blend(cache: &Path, blend: &Path, extra: &[&str]) -> String {
    let (cache_s, blend_s) = (cache.to_string_lossy(), blend.to_string_lossy());
    let mut args = vec!["--cache", &cache_s, "--blend", &blend_s];
    args.extend_from_slice(extra);
    bpy(&script("import.py"), &args)
}

/// What a fresh bpy process, with the file's scripts disabled, finds in `blend` on `frames`
/// (tests/helpers/blend_info.py).
fn blend_info(blend: &Path, frames: &[&str]) -> Value {
    let blend_s = blend.to_string_lossy();
    let mut args = vec![blend_s.as_ref()];
    args.extend_from_slice(frames);
    let text = bpy(&helper("blend_info.py"), &args);
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("BLEND_INFO "))
        .expect("blend_info prints");
    serde_json::from_str(line).unwrap()
}

fn scene_camera(resolved: &toml::Value) -> Camera {
    if let Some(cam) = resolved.get("camera") {
        return cam.clone().try_into().expect("[camera] reads as a Camera");
    }
    let corner = |k: &str| {
        let v: Vec<f32> = resolved["container"][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_float().unwrap() as f32)
            .collect();
        Vec3::from_slice(&v)
    };
    Camera::framing_with_aspect(corner("min"), corner("max"), W as f32 / H as f32)
}

/// Pixels within `grow` pixels of a projected particle.
fn particle_mask(camera: &Camera, particles: &[Vec3A], grow: i64) -> Vec<bool> {
    let points: Vec<Vec3> = particles.iter().map(|p| Vec3::from(*p)).collect();
    mask_of(camera, W, H, &points, grow)
}

/// In a `w` × `h` image, the pixels within `grow` pixels of a projected point.
fn mask_of(camera: &Camera, w: u32, h: u32, points: &[Vec3], grow: i64) -> Vec<bool> {
    let mut mask = vec![false; (w * h) as usize];
    for p in points {
        let (x, y, _) = project(camera, w, h, *p).expect("points in front of the camera");
        for dy in -grow..=grow {
            for dx in -grow..=grow {
                let (px, py) = (x.floor() as i64 + dx, y.floor() as i64 + dy);
                if (0..w as i64).contains(&px) && (0..h as i64).contains(&py) {
                    mask[(py * w as i64 + px) as usize] = true;
                }
            }
        }
    }
    mask
}

/// Per pixel, the mean absolute channel difference of two images.
fn difference(a: &RgbImage, b: &RgbImage) -> Vec<f64> {
    assert_eq!((a.width, a.height), (b.width, b.height));
    (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .map(|(x, y)| {
            let (p, q) = (a.get(x, y), b.get(x, y));
            (0..3)
                .map(|c| (p[c] as f64 - q[c] as f64).abs())
                .sum::<f64>()
                / 3.0
        })
        .collect()
}

/// The fraction of the pixels where `mask` is `want` that changed by more than `threshold` levels.
fn changed(diff: &[f64], mask: &[bool], want: bool, threshold: f64) -> f64 {
    let v: Vec<f64> = diff
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m == want)
        .map(|(v, _)| *v)
        .collect();
    assert!(v.len() > 50, "too few pixels ({}) to compare", v.len());
    v.iter().filter(|d| **d > threshold).count() as f64 / v.len() as f64
}

/// Frame 1 of `blend` rendered by render.py at 160 × 90 with 6 samples (denoised, motion blur on), with
/// the collections `hide` left out and `extra` arguments.
fn render(blend: &Path, out: &Path, hide: &[&str]) -> RgbImage {
    render_with(blend, out, hide, &["--samples", "6"])
}

fn render_with(blend: &Path, out: &Path, hide: &[&str], extra: &[&str]) -> RgbImage {
    let (blend, out) = (blend.to_string_lossy(), out.to_string_lossy());
    let mut args = vec!["--blend", &blend, "--out", &out, "--frames", "1-1"];
    args.extend(["--resolution", "160", "90"]);
    args.extend_from_slice(extra);
    for h in hide {
        args.extend(["--hide", h]);
    }
    let log = bpy(&script("render.py"), &args);
    assert!(log.contains("motion blur on"), "{log}");
    let png = PathBuf::from(out.as_ref()).join("render_0001.png");
    let img = RgbImage::read_png(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
    assert_eq!((img.width, img.height), (W, H));
    img
}

#[test]
fn import_and_render_the_tiny_scene() {
    let start = Instant::now();
    let version = Command::new(bpy_python())
        .args(["-c", "import bpy; print('Blender', bpy.app.version_string)"])
        .output()
        .expect("the bpy virtual environment (pipeline/setup.sh)");
    eprintln!("{}", String::from_utf8_lossy(&version.stdout).trim());
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = run(hysph()
        .arg("run")
        .arg(root().join("tests/golden/tiny.toml"))
        .arg("--out")
        .arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cache = out.join("tiny");
    let resolved: toml::Value =
        toml::from_str(&fs::read_to_string(cache.join("scene.resolved.toml")).unwrap()).unwrap();
    assert_eq!(
        fs::read_dir(cache.join("vdb")).unwrap().count(),
        8,
        "the export stage wrote 7 VDBs and a manifest"
    );

    // import.py, then what a fresh Blender process finds in the saved file.
    let blend = cache.join("blend/scene.blend");
    let log = import_blend(&cache, &blend, &["--samples", "6", "--volume-density", "5"]);
    assert!(
        log.contains("water: 7 surface meshes loaded by geometry nodes"),
        "{log}"
    );
    assert!(blend.is_file(), "no {}", blend.display());
    let info = blend_info(&blend, &["0", "1", "3", "7", "8"]);
    assert_eq!(
        (info["frame_start"].as_i64(), info["frame_end"].as_i64()),
        (Some(1), Some(7)),
        "{info}"
    );
    assert_eq!(info["fps"].as_f64(), Some(20.0));
    assert_eq!(
        (info["engine"].as_str(), info["device"].as_str()),
        (Some("CYCLES"), Some("CPU"))
    );
    // Nothing to run: no text block, no frame-change handler; the sequences are geometry nodes.
    assert_eq!(info["text_blocks"], 0, "no text block in the .blend");
    assert_eq!(info["frame_change_handlers"], 0);
    assert_eq!(
        (info["use_denoising"].as_bool(), info["denoiser"].as_str()),
        (Some(true), Some("OPENIMAGEDENOISE")),
        "denoising on by default"
    );
    assert_eq!(info["sky"]["type"], "NISHITA", "{info}");
    // The sun lamp shines from where the sky has its sun: (cos e sin r, cos e cos r, sin e) in Blender's world.
    let (e, r) = (
        info["sky"]["sun_elevation"].as_f64().unwrap(),
        info["sky"]["sun_rotation"].as_f64().unwrap(),
    );
    let towards = [e.cos() * r.sin(), e.cos() * r.cos(), e.sin()];
    for k in 0..3 {
        let got = info["sun_direction"][k].as_f64().unwrap();
        assert!(
            (got - towards[k]).abs() < 1e-4,
            "sun lamp towards {:?}, sky's sun towards {towards:?}",
            info["sun_direction"]
        );
    }
    assert_eq!(info["camera"]["dof"], false, "depth of field off");
    assert_eq!(info["camera"]["sensor_fit"], "VERTICAL");
    assert_eq!(
        info["use_motion_blur"], true,
        "motion blur on in the .blend"
    );
    // hysph's y up becomes Blender's z up: (x, y, z) ↦ (x, −z, y).
    let c = scene_camera(&resolved);
    let want = [c.position.x, -c.position.z, c.position.y];
    let got = info["camera"]["world_position"].as_array().unwrap();
    for k in 0..3 {
        let g = got[k].as_f64().unwrap() as f32;
        assert!(
            (g - want[k]).abs() < 1e-4,
            "camera at {got:?}, want {want:?}"
        );
    }
    let fov = info["camera"]["angle_y_deg"].as_f64().unwrap() as f32;
    assert!(
        (fov - c.fov).abs() < 1e-3,
        "vertical fov {fov}, want {}",
        c.fov
    );
    let shown = |f: &str| -> &Value {
        let w = &info["frames"][f]["water"];
        assert_eq!(
            w.as_array().map(Vec::len),
            Some(1),
            "frame {f}: one water mesh: {w}"
        );
        &w[0]
    };
    // Each frame its own mesh, loaded from the cache (its vertex count and first vertex); the first and
    // last held outside the range.
    for (f, file) in [(0, 1), (1, 1), (3, 3), (7, 7), (8, 7)] {
        let ply = common::read_mesh_outside(&cache.join(format!("surface/surface_{file:04}.ply")));
        let w = shown(&f.to_string());
        assert_eq!(w["name"], "water", "frame {f}");
        assert_eq!(
            w["vertices"], ply["vertices"],
            "frame {f}: surface_{file:04}"
        );
        for k in 0..3 {
            let (got, want) = (
                w["vertex0"][k].as_f64().unwrap(),
                ply["vertex0"][k].as_f64().unwrap(),
            );
            assert!(
                (got - want).abs() < 1e-6,
                "frame {f}: vertex 0 {} is not surface_{file:04}'s {}",
                w["vertex0"],
                ply["vertex0"]
            );
        }
        assert_eq!(w["smooth"], true);
        assert_eq!(w["material"], "water");
    }
    assert_ne!(
        shown("1")["hash"],
        shown("3")["hash"],
        "frames 1 and 3 show the same mesh"
    );
    // The meshes carry the PLY's velocity and speed as point attributes, value for value (the first
    // vertex's, the mean velocity and the largest speed against plyfile's reading of the file).
    for f in [1, 3, 7] {
        let ply = common::read_mesh_outside(&cache.join(format!("surface/surface_{f:04}.ply")));
        let a = &shown(&f.to_string())["attributes"];
        assert_eq!(a["velocity"]["type"], "FLOAT_VECTOR", "frame {f}: {a}");
        assert_eq!(a["velocity"]["domain"], "POINT", "frame {f}: {a}");
        assert_eq!(a["speed"]["type"], "FLOAT", "frame {f}: {a}");
        let close = |x: &Value, y: &Value, what: &str| {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-6 * (1.0 + y.abs()),
                "frame {f}: {what}: Blender {x}, PLY {y}"
            );
        };
        for k in 0..3 {
            close(
                &a["velocity"]["first"][k],
                &ply["velocity0"][k],
                "vertex 0 velocity",
            );
            close(
                &a["velocity"]["mean"][k],
                &ply["mean_velocity"][k],
                "mean velocity",
            );
        }
        close(
            &a["speed"]["first"][0],
            &ply["velocity0"][3],
            "vertex 0 speed",
        );
        close(&a["speed"]["max"], &ply["max_speed"], "largest speed");
        if f == 7 {
            assert!(ply["max_speed"].as_f64().unwrap() > 0.5, "{ply}");
        }
    }
    for f in [1, 3] {
        let header = fs::read(cache.join(format!("surface/surface_{f:04}.ply"))).unwrap();
        let header = String::from_utf8_lossy(&header[..400]);
        let verts = shown(&f.to_string())["vertices"].as_u64().unwrap();
        assert!(
            header.contains(&format!("element vertex {verts}\n")),
            "frame {f}: {verts} vertices vs\n{header}"
        );
    }
    let vol = &info["frames"]["3"]["volume"];
    assert_eq!(vol["is_sequence"], true, "{vol}");
    assert!(
        vol["file"]
            .as_str()
            .unwrap()
            .ends_with("vdb/fluid_0003.vdb"),
        "{vol}"
    );
    assert!(
        vol["grids"]
            .as_array()
            .unwrap()
            .iter()
            .any(|g| g == "density"),
        "{vol}"
    );

    // render.py (motion blur on, as the .blend has it): with everything, without the water, without water
    // and volume.
    let full = render(&blend, &tmp.path().join("full"), &[]);
    let no_water = render(&blend, &tmp.path().join("no_water"), &["water"]);
    let bare = render(&blend, &tmp.path().join("bare"), &["water", "volume"]);
    let particles = read_particles(&cache.join("sim/frame_0001.ply")).unwrap().x;
    let camera = scene_camera(&resolved);
    let inside = particle_mask(&camera, &particles, 1);
    let near = particle_mask(&camera, &particles, 12);
    let far: Vec<bool> = near.iter().map(|n| !n).collect();
    let water = difference(&full, &no_water);
    let volume = difference(&no_water, &bare);
    // Where the particles project, the water (and the fog inside it) changes nearly every pixel; well
    // away from them (beyond 12 pixels, past edges, refraction and most of the shadow) almost none.
    let water_in = changed(&water, &inside, true, 10.0);
    let water_far = changed(&water, &far, true, 10.0);
    let vol_in = changed(&volume, &inside, true, 10.0);
    let vol_far = changed(&volume, &far, true, 10.0);
    eprintln!(
        "pixels changed: by the water {:.0} % where the particles are, {:.1} % far away; by the volume {:.0} % / {:.1} %",
        100.0 * water_in,
        100.0 * water_far,
        100.0 * vol_in,
        100.0 * vol_far
    );
    assert!(
        water_in > 0.85 && water_far < 0.02,
        "water: {water_in:.3} of the pixels changed where the particles are, {water_far:.3} far away"
    );
    assert!(
        vol_in > 0.6 && vol_far < 0.02,
        "volume: {vol_in:.3} of the pixels changed where the particles are, {vol_far:.3} far away"
    );
    eprintln!("blender test: {:.1} s", start.elapsed().as_secs_f64());
}

/// A floating box goes through every stage: the export writes its mesh per frame at its pose, and
/// `import.py` makes one keyframed object whose world position in Blender is the simulation's pose
/// (y up → z up).
#[test]
fn rigid_bodies_reach_blender_as_keyframed_objects() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("float.toml");
    fs::write(
        &scene,
        r#"
name = "float"
[simulation]
particle_radius = 0.025
end_time = 0.3
fps = 10.0
[container]
min = [0.0, 0.0, 0.0]
max = [0.8, 0.6, 0.4]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [0.8, 0.3, 0.4]
[[rigid_bodies]]
name = "crate"
box = { min = [0.3, 0.22, 0.1], max = [0.5, 0.36, 0.3] }
density = 400.0
"#,
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = run(hysph().arg("run").arg(&scene).arg("--out").arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cache = out.join("float");
    let pose = |f: usize| -> Value {
        let p = cache.join(format!("sim/bodies_{f:04}.json"));
        serde_json::from_slice(&fs::read(p).unwrap()).unwrap()
    };
    let mesh =
        |f: usize| common::read_mesh_outside(&cache.join(format!("vdb/body_crate_{f:04}.ply")));
    let vec = |v: &Value| -> Vec3A {
        let c: Vec<f32> = serde_json::from_value(v.clone()).unwrap();
        Vec3A::from_slice(&c)
    };
    for f in 1..=4 {
        let m = mesh(f);
        assert_eq!(
            (m["vertices"].as_u64(), m["faces"].as_u64()),
            (Some(8), Some(12))
        );
        assert_eq!(m["bad_edges"], 0, "the body mesh is not closed: {m}");
        let volume = m["volume"].as_f64().unwrap();
        assert!(
            (volume - 0.0056).abs() < 1e-5,
            "frame {f}: volume {volume}, the box's is 0.0056 m³ (outward winding)"
        );
        let centre = vec(&m["centroid"]);
        let t = vec(&pose(f)["bodies"][0]["translation"]);
        assert!(
            (centre - t).length() < 1e-5,
            "frame {f}: mesh centre {centre} is not the pose {t}"
        );
    }
    let blend = cache.join("blend/scene.blend");
    let log = import_blend(&cache, &blend, &[]);
    assert!(log.contains("body crate: 4 keyframed poses"), "{log}");
    let info = blend_info(&blend, &["1", "4"]);
    for f in [1, 4] {
        let bodies = &info["frames"][f.to_string()]["bodies"];
        assert_eq!(bodies.as_array().map(Vec::len), Some(1), "{bodies}");
        assert_eq!(bodies[0]["vertices"], 8);
        let at: Vec<f32> = serde_json::from_value(bodies[0]["world_position"].clone()).unwrap();
        let t: Vec<f32> =
            serde_json::from_value(pose(f)["bodies"][0]["translation"].clone()).unwrap();
        // hysph (x, y, z) is Blender (x, −z, y).
        let expected = [t[0], -t[2], t[1]];
        for a in 0..3 {
            assert!(
                (at[a] - expected[a]).abs() < 1e-4,
                "frame {f}: Blender has the body at {at:?}, the simulation at {expected:?}"
            );
        }
        // The first vertex lands where the exported mesh has it.
        let v = vec(&mesh(f)["vertex0"]);
        let got: Vec<f32> = serde_json::from_value(bodies[0]["world_vertex0"].clone()).unwrap();
        let want = [v.x, -v.z, v.y];
        for a in 0..3 {
            assert!(
                (got[a] - want[a]).abs() < 1e-4,
                "frame {f}: vertex 0 at {got:?}, mesh says {want:?}"
            );
        }
    }
}

/// A scene with an `[ocean]`: import.py streams the far-field sequence as the object `ocean` beside the
/// water, with the far field's deep-water material (its whitecap and skirt mixes), and the PLY's `foam` and `blend` as point
/// attributes (`fade` = 1 − blend), on each frame its own mesh.
#[test]
fn the_ocean_reaches_blender_with_the_deep_water_material() {
    let tmp = tempfile::tempdir().unwrap();
    // A lower foam threshold than the default, so the mild sea has whitecaps; the mesh alone, the far
    // field this test is about.
    let text = common::OCEAN_TANK
        .replace("extent = 4.0\n", "extent = 4.0\nfoam_threshold = 0.98\n")
        .replace("output = \"both\"", "output = \"ply\"\ncascades = 1");
    let scene = common::write_scene(tmp.path(), &text);
    let out = tmp.path().join("out");
    common::run_stage("run", &scene, &out, "2", &[]);
    let cache = out.join("oc");
    let blend = cache.join("blend/scene.blend");
    let log = import_blend(&cache, &blend, &["--samples", "4"]);
    assert!(
        log.contains("ocean: 4 far-field meshes loaded by geometry nodes"),
        "{log}"
    );
    let info = blend_info(&blend, &["1", "4"]);
    assert_eq!(
        info["text_blocks"], 0,
        "no script for the water and the ocean"
    );
    for f in ["1", "4"] {
        let frame = &info["frames"][f];
        let ocean = frame["ocean"].as_array().unwrap();
        assert_eq!(ocean.len(), 1, "frame {f}: one ocean: {ocean:?}");
        let ocean = &ocean[0];
        assert_eq!(ocean["name"], "ocean");
        let ply = common::read_mesh_outside(&cache.join(format!("ocean/ocean_000{f}.ply")));
        assert_eq!(
            ocean["vertex0"], ply["vertex0"],
            "frame {f}: the ocean's first vertex is ocean_000{f}.ply's"
        );
        // The far field's opaque deep water; the near field's clear water, which turns into it over the
        // band (its skirt) and holds the absorbing volume.
        assert_eq!(ocean["material"], "deep_water");
        assert_eq!(frame["water"][0]["material"], "water");
        let nodes = ocean["nodes"].as_array().unwrap();
        for n in ["whitecaps", "whitecaps_foam", "skirt", "skirt_fade"] {
            assert!(nodes.iter().any(|x| x == n), "no node {n}: {nodes:?}");
        }
        assert!(!nodes.iter().any(|x| x == "absorption"), "{nodes:?}");
        let water = frame["water"][0]["nodes"].as_array().unwrap();
        for n in ["skirt", "skirt_fade", "skirt_deep", "absorption"] {
            assert!(water.iter().any(|x| x == n), "no node {n}: {water:?}");
        }
        let ply = fs::read(cache.join(format!("ocean/ocean_000{f}.ply"))).unwrap();
        let header = String::from_utf8_lossy(&ply[..400]);
        for (element, count) in [("vertex", &ocean["vertices"]), ("face", &ocean["faces"])] {
            let want = format!("element {element} {}\n", count.as_u64().unwrap());
            assert!(header.contains(&want), "frame {f}: {want} vs\n{header}");
        }
        let a = &ocean["attributes"];
        for name in ["foam", "blend", "fade"] {
            assert_eq!(a[name]["type"], "FLOAT", "{name}: {a}");
            assert_eq!(a[name]["domain"], "POINT", "{name}: {a}");
            assert_eq!(
                (a[name]["min"].as_f64(), a[name]["max"].as_f64()),
                (Some(0.0), Some(1.0)),
                "{name}: {a}"
            );
        }
        let mean = |name: &str| a[name]["mean"][0].as_f64().unwrap();
        assert!((mean("blend") + mean("fade") - 1.0).abs() < 1e-6, "{a}");
    }
}

/// The static boundaries reach Blender where the simulation has them: a `[[boundaries]]` mesh (the
/// lighthouse, scaled per axis, turned about x and y and moved) as `boundary_0` with its OBJ's vertex count
/// and the bounding box of hysph's own placement of it (y up → z up), and a `[[hemisphere]]` as the dome
/// `hemisphere_0` from the centre's height up to its radius.
#[test]
fn boundary_meshes_and_domes_reach_blender_where_hysph_places_them() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("scene.toml");
    let obj = root().join("assets/meshes/lighthouse.obj");
    let text = fs::read_to_string(root().join("tests/golden/tiny.toml"))
        .unwrap()
        .replace("end_time = 0.3", "end_time = 0.1")
        + &format!(
            "[[boundaries]]\nmesh = {:?}\ntranslate = [0.35, 0.0, -0.1]\nrotate = [10.0, 30.0, 0.0]\n\
             scale = [0.15, 0.3, 0.2]\n[[hemisphere]]\ncenter = [0.3, 0.0, 0.15]\nradius = 0.08\n",
            obj.to_string_lossy()
        );
    fs::write(&scene, text).unwrap();
    let out = tmp.path().join("out");
    let o = run(hysph().arg("surface").arg(&scene).arg("--out").arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cache = out.join("tiny");
    let blend = cache.join("blend/scene.blend");
    import_blend(&cache, &blend, &["--samples", "4"]);
    let info = blend_info(&blend, &["1"]);
    let set = info["set"].as_array().unwrap();
    let object = |name: &str| {
        set.iter()
            .find(|o| o["name"] == name)
            .unwrap_or_else(|| panic!("no {name} in {set:?}"))
    };
    let corner = |o: &Value, k: &str| -> Vec3 {
        let a = o[k].as_array().unwrap();
        let f = |i: usize| a[i].as_f64().unwrap() as f32;
        Vec3::new(f(0), f(2), -f(1)) // Blender's (x, −z, y) back to hysph's (x, y, z)
    };
    let close = |got: Vec3, want: Vec3, what: &str| {
        assert!(
            (got - want).abs().max_element() < 1e-5,
            "{what}: {got} vs {want}"
        );
    };

    let mesh = hysph::geometry::obj::load(&obj).unwrap().mesh;
    let placement = hysph::geometry::mesh::Placement {
        scale: glam::DVec3::new(0.15, 0.3, 0.2),
        rotate_deg: glam::DVec3::new(10.0, 30.0, 0.0),
        translate: glam::DVec3::new(0.35, 0.0, -0.1),
    };
    let placed = mesh.placed(&placement);
    let lo = placed
        .vertices
        .iter()
        .fold(Vec3::MAX, |m, v| m.min((*v).into()));
    let hi = placed
        .vertices
        .iter()
        .fold(Vec3::MIN, |m, v| m.max((*v).into()));
    let boundary = object("boundary_0");
    assert_eq!(
        boundary["vertices"].as_u64(),
        Some(mesh.vertices.len() as u64)
    );
    assert_eq!(
        boundary["faces"].as_u64(),
        Some(mesh.triangles.len() as u64)
    );
    assert_eq!(boundary["material"], "boundary");
    // Blender's y is hysph's −z, so hysph's smallest z comes from Blender's largest y and the other way round.
    let (bmin, bmax) = (corner(boundary, "world_min"), corner(boundary, "world_max"));
    close(Vec3::new(bmin.x, bmin.y, bmax.z), lo, "boundary_0 min");
    close(Vec3::new(bmax.x, bmax.y, bmin.z), hi, "boundary_0 max");

    let dome = object("hemisphere_0");
    assert_eq!(dome["material"], "rock");
    let (dmin, dmax) = (corner(dome, "world_min"), corner(dome, "world_max"));
    close(
        Vec3::new(dmin.x, dmin.y, dmax.z),
        Vec3::new(0.22, 0.0, 0.07),
        "dome min",
    );
    close(
        Vec3::new(dmax.x, dmax.y, dmin.z),
        Vec3::new(0.38, 0.08, 0.23),
        "dome max",
    );
}

/// The mean grey level (0–255, the mean of R, G and B) of the pixels of `rgb` where `mask` is set.
fn mean_grey(rgb: &[u8], mask: &[bool]) -> f64 {
    assert_eq!(rgb.len(), 3 * mask.len());
    let (sum, n) = rgb
        .chunks_exact(3)
        .zip(mask)
        .filter(|(_, m)| **m)
        .fold((0.0, 0usize), |(s, n), (p, _)| {
            (s + (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0, n + 1)
        });
    assert!(n > 50, "too few pixels ({n}) to compare");
    sum / n as f64
}

/// Whitewater in Cycles (docs/blender.md): the 12K dam break with `[whitewater]` to t = 1 s, whose frame 31 is the
/// run-up after the impact on the far wall (x = 2 m). import.py streams frames 30 and 31 as the object
/// `whitewater`, whose Geometry Nodes make two point clouds of spheres of half the particle radius: bubbles
/// with `whitewater_bubbles`, spray and foam with `whitewater_foam`, on each frame the counts of its PLY; `--no-whitewater`
/// leaves it out. Frame 31 rendered (320 × 180, 8 samples) with and without it: where the spray and foam
/// near the far wall project (hysph's camera), the mean grey level read by tests/helpers/read_png.py is
/// higher with whitewater, and where the bubbles project it is lower than there (the dimmer material).
#[test]
fn whitewater_brightens_the_impact_in_cycles() {
    const FRAME: usize = 31;
    let (w, h) = (320u32, 180u32);
    let start = Instant::now();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let scene = root().join("assets/scenes/dam_break_12k.toml");
    let sets = ["whitewater.seed=0", "simulation.end_time=1.0"];
    let frame = FRAME.to_string();
    // Frames 30 and 31 imported, so that the handler swaps the whitewater's mesh; frame 31 rendered.
    let imported = format!("{}-{FRAME}", FRAME - 1);
    for stage in [vec!["whitewater"], vec!["surface", "--frames", &imported]] {
        let mut cmd = hysph();
        cmd.args(&stage).arg(&scene).arg("--out").arg(&out);
        for s in sets {
            cmd.args(["--set", s]);
        }
        let o = run(&mut cmd);
        assert!(
            o.status.success(),
            "{stage:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let cache = out.join("dam_break_12k");
    eprintln!("bake: {:.1} s", start.elapsed().as_secs_f64());

    // Frame 31 is the impact: the water runs up the far wall, and the whitewater is there. The jet's body
    // (its 20th-highest particle within 0.3 m of the wall, not its highest spray particle) stands above
    // 0.5 m, three times the depth of the water at rest (1 m³ over the 4 × 1.5 m floor).
    let fluid = read_particles(&cache.join(format!("sim/frame_{FRAME:04}.ply")))
        .unwrap()
        .x;
    let mut at_wall: Vec<f32> = fluid.iter().filter(|p| p.x > 1.7).map(|p| p.y).collect();
    at_wall.sort_by(|a, b| b.total_cmp(a));
    let run_up = at_wall.get(19).copied().unwrap_or(0.0);
    assert!(
        run_up > 0.5,
        "frame {FRAME}: the water's jet is {run_up} m up the far wall"
    );
    let diffuse =
        hysph::io::diffuse::read(&cache.join(format!("whitewater/whitewater_{FRAME:04}.ply")))
            .unwrap();
    let at_wall = |bubbles: bool| -> Vec<Vec3> {
        diffuse
            .iter()
            .filter(|d| d.x.x > 1.5 && (d.kind == Kind::Bubble) == bubbles)
            .map(|d| d.x)
            .collect()
    };
    let (white, bubbles) = (at_wall(false), at_wall(true));
    assert!(
        white.len() > 1000 && bubbles.len() > 100,
        "frame {FRAME}: {} spray and foam, {} bubbles within 0.5 m of the far wall",
        white.len(),
        bubbles.len()
    );

    let common_args = [
        "--frames",
        &imported,
        "--samples",
        "8",
        "--resolution",
        "320",
        "180",
    ];
    let with = cache.join("blend/with.blend");
    let without = cache.join("blend/without.blend");
    let log = import_blend(&cache, &with, &common_args);
    assert!(
        log.contains("whitewater: 2 diffuse particle files loaded by geometry nodes"),
        "{log}"
    );
    let log = import_blend(
        &cache,
        &without,
        &[&common_args[..], &["--no-whitewater"]].concat(),
    );
    assert!(!log.contains("whitewater:"), "{log}");

    // Cycles' view of the object on frames 30 and 31: two point clouds, the counts and types of each
    // frame's PLY, radii by type and age: r/2 × (0.7 spray, 1 foam, 0.6 bubbles) × (½ + ½ min(age / 0.2 s, 1))
    // (import.py's WHITEWATER_RADIUS, WHITEWATER_SIZE, WHITEWATER_GROW), and their velocity for motion blur.
    let before = (FRAME - 1).to_string();
    let info = blend_info(&with, &[&before, &frame]);
    let base = resolved_radius(&cache) / 2.0;
    let radius = |d: &hysph::whitewater::Diffuse| -> f64 {
        let size = match d.kind {
            Kind::Spray => 0.7,
            Kind::Foam => 1.0,
            Kind::Bubble => 0.6,
        };
        base * size * (0.5 + 0.5 * (d.age as f64 / 0.2).min(1.0))
    };
    for f in [FRAME - 1, FRAME] {
        let clouds = &info["frames"][f.to_string()]["whitewater"];
        let file = cache.join(format!("whitewater/whitewater_{f:04}.ply"));
        let particles = hysph::io::diffuse::read(&file).unwrap();
        let count =
            |f: &dyn Fn(Kind) -> bool| particles.iter().filter(|d| f(d.kind)).count() as u64;
        for (k, (material, points, types)) in [
            ("whitewater_bubbles", count(&|k| k == Kind::Bubble), vec![2]),
            ("whitewater_foam", count(&|k| k != Kind::Bubble), vec![0, 1]),
        ]
        .into_iter()
        .enumerate()
        {
            let c = &clouds[k];
            assert_eq!(c["material"], material, "frame {f}: {clouds}");
            assert_eq!(
                c["points"].as_u64(),
                Some(points),
                "frame {f}: {material}: {clouds}"
            );
            assert_eq!(
                c["types"],
                serde_json::json!(types),
                "frame {f}: {material}: {clouds}"
            );
            let radii: Vec<f64> = particles
                .iter()
                .filter(|d| (d.kind == Kind::Bubble) == (k == 0))
                .map(radius)
                .collect();
            let want = [
                radii.iter().copied().fold(f64::MAX, f64::min),
                radii.iter().copied().fold(f64::MIN, f64::max),
            ];
            for bound in 0..2 {
                let got = c["radius"][bound].as_f64().unwrap();
                assert!(
                    (got - want[bound]).abs() < 1e-6,
                    "{material}: radii {}, want {want:?}",
                    c["radius"]
                );
            }
            assert_eq!(c["has_velocity"], true, "{material}: no velocity");
        }
    }
    assert_ne!(
        info["frames"][&before]["whitewater"][1]["points"],
        info["frames"][&frame]["whitewater"][1]["points"],
        "frames 30 and 31 show as many spray and foam particles"
    );
    let plain_info = blend_info(&without, &[&frame]);
    assert_eq!(
        plain_info["frames"][&frame]["whitewater"],
        serde_json::json!([]),
        "--no-whitewater"
    );
    // Foam on the water surface: where the foam particles float the surface's `foam` (1 − d/3r, d the
    // distance to the nearest one) reaches 1; without whitewater the surface has none.
    let foam = &info["frames"][&frame]["water"][0]["attributes"]["foam"];
    let (top, mean) = (
        foam["max"].as_f64().unwrap(),
        foam["mean"][0].as_f64().unwrap(),
    );
    eprintln!("frame {FRAME}: the surface's foam reaches {top:.3}, mean {mean:.4}");
    assert!(top > 0.9 && mean > 0.0 && mean < 0.5, "{foam}");
    assert!(plain_info["frames"][&frame]["water"][0]["attributes"]["foam"].is_null());
    // Frame 1, before any foam (its whitewater file holds no foam particle): the surface has none. (Geometry
    // Proximity to an empty point set reads distance 0, which once whitened all the water.)
    let first = hysph::io::diffuse::read(&cache.join("whitewater/whitewater_0001.ply")).unwrap();
    assert!(
        first.iter().all(|d| d.kind != Kind::Foam),
        "frame 1 has foam"
    );
    let mut cmd = hysph();
    cmd.args(["surface", "--frames", "1"])
        .arg(&scene)
        .arg("--out")
        .arg(&out);
    for s in sets {
        cmd.args(["--set", s]);
    }
    assert!(run(&mut cmd).status.success());
    let early = cache.join("blend/early.blend");
    import_blend(&cache, &early, &["--frames", "1-1"]);
    let foam = &blend_info(&early, &["1"])["frames"]["1"]["water"][0]["attributes"]["foam"];
    assert_eq!(foam["max"].as_f64(), Some(0.0), "frame 1: {foam}");

    let shot = format!("{FRAME}-{FRAME}");
    let picture = |blend: &Path, name: &str| -> Vec<u8> {
        let dir = tmp.path().join(name);
        let (blend_s, dir_s) = (blend.to_string_lossy(), dir.to_string_lossy());
        let log = bpy(
            &script("render.py"),
            &["--blend", &blend_s, "--out", &dir_s, "--frames", &shot],
        );
        assert!(log.contains(&format!("render.py: frame {FRAME}")), "{log}");
        let (json, rgb) = common::read_png_outside(&dir.join(format!("render_{FRAME:04}.png")));
        assert_eq!(
            (json["width"].as_u64(), json["height"].as_u64()),
            (Some(w as u64), Some(h as u64))
        );
        rgb
    };
    let (lit, plain) = (picture(&with, "with"), picture(&without, "without"));
    let resolved: toml::Value =
        toml::from_str(&fs::read_to_string(cache.join("scene.resolved.toml")).unwrap()).unwrap();
    let camera = scene_camera(&resolved);
    let white_px = mask_of(&camera, w, h, &white, 0);
    let bubble_px = mask_of(&camera, w, h, &bubbles, 0);
    let (white_with, white_without) = (mean_grey(&lit, &white_px), mean_grey(&plain, &white_px));
    let bubbles_with = mean_grey(&lit, &bubble_px);
    eprintln!(
        "impact region ({} pixels): mean grey {white_with:.2} with whitewater, {white_without:.2} \
         without; bubbles ({} pixels) {bubbles_with:.2}; {:.1} s in all",
        white_px.iter().filter(|m| **m).count(),
        bubble_px.iter().filter(|m| **m).count(),
        start.elapsed().as_secs_f64()
    );
    assert!(
        white_with > white_without + 2.5,
        "the whitewater does not brighten the impact: mean grey {white_with:.2} with, \
         {white_without:.2} without"
    );
    assert!(
        bubbles_with < white_with,
        "the bubbles ({bubbles_with:.2}) are not dimmer than the spray and foam ({white_with:.2})"
    );
}

/// `simulation.particle_radius` of a cache's scene.resolved.toml.
fn resolved_radius(cache: &Path) -> f64 {
    let resolved: toml::Value =
        toml::from_str(&fs::read_to_string(cache.join("scene.resolved.toml")).unwrap()).unwrap();
    resolved["simulation"]["particle_radius"]
        .as_float()
        .unwrap()
}

/// The tiny scene's cache (simulation, surfaces; without its VDBs, whose motion-blurred volume is the slow
/// part of a render) with an `[ocean]` of the lighthouse shot's sea state (Hs = 0.2 m, Tp = 1.35 s) whose
/// `ocean` stage writes eight EXR cascades of 64² (the hole over the tank, here the container itself).
fn tiny_with_cascades(tmp: &Path) -> (PathBuf, toml::Value) {
    let out = tmp.join("out");
    let text = fs::read_to_string(root().join("tests/golden/tiny.toml")).unwrap()
        + "[ocean]\nhs = 0.2\ntp = 1.35\nlevel = 0.1\nresolution = 64\n";
    let scene = common::write_scene(tmp, &text);
    common::run_stage("run", &scene, &out, "2", &[]);
    let cache = out.join("tiny");
    assert!(cache.join("ocean/cascades.json").is_file());
    fs::remove_dir_all(cache.join("vdb")).unwrap();
    let resolved =
        toml::from_str(&fs::read_to_string(cache.join("scene.resolved.toml")).unwrap()).unwrap();
    (cache, resolved)
}

/// The .blend renders as a sequence with nothing but `bpy.ops.render.render(animation=True)` in a fresh bpy
/// process that runs no script from the file (tests/helpers/render_plain.py): frames 1–3 at 160 × 90, 8
/// samples. Between frames 1 and 3 the water changes most pixels where the particles project, and the far
/// field (EXR cascades, render-time displacement in geometry nodes) changes pixels far from them. The far
/// field itself: a hole over the tank (no vertex with `blend` 0), `fade` = 1 − blend, `jacobian` and `foam`
/// attributes, `velocity`, and other vertex positions on frame 3 than on frame 1.
#[test]
fn a_plain_render_of_three_frames_moves_the_water_and_the_far_field() {
    let start = Instant::now();
    let tmp = tempfile::tempdir().unwrap();
    let (cache, resolved) = tiny_with_cascades(tmp.path());
    let blend = cache.join("blend/scene.blend");
    let log = import_blend(&cache, &blend, &["--resolution", "160", "90"]);
    assert!(log.contains("ocean: 8 EXR cascades × 7 frames"), "{log}");
    let info = blend_info(&blend, &["1", "3"]);
    assert_eq!(info["text_blocks"], 0);
    let ocean = |f: &str| -> &Value {
        let o = &info["frames"][f]["ocean"];
        assert_eq!(o.as_array().map(Vec::len), Some(1), "frame {f}: {o}");
        &o[0]
    };
    for f in ["1", "3"] {
        let a = &ocean(f)["attributes"];
        assert!(a["blend"]["min"].as_f64().unwrap() > 0.0, "a hole: {a}");
        assert_eq!(a["blend"]["max"].as_f64(), Some(1.0), "{a}");
        let (b, fade) = (
            a["blend"]["mean"][0].as_f64(),
            a["fade"]["mean"][0].as_f64(),
        );
        assert!((b.unwrap() + fade.unwrap() - 1.0).abs() < 1e-5, "{a}");
        assert_eq!(a["jacobian"]["type"], "FLOAT", "{a}");
        let foam = (a["foam"]["min"].as_f64(), a["foam"]["max"].as_f64());
        assert!(foam.0 >= Some(0.0) && foam.1 <= Some(1.0), "{a}");
        assert_eq!(a["velocity"]["type"], "FLOAT_VECTOR", "{a}");
        assert!(a["velocity"]["max"].as_f64().unwrap() > 0.05, "{a}");
        assert_eq!(ocean(f)["material"], "deep_water");
    }
    assert_ne!(
        ocean("1")["hash"],
        ocean("3")["hash"],
        "the far field stands still"
    );

    let dir = tmp.path().join("plain");
    let (blend_s, dir_s) = (blend.to_string_lossy(), dir.to_string_lossy());
    let log = bpy(
        &helper("render_plain.py"),
        &[&blend_s, &dir_s, "1", "3", "160", "90", "8"],
    );
    assert!(log.contains("RENDER_PLAIN texts=0 handlers=0"), "{log}");
    let frame = |f: usize| {
        let png = dir.join(format!("frame_{f:04}.png"));
        RgbImage::read_png(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()))
    };
    let (one, three) = (frame(1), frame(3));
    assert!(dir.join("frame_0002.png").is_file());
    let camera = scene_camera(&resolved);
    let particles = |f: usize| {
        read_particles(&cache.join(format!("sim/frame_{f:04}.ply")))
            .unwrap()
            .x
    };
    let both: Vec<Vec3A> = [particles(1), particles(3)].concat();
    let inside = particle_mask(&camera, &both, 1);
    let far: Vec<bool> = particle_mask(&camera, &both, 12)
        .iter()
        .map(|n| !n)
        .collect();
    let diff = difference(&one, &three);
    let (water, far_field) = (
        changed(&diff, &inside, true, 10.0),
        changed(&diff, &far, true, 10.0),
    );
    eprintln!(
        "frames 1 → 3: {:.0} % of the pixels changed where the particles are, {:.0} % far from them; {:.1} s",
        100.0 * water,
        100.0 * far_field,
        start.elapsed().as_secs_f64()
    );
    assert!(water > 0.3, "the water: {water:.3} of its pixels changed");
    assert!(
        far_field > 0.1,
        "the far field: {far_field:.3} of the pixels far from the water changed"
    );
}

/// OpenImageDenoise (on by default) flattens the noise: frame 1 of the tiny scene at 160 × 90, 16 samples,
/// with and without denoising (`render.py --no-denoise`). Over a flat patch (5 × 5 pixels at the centre of
/// the floor's checker square centred at (0.3125, 0, −0.84375), behind the tank, one colour and lit alike),
/// the pixel standard deviation of the denoised render is at most a third of the noisy one's. The denoised
/// frame is also assembled into an MP4 (`render.py --mp4`).
#[test]
fn denoising_flattens_a_flat_patch() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = run(hysph()
        .arg("run")
        .arg(root().join("tests/golden/tiny.toml"))
        .arg("--out")
        .arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cache = out.join("tiny");
    let resolved: toml::Value =
        toml::from_str(&fs::read_to_string(cache.join("scene.resolved.toml")).unwrap()).unwrap();
    let blend = cache.join("blend/scene.blend");
    import_blend(&cache, &blend, &["--resolution", "160", "90"]);
    let args = ["--samples", "16"];
    // The denoised frame also goes through render.py's MP4 assembly (ffmpeg, H.264).
    let mp4 = tmp.path().join("clean.mp4");
    let mp4_s = mp4.to_string_lossy();
    let clean = render_with(
        &blend,
        &tmp.path().join("clean"),
        &["volume"],
        &[&args[..], &["--mp4", &mp4_s]].concat(),
    );
    let video = fs::read(&mp4).unwrap_or_else(|e| panic!("{}: {e}", mp4.display()));
    assert!(
        video.len() > 1000 && &video[4..8] == b"ftyp",
        "{}: not an MP4",
        mp4.display()
    );
    let noisy = render_with(
        &blend,
        &tmp.path().join("noisy"),
        &["volume"],
        &[&args[..], &["--no-denoise"]].concat(),
    );
    let (x, y, _) = project(
        &scene_camera(&resolved),
        W,
        H,
        Vec3::new(0.3125, 0.0, -0.84375),
    )
    .expect("the patch is in front of the camera");
    let (x, y) = (x.floor() as i64, y.floor() as i64);
    assert!(
        (2..W as i64 - 2).contains(&x) && (2..H as i64 - 2).contains(&y),
        "patch at {x}, {y}"
    );
    let deviation = |img: &RgbImage| -> f64 {
        let grey: Vec<f64> = (y - 2..=y + 2)
            .flat_map(|py| (x - 2..=x + 2).map(move |px| (px as u32, py as u32)))
            .map(|(px, py)| img.get(px, py).iter().map(|c| *c as f64).sum::<f64>() / 3.0)
            .collect();
        let mean = grey.iter().sum::<f64>() / grey.len() as f64;
        (grey.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / grey.len() as f64).sqrt()
    };
    let (d_clean, d_noisy) = (deviation(&clean), deviation(&noisy));
    eprintln!("flat patch at ({x}, {y}): σ {d_clean:.2} denoised, {d_noisy:.2} without");
    assert!(
        d_clean <= d_noisy / 3.0,
        "denoised σ {d_clean:.2}, noisy σ {d_noisy:.2}"
    );
}

/// The seam: a pool filling a 1 m tank with a 0.2 m relaxation band on +x (r = 0.02 m), in a cascade far
/// field. The near-field surface Blender renders has no points within 3 particle radii of the banded wall
/// (the surface mesh itself reaches within 1.3 radii of it: its faces against the wall), keeps its water
/// against the walls without bands, and carries `fade` rising from 0 in the inner region towards 1 in the
/// band, as the far field's `fade` falls there.
#[test]
fn the_near_field_fades_into_the_far_field_without_its_wall_faces() {
    let tmp = tempfile::tempdir().unwrap();
    // The ocean tank with its water filling the tank to the band's level, as a sea would.
    let pool = common::OCEAN_TANK
        .replace("min = [-0.5, 0.0, -0.2]", "min = [-0.5, 0.0, -0.25]")
        .replace("max = [-0.1, 0.4, 0.2]", "max = [0.5, 0.3, 0.25]")
        .replace("output = \"both\"", "output = \"exr\"");
    let scene = common::write_scene(tmp.path(), &pool);
    let out = tmp.path().join("out");
    for stage in ["surface", "ocean"] {
        common::run_stage(stage, &scene, &out, "2", &[]);
    }
    let cache = out.join("oc");
    let raw = hysph::io::ply_mesh::read_ply_mesh(&cache.join("surface/surface_0001.ply")).unwrap();
    let raw_max = raw.vertices.iter().map(|v| v.x).fold(f32::MIN, f32::max);
    let raw_min = raw.vertices.iter().map(|v| v.x).fold(f32::MAX, f32::min);
    let r = 0.02;
    assert!(
        raw_max > 0.5 - 1.3 * r as f32,
        "the surface mesh reaches {raw_max}"
    );
    let blend = cache.join("blend/scene.blend");
    import_blend(&cache, &blend, &["--samples", "4"]);
    let info = blend_info(&blend, &["1", "2"]);
    for f in ["1", "2"] {
        let water = &info["frames"][f]["water"][0];
        let (lo, hi) = (
            water["local_min"][0].as_f64().unwrap(),
            water["local_max"][0].as_f64().unwrap(),
        );
        eprintln!("frame {f}: the surface mesh spans x {raw_min} … {raw_max}; Blender's water {lo} … {hi}");
        assert!(hi < 0.5 - 3.0 * r + 1e-4, "frame {f}: water at x = {hi}");
        assert!(
            (lo - f64::from(raw_min)).abs() < 1e-4,
            "frame {f}: the −x wall's water went: {lo}"
        );
        let fade = &water["attributes"]["fade"];
        assert_eq!(fade["min"].as_f64(), Some(0.0), "{fade}");
        // The kept water reaches 0.5 − 3r = 0.44 m, (0.44 − 0.3)/0.2 = 0.7 into the band.
        let top = fade["max"].as_f64().unwrap();
        assert!(top > 0.5 && top <= 0.7 + 1e-3, "{fade}");
    }
}

/// `--particles` brings the simulation's particles with their frame properties: a guided tank's
/// `guide_weight` reaches Blender as a point attribute, the frame's values, on a cloud of the particle
/// radius that is left out of renders.
#[test]
fn particles_bring_the_guide_weight_to_blender() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::write_scene(tmp.path(), &crate::guide::tank(crate::guide::GUIDE));
    let out = tmp.path().join("out");
    common::run_stage("surface", &scene, &out, "2", &["simulation.end_time=0.1"]);
    let cache = out.join("scene");
    let blend = cache.join("blend/scene.blend");
    let log = import_blend(&cache, &blend, &["--samples", "1", "--particles"]);
    assert!(log.contains("attributes density, guide_weight"), "{log}");
    let info = blend_info(&blend, &["2"]);
    let p = &info["frames"]["2"]["particles"][0];
    let frame = hysph::io::ply::read_particles(&cache.join("sim/frame_0002.ply")).unwrap();
    assert_eq!(p["points"].as_u64().unwrap() as usize, frame.x.len());
    assert!(p["hide_render"].as_bool().unwrap(), "the particles render");
    let radius = p["radius"][1].as_f64().unwrap();
    assert!((radius - 0.02).abs() < 1e-6, "sphere radius {radius}");
    let w: Vec<f32> = (p["guide_weight"]
        .as_array()
        .expect("guide_weight in Blender")
        .iter())
    .map(|v| v.as_f64().unwrap() as f32)
    .collect();
    assert_eq!(&w[..], frame.property("guide_weight").unwrap());
    assert!(w.contains(&0.0) && w.iter().any(|&w| w > 0.999));
}
