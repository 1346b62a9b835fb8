//! The Blender side (pipeline/blender/, docs/blender.md) end to end on the tiny scene: `import.py` builds a
//! .blend from the cache, a fresh Blender process finds one water mesh per frame (a different one on frames
//! 1 and 3) and the VDB sequence, and `render.py` renders PNGs in which the water changes the pixels where
//! the particles project and little elsewhere; rigid bodies, the ocean, and the whitewater of the 12K dam
//! break's impact, which brightens it in Cycles. Needs Debian's `blender` (pipeline/setup.sh installs it).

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

fn blender(args: &[&str]) -> String {
    let t = Instant::now();
    let out = Command::new("blender")
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `blender` ({e}): install it with pipeline/setup.sh (Debian's blender package)")
        });
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "blender {args:?} failed:\n{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let what = args.iter().find(|a| a.ends_with(".py")).unwrap_or(&"");
    eprintln!("blender {what}: {:.1} s", t.elapsed().as_secs_f64());
    text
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
    let import = script("import.py");
    let mut args = vec![
        "-b",
        "--factory-startup",
        "--python-exit-code",
        "1",
        "--python",
        &import,
        "--",
        "--cache",
        &cache_s,
        "--blend",
        &blend_s,
    ];
    args.extend_from_slice(extra);
    blender(&args)
}

/// What a fresh Blender process finds in `blend` on `frames` (tests/helpers/blend_info.py).
fn blend_info(blend: &Path, frames: &[&str]) -> Value {
    let blend_s = blend.to_string_lossy();
    let info_script = root()
        .join("tests/helpers/blend_info.py")
        .to_string_lossy()
        .into_owned();
    let mut args = vec![
        "-b",
        &blend_s,
        "--python-exit-code",
        "1",
        "--python",
        &info_script,
        "--",
    ];
    args.extend_from_slice(frames);
    let text = blender(&args);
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

fn render(blend: &Path, out: &Path, hide: &[&str]) -> RgbImage {
    let (blend, out) = (blend.to_string_lossy(), out.to_string_lossy());
    let mut args = vec!["-b", &blend, "--python-exit-code", "1", "--python"];
    let render = script("render.py");
    args.extend([
        render.as_str(),
        "--",
        "--out",
        &out,
        "--frames",
        "1-1",
        "--samples",
        "6",
    ]);
    args.extend(["--resolution", "160", "90"]);
    for h in hide {
        args.extend(["--hide", h]);
    }
    let log = blender(&args);
    assert!(log.contains("motion blur on"), "{log}");
    let png = PathBuf::from(out.as_ref()).join("render_0001.png");
    let img = RgbImage::read_png(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
    assert_eq!((img.width, img.height), (W, H));
    img
}

#[test]
fn import_and_render_the_tiny_scene() {
    let start = Instant::now();
    let version = blender(&["--version"]);
    eprintln!("{}", version.lines().next().unwrap_or_default());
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
    let log = import_blend(&cache, &blend, &["--samples", "6", "--volume-density", "3"]);
    assert!(log.contains("water: 7 surface meshes streamed"), "{log}");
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
    assert_eq!(
        info["text_blocks"], 1,
        "one text block: the water loader hysph_water.py"
    );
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
    // Each frame its own mesh, loaded from the cache; the first and last held outside the range.
    for (f, name) in [
        ("0", "surface_0001"),
        ("1", "surface_0001"),
        ("3", "surface_0003"),
        ("7", "surface_0007"),
        ("8", "surface_0007"),
    ] {
        assert_eq!(shown(f)["name"], "water", "frame {f}");
        assert_eq!(shown(f)["mesh"], name, "frame {f}");
        assert_eq!(shown(f)["smooth"], true);
        assert_eq!(shown(f)["material"], "water");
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
/// water, with the same material (its whitecap and skirt mixes), and the PLY's `foam` and `blend` as point
/// attributes (`fade` = 1 − blend), on each frame its own mesh.
#[test]
fn the_ocean_reaches_blender_with_the_water_material() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("scene.toml");
    // A lower foam threshold than the default, so the mild sea has whitecaps.
    let text =
        common::OCEAN_TANK.replace("extent = 4.0\n", "extent = 4.0\nfoam_threshold = 0.98\n");
    fs::write(&scene, text).unwrap();
    let out = tmp.path().join("out");
    let o = run(hysph().arg("run").arg(&scene).arg("--out").arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let cache = out.join("oc");
    let blend = cache.join("blend/scene.blend");
    let log = import_blend(&cache, &blend, &["--samples", "4"]);
    assert!(log.contains("ocean: 4 far-field meshes streamed"), "{log}");
    let info = blend_info(&blend, &["1", "4"]);
    assert_eq!(
        info["text_blocks"], 1,
        "one loader for the water and the ocean"
    );
    for f in ["1", "4"] {
        let frame = &info["frames"][f];
        let ocean = frame["ocean"].as_array().unwrap();
        assert_eq!(ocean.len(), 1, "frame {f}: one ocean: {ocean:?}");
        let ocean = &ocean[0];
        assert_eq!(ocean["name"], "ocean");
        assert_eq!(ocean["mesh"], format!("ocean_000{f}"));
        assert_eq!(ocean["material"], "water");
        assert_eq!(frame["water"][0]["material"], "water");
        let nodes = ocean["nodes"].as_array().unwrap();
        for n in ["whitecaps", "whitecaps_foam", "skirt", "skirt_fade"] {
            assert!(nodes.iter().any(|x| x == n), "no node {n}: {nodes:?}");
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
        log.contains("whitewater: 2 diffuse particle files streamed"),
        "{log}"
    );
    let log = import_blend(
        &cache,
        &without,
        &[&common_args[..], &["--no-whitewater"]].concat(),
    );
    assert!(!log.contains("whitewater:"), "{log}");

    // Cycles' view of the object on frames 30 and 31: two point clouds, the counts and types of each
    // frame's PLY, radius r/2.
    let before = (FRAME - 1).to_string();
    let info = blend_info(&with, &[&before, &frame]);
    let r = resolved_radius(&cache) / 2.0;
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
            for bound in 0..2 {
                let got = c["radius"][bound].as_f64().unwrap();
                assert!((got - r).abs() < 1e-6, "{material}: radius {got}, want {r}");
            }
        }
    }
    assert_ne!(
        info["frames"][&before]["whitewater"][1]["points"],
        info["frames"][&frame]["whitewater"][1]["points"],
        "frames 30 and 31 show as many spray and foam particles"
    );
    assert_eq!(
        blend_info(&without, &[&frame])["frames"][&frame]["whitewater"],
        serde_json::json!([]),
        "--no-whitewater"
    );

    let shot = format!("{FRAME}-{FRAME}");
    let picture = |blend: &Path, name: &str| -> Vec<u8> {
        let dir = tmp.path().join(name);
        let (blend_s, dir_s) = (blend.to_string_lossy(), dir.to_string_lossy());
        let render = script("render.py");
        let log = blender(&[
            "-b",
            &blend_s,
            "--python-exit-code",
            "1",
            "--python",
            &render,
            "--",
            "--out",
            &dir_s,
            "--frames",
            &shot,
        ]);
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
