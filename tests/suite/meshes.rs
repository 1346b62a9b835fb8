//! Mesh boundaries and fluid from meshes: the Poisson-disk samples cover the lighthouse, no water ends up
//! inside the lighthouse or the hull in a dam break onto them, fluid fills a closed mesh, the sample cache
//! is used, and bad geometry gives errors that name the scene file, the key and the mesh file's line.

use crate::common;
use glam::{DVec3, Vec3};
use hysph::geometry::{obj, sampling::poisson_disk, Mesh};
use hysph::scene::geometry::{sample_local, SAMPLE_DISTANCE};
use hysph::scene::sampling::Solid;
use hysph::sph::kernel::CubicSpline;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn asset(name: &str) -> PathBuf {
    common::root().join("assets/meshes").join(name)
}

fn lighthouse() -> Mesh {
    obj::load(&asset("lighthouse.obj")).unwrap().mesh
}

/// Points on `mesh` spread by area, `per_area` per m² (deterministic), plus every vertex.
fn surface_points(mesh: &Mesh, per_area: f64) -> Vec<Vec3> {
    let mut out: Vec<Vec3> = mesh.points();
    for (n, &t) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = mesh.corners(t);
        let k = (mesh.triangle_area(t) * per_area).ceil() as usize;
        for i in 0..k {
            // A low-discrepancy spread over the triangle, different per triangle.
            let u = ((i as f64 + 0.5) * 0.618_033_988_75 + n as f64 * 0.1).fract();
            let v = ((i as f64 + 0.5) / k as f64 + n as f64 * 0.37).fract();
            let (u, v) = if u + v > 1.0 {
                (1.0 - u, 1.0 - v)
            } else {
                (u, v)
            };
            out.push((a + u * (b - a) + v * (c - a)).as_vec3());
        }
    }
    out
}

/// Samples binned in cells of `cell`, for nearest-sample queries.
struct Bins {
    cell: f32,
    map: HashMap<[i32; 3], Vec<Vec3>>,
}

impl Bins {
    fn new(points: &[Vec3], cell: f32) -> Self {
        let mut map: HashMap<[i32; 3], Vec<Vec3>> = HashMap::new();
        for &p in points {
            map.entry(Self::key(p, cell)).or_default().push(p);
        }
        Self { cell, map }
    }
    fn key(p: Vec3, cell: f32) -> [i32; 3] {
        (p / cell).floor().as_ivec3().to_array()
    }
    /// Distance to the nearest binned point within two cells (∞ if none), and whether `skip` was seen.
    fn nearest(&self, p: Vec3, skip_self: bool) -> f32 {
        let c = Self::key(p, self.cell);
        let mut best = f32::INFINITY;
        for dz in -2..=2 {
            for dy in -2..=2 {
                for dx in -2..=2 {
                    for q in self
                        .map
                        .get(&[c[0] + dx, c[1] + dy, c[2] + dz])
                        .into_iter()
                        .flatten()
                    {
                        let d = (*q - p).length();
                        if !(skip_self && d == 0.0) {
                            best = best.min(d);
                        }
                    }
                }
            }
        }
        best
    }
}

/// The lighthouse at the 59K scene's spacing (r = 0.0125 m): every surface point has a sample within
/// 1.5 × spacing, and no two samples are closer than 0.5 × spacing.
#[test]
fn samples_cover_the_lighthouse() {
    let spacing = 0.025f32;
    let mesh = lighthouse();
    let samples = poisson_disk(&mesh, SAMPLE_DISTANCE * spacing as f64, 1);
    let bins = Bins::new(&samples, spacing);
    let closest = samples
        .iter()
        .map(|&p| bins.nearest(p, true))
        .fold(f32::INFINITY, f32::min);
    assert!(
        closest >= 0.5 * spacing,
        "two samples {closest} m apart, below half the spacing"
    );
    let probes = surface_points(&mesh, 40.0 / (spacing * spacing) as f64);
    let worst = probes
        .iter()
        .map(|&p| bins.nearest(p, false))
        .fold(0.0f32, f32::max);
    assert!(
        worst <= 1.5 * spacing,
        "a surface point {worst} m from the nearest sample ({} probes, {} samples)",
        probes.len(),
        samples.len()
    );
    eprintln!(
        "{} samples, closest pair {:.4} m, farthest surface point {:.4} m ({} probes)",
        samples.len(),
        closest,
        worst,
        probes.len()
    );
}

/// Water next to a sampled flat plate is near rest density: Akinci's volumes make up for the irregular
/// sampling, within what one layer allows. Measured: the first fluid layer is 5.9 % over-dense on average
/// (up to 8.6 % over single samples); docs/geometry.md.
#[test]
fn akinci_volumes_give_near_rest_density_at_a_sampled_wall() {
    let d = 0.025f32;
    let kernel = CubicSpline::new(2.0 * d);
    let plate = Mesh::new(
        vec![
            glam::Vec3A::new(-0.5, 0.0, -0.5),
            glam::Vec3A::new(0.5, 0.0, -0.5),
            glam::Vec3A::new(0.5, 0.0, 0.5),
            glam::Vec3A::new(-0.5, 0.0, 0.5),
        ],
        vec![[0, 2, 1], [0, 3, 2]],
    );
    let s = sample_local(&plate, SAMPLE_DISTANCE * d as f64, &kernel);
    let v = hysph::sph::boundary::lattice_volume(&kernel, d);
    // A fluid lattice above the plate, its first layer one spacing up.
    let fluid: Vec<Vec3> = (-6..=6)
        .flat_map(|i| {
            (1..8).flat_map(move |j| {
                (-6..=6).map(move |k| Vec3::new(i as f32, j as f32, k as f32) * d)
            })
        })
        .collect();
    let (mut worst, mut mean) = (0.0f64, 0.0f64);
    for i in -2..=2 {
        for k in -2..=2 {
            let p = Vec3::new(i as f32, 1.0, k as f32) * d;
            let f: f64 = fluid
                .iter()
                .map(|q| v as f64 * kernel.w((p - *q).length()) as f64)
                .sum();
            let b: f64 = (s.x.iter().zip(&s.volume))
                .map(|(q, &vb)| vb as f64 * kernel.w((glam::Vec3A::from(p) - *q).length()) as f64)
                .sum();
            worst = worst.max((f + b - 1.0).abs());
            mean += (f + b - 1.0) / 25.0;
        }
    }
    // Measured mean 0.0592, worst 0.0862. The sampling is seeded, so these move only when the sampler or
    // the volumes change; the bounds leave a tenth of each for such changes.
    assert!(
        mean.abs() < 0.065 && worst < 0.095,
        "ρ/ρ0 − 1 next to the plate: mean {mean:.4}, worst {worst:.4}"
    );
}

fn mesh_scene(body: &str, end_time: f64, r: f64) -> String {
    format!(
        r#"
[simulation]
particle_radius = {r}
end_time = {end_time}
fps = 10.0

[container]
min = [-0.8, 0.0, -0.4]
max = [0.8, 1.2, 0.4]

[[fluid]]
min = [-0.8, 0.0, -0.4]
max = [-0.32, 0.72, 0.4]
{body}
"#
    )
}

/// Runs a small dam break onto the scene's first mesh boundary and checks after every step that the
/// boundary particles alone kept the water out (the non-penetration step, sph::collision, moved no
/// particle) and that no fluid particle is inside the mesh; returns how many particles came within 2
/// spacings of it.
fn no_fluid_inside(body: &str, what: &str, solver: &str) -> usize {
    let end = 1.0;
    let loaded = common::scene(
        &mesh_scene(body, end, 0.02),
        &[&format!("simulation.solver={solver}")],
    );
    let what = format!("{what} ({solver})");
    let mesh = loaded.boundary_meshes().unwrap().remove(0).placed();
    let solid = Solid::new(&mesh);
    let mut sim = loaded.build().unwrap();
    let mut near = std::collections::BTreeSet::new();
    while end - sim.time > 1e-9 {
        let st = sim
            .step(end - sim.time)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(
            st.pushed_out,
            0,
            "{what}: the non-penetration step moved {} particles (up to {:.3} r) at t = {:.3} s",
            st.pushed_out,
            st.pushed_out_depth / 0.02,
            sim.time
        );
        for (i, x) in sim.fluid.x.iter().enumerate() {
            let p = Vec3::from(*x);
            assert!(
                !solid.contains(p),
                "{what}: fluid particle {} is inside at {p}, t = {:.3} s",
                sim.fluid.id[i],
                sim.time
            );
            if solid.within(p, 0.08) {
                near.insert(sim.fluid.id[i]);
            }
        }
    }
    near.len()
}

#[test]
fn no_fluid_enters_the_lighthouse() {
    let body = format!(
        "[[boundaries]]\nmesh = {:?}\ntranslate = [0.3, 0.0, 0.0]\nscale = 0.8\n",
        asset("lighthouse.obj")
    );
    for solver in ["hysph", "dfsph"] {
        let hit = no_fluid_inside(&body, "lighthouse", solver);
        assert!(
            hit > 200,
            "{solver}: the wave barely reached the lighthouse ({hit} particles near it)"
        );
    }
}

#[test]
fn no_fluid_enters_the_hull() {
    // Length across the tank (along z), beam 0.25 m, deck 0.25 m high, keel on the floor.
    let body = format!(
        "[[boundaries]]\nmesh = {:?}\ntranslate = [0.3, 0.0, 0.0]\nrotate = [0.0, 90.0, 0.0]\nscale = [0.7, 2.5, 2.5]\n",
        asset("wigley_hull.obj")
    );
    for solver in ["hysph", "dfsph"] {
        let hit = no_fluid_inside(&body, "hull", solver);
        assert!(
            hit > 200,
            "{solver}: the wave barely reached the hull ({hit} particles near it)"
        );
    }
}

#[test]
fn fluid_fills_a_closed_mesh() {
    let toml = format!(
        r#"
[simulation]
particle_radius = 0.02

[container]
min = [-1.0, 0.0, -1.0]
max = [1.0, 1.0, 1.0]

[[fluid]]
mesh = {:?}
scale = 0.5
velocity = [0.0, -1.0, 0.0]
"#,
        asset("hemisphere.obj")
    );
    let loaded = common::scene(&toml, &[]);
    let p = loaded.prepare().unwrap();
    let d = 0.04f64;
    let volume = 2.0 / 3.0 * std::f64::consts::PI * 0.125;
    let expected = volume / (d * d * d);
    let n = p.fluid_x.len() as f64;
    assert!(
        (n / expected - 1.0).abs() < 0.08,
        "{n} particles for {expected:.0} lattice cells of the hemisphere's volume"
    );
    assert!(p.fluid_v.iter().all(|v| v.y == -1.0));
    for x in &p.fluid_x {
        let r = DVec3::new(x.x as f64, x.y as f64, x.z as f64).length();
        assert!(r < 0.5 && x.y > 0.0, "{x} is outside the hemisphere");
    }
}

/// The import stage's mesh cache: a second import of a changed scene with the same mesh reads the samples
/// instead of sampling, and gets the same particles.
#[test]
fn cache_hit_avoids_resampling() {
    let tmp = tempfile::tempdir().unwrap();
    let body = format!(
        "[[boundaries]]\nmesh = {:?}\ntranslate = [0.3, 0.0, 0.0]\nscale = 0.8\n",
        asset("lighthouse.obj")
    );
    let loaded = common::scene(&mesh_scene(&body, 0.5, 0.02), &[]);
    let (first, r1) = loaded.prepare_in(Some(tmp.path())).unwrap();
    assert!(!r1[0].cached);
    let files: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().collect();
    assert_eq!(files.len(), 1);
    // Another placement of the same mesh and scale shares the sampling.
    let moved = common::scene(
        &mesh_scene(&body, 0.5, 0.02),
        &["boundaries[0].translate=[0.35, 0.0, 0.05]"],
    );
    let (second, r2) = moved.prepare_in(Some(tmp.path())).unwrap();
    assert!(r2[0].cached, "the second import resampled");
    assert_eq!(first.boundary.volume, second.boundary.volume);
    let (again, _) = loaded.prepare_in(Some(tmp.path())).unwrap();
    assert_eq!(
        again, first,
        "samples from the cache differ from fresh ones"
    );
    assert_eq!(loaded.prepare().unwrap(), first);
    // A damaged cache file is not used: the mesh is sampled again, with the same result.
    let f = std::fs::read_dir(tmp.path())
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let mut bytes = std::fs::read(&f).unwrap();
    bytes[100] ^= 0xff;
    std::fs::write(&f, &bytes).unwrap();
    let (fixed, r3) = loaded.prepare_in(Some(tmp.path())).unwrap();
    assert!(!r3[0].cached);
    assert_eq!(fixed, first);
}

/// Mesh scenes import to the same bytes on 1 and 2 threads.
#[test]
fn mesh_import_is_deterministic() {
    let scene = common::root().join("assets/scenes/dam_break_59k_lighthouses.toml");
    let mut hashes = Vec::new();
    for threads in ["1", "2"] {
        let tmp = tempfile::tempdir().unwrap();
        let o = common::run(
            common::hysph()
                .env("RAYON_NUM_THREADS", threads)
                .arg("import")
                .arg(&scene)
                .arg("--out")
                .arg(tmp.path()),
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let dir = tmp.path().join("dam_break_59k_lighthouses/import");
        hashes.push(
            ["fluid.bin", "boundary.bin"]
                .map(|f| blake3::hash(&std::fs::read(dir.join(f)).unwrap())),
        );
    }
    assert_eq!(hashes[0], hashes[1]);
}

/// `hysph check` on a scene with `body` added to a small tank; returns (success, stderr).
fn check(dir: &Path, body: &str) -> (bool, String) {
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, mesh_scene(body, 0.5, 0.02)).unwrap();
    let o = common::run(common::hysph().arg("check").arg(&scene));
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn bad_geometry_gives_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    let tetra = "v 0 0 0\nv 0.2 0 0\nv 0 0.2 0\nv 0 0 0.2\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    write("malformed.obj", "v 0 0 0\nv 0.2 0 0\nv 0 zero 0\nf 1 2 3\n");
    write("nan.obj", "v 0 0 0\nv 0.2 0 0\nv 0 NaN 0\nf 1 2 3\n");
    write("empty.obj", "# no faces\nv 0 0 0\n");
    write(
        "open.obj",
        "v 0 0 0\nv 0.2 0 0\nv 0 0.2 0\nv 0 0 0.2\nf 1 3 2\nf 1 2 4\nf 1 4 3\n",
    );
    write("tetra.obj", tetra);
    write("degenerate.obj", &format!("{tetra}f 1 1 2\nf 2 3 3\n"));
    let boundary =
        |file: &str| format!("[[boundaries]]\nmesh = \"{file}\"\ntranslate = [0.3, 0.1, 0.0]\n");
    let cases = [
        (
            boundary("missing.obj"),
            "boundaries[0].mesh",
            "missing.obj: cannot read the mesh file",
        ),
        (
            boundary("malformed.obj"),
            "boundaries[0].mesh",
            "malformed.obj:3: a vertex (`v`) needs three numbers",
        ),
        (
            boundary("nan.obj"),
            "boundaries[0].mesh",
            "nan.obj:3: vertex `v 0 NaN 0` has a coordinate that is not a finite number",
        ),
        (
            boundary("empty.obj"),
            "boundaries[0].mesh",
            "empty.obj: the mesh has no faces",
        ),
        (
            "[[fluid]]\nmesh = \"open.obj\"\ntranslate = [0.3, 0.1, 0.0]\n".to_string(),
            "fluid[1].mesh",
            "open.obj: the mesh must be closed to fill it with fluid, but it has a hole",
        ),
        (
            "[[boundaries]]\nmesh = \"tetra.obj\"\nscale = [1.0, -1.0, 1.0]\n".to_string(),
            "boundaries[0].scale",
            "must be a number > 0 or three numbers > 0",
        ),
        (
            "[[fluid]]\nmesh = \"tetra.obj\"\nmin = [0.0, 0.0, 0.0]\n".to_string(),
            "fluid[1].mesh",
            "either a box (min and max) or a mesh, not both",
        ),
        (
            "[[fluid]]\nmesh = \"tetra.obj\"\ntranslate = [0.7, 0.0, 0.0]\n".to_string(),
            "fluid[1].mesh",
            "not inside the container",
        ),
    ];
    for (body, key, message) in cases {
        let (ok, err) = check(dir, &body);
        assert!(!ok, "{body}: accepted");
        let scene = dir.join("scene.toml").display().to_string();
        assert!(
            err.contains(&scene) && err.contains(key) && err.contains(message),
            "{body}: the error\n{err}\nshould name {scene}, {key} and say `{message}`"
        );
    }
    // A closed tetrahedron with two degenerate triangles: accepted, with a warning that counts them.
    let (ok, err) = check(dir, &boundary("degenerate.obj"));
    assert!(ok, "{err}");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, mesh_scene(&boundary("degenerate.obj"), 0.5, 0.02)).unwrap();
    let o = common::run(
        common::hysph()
            .arg("import")
            .arg(&scene)
            .arg("--out")
            .arg(dir.join("out")),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning")
            && err.contains("boundaries[0].mesh")
            && err.contains("2 degenerate triangles"),
        "{err}"
    );
}

/// The mesh scenes of assets/scenes load, check, import and take their first steps.
#[test]
fn mesh_scenes_run() {
    for name in [
        "dam_break_59k_lighthouses",
        "lighthouse",
        "hemisphere_obstacle",
        "ship_hull",
    ] {
        let file = common::root().join(format!("assets/scenes/{name}.toml"));
        let loaded = hysph::scene::load(&file, &[]).unwrap();
        loaded.check_meshes().unwrap();
        let (p, reports) = loaded.prepare_in(None).unwrap();
        assert!(
            !reports.is_empty() && reports.iter().all(|r| r.particles > 100),
            "{name}"
        );
        assert!(
            p.fluid_x.len() > 30_000,
            "{name}: {} fluid particles",
            p.fluid_x.len()
        );
        let mut sim = loaded.build_from(p).unwrap();
        for _ in 0..2 {
            sim.step(1.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
}
