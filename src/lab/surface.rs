//! `hysph bench reconstruct`: particle frames (by default the 59K dam break's splashing frame at t = 0.6 s
//! and the still pool at 1.5 s) reconstructed by our surface stage once per method ([`methods`]) and by the
//! splashsurf CLI with its recommended smoothing ([`SPLASHSURF_FLAGS`]), at equal cube size and smoothing
//! length. Each is timed and measured — triangles, mesh volume against the particles', connected
//! components, determinism, and a still pool's flatness ([`crate::surface::quality`]) — and written as the
//! `reconstruct` section of docs/benchmarks.md.

use super::report::{self, Table};
use crate::geometry::Mesh;
use crate::pipeline::layout;
use crate::pipeline::progress::LogFormat;
use crate::scene;
use crate::surface::quality::{self, Flatness, Pool};
use crate::surface::{Method, Parameters};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// splashsurf's recommended weighted smoothing (its 0.14 README, "Weighted surface smoothing"), beside the
/// shared `-r -l -c` and [`SPLASHSURF_ISO`].
pub const SPLASHSURF_FLAGS: &[&str] = &[
    "--subdomain-grid=on",
    "--mesh-cleanup=on",
    "--mesh-smoothing-weights=on",
    "--mesh-smoothing-iters=25",
    "--normals=on",
    "--normals-smoothing-iters=10",
];

/// splashsurf's iso value (`-t`), its README's choice for its field.
pub const SPLASHSURF_ISO: f32 = 0.6;

/// Our methods, each a label and the scene's `[surface]` parameters with that method: both kernels with
/// the scene's smoothing, and the isotropic kernels with 5 Taubin pairs (the surface stage of 0.3.0 before
/// anisotropic kernels and feature-aware smoothing).
pub fn methods(base: &Parameters) -> Vec<(&'static str, Parameters)> {
    let with = |method| Parameters {
        method,
        ..base.clone()
    };
    vec![
        (
            "isotropic, Taubin 5",
            Parameters {
                smoothing_weights: false,
                smoothing_iterations: 5,
                ..with(Method::Isotropic)
            },
        ),
        ("isotropic", with(Method::Isotropic)),
        ("anisotropic", with(Method::Anisotropic)),
    ]
}

/// One method's figures on one frame.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MethodFigures {
    /// Our method's label, or "splashsurf".
    pub method: String,
    /// Best of the repeats, ms: read the frame, reconstruct, write the PLY (splashsurf: its whole process).
    pub ms: f64,
    pub triangles: usize,
    /// Mesh volume over the particles' lattice volume ([`quality::volume_ratio`]).
    pub volume_ratio: f64,
    pub components: usize,
    /// Every repeat wrote the same bytes.
    pub deterministic: bool,
    /// The top face's flatness, on a still pool's frame.
    pub flatness: Option<Flatness>,
    /// Our steps' times in the best repeat.
    pub timings: Option<crate::surface::Timings>,
}

/// One particle frame and the figures of every method on it.
#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameFigures {
    pub frame: String,
    /// Time of the frame, s.
    pub time: f64,
    pub particles: usize,
    /// Particle radius r, m.
    pub radius: f32,
    /// Ours in [`methods`] order, then splashsurf if installed.
    pub methods: Vec<MethodFigures>,
}

/// The measures of a mesh that do not depend on how it was made.
fn measured(
    method: &str,
    mesh: &Mesh,
    particles: usize,
    radius: f32,
    pool: Option<&Pool>,
) -> MethodFigures {
    MethodFigures {
        method: method.into(),
        ms: 0.0,
        triangles: mesh.triangles.len(),
        volume_ratio: quality::volume_ratio(mesh, particles, radius),
        components: mesh.connected_components(),
        deterministic: true,
        flatness: pool.and_then(|p| quality::flatness(mesh, p)),
        timings: None,
    }
}

/// Our reconstruction of `frame` (particle radius `radius`) with `p`, `repeats` times, writing into `work`.
pub fn ours(
    frame: &Path,
    radius: f32,
    (label, p): (&str, &Parameters),
    repeats: usize,
    work: &Path,
    pool: Option<&Pool>,
) -> anyhow::Result<(usize, MethodFigures)> {
    std::fs::create_dir_all(work)?;
    let mut best = (f64::INFINITY, Default::default());
    let mut hashes = Vec::new();
    let mut last = None;
    for k in 0..repeats {
        let out = work.join(format!("{label}_{k}.ply"));
        let t = Instant::now();
        let f = crate::io::ply::read_particles(frame)?;
        let (mesh, tm) = crate::surface::reconstruct_timed(&f.x, radius, p);
        crate::io::mesh::write_ply(&out, &mesh, "hysph bench")?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if ms < best.0 {
            best = (ms, tm);
        }
        hashes.push(blake3::hash(&std::fs::read(&out)?));
        last = Some((f.x.len(), mesh));
    }
    let (particles, mesh) = last.ok_or_else(|| anyhow::anyhow!("no repeats"))?;
    let mut figs = measured(label, &mesh, particles, radius, pool);
    figs.ms = best.0;
    figs.timings = Some(best.1);
    figs.deterministic = hashes.windows(2).all(|w| w[0] == w[1]);
    Ok((particles, figs))
}

/// The splashsurf CLI's `--version` line ("splashsurf 0.14.1"), if it runs here.
pub fn splashsurf_version() -> Option<String> {
    let o = std::process::Command::new("splashsurf")
        .arg("--version")
        .output()
        .ok()?;
    o.status
        .success()
        .then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

/// The splashsurf CLI on `frame` with our cube size and smoothing length, [`SPLASHSURF_ISO`] and
/// [`SPLASHSURF_FLAGS`], on as many threads as ours, `repeats` times; its last mesh is measured.
pub fn splashsurf(
    frame: &Path,
    radius: f32,
    p: &Parameters,
    (particles, repeats): (usize, usize),
    work: &Path,
    pool: Option<&Pool>,
) -> anyhow::Result<MethodFigures> {
    use anyhow::Context;
    std::fs::create_dir_all(work)?;
    let mut best = f64::INFINITY;
    let mut hashes = Vec::new();
    let mut out = PathBuf::new();
    for k in 0..repeats {
        out = work.join(format!("splashsurf_{k}.ply"));
        let t = Instant::now();
        let status = std::process::Command::new("splashsurf")
            .arg("reconstruct")
            .arg(frame)
            .arg(format!("-r={radius}"))
            .arg(format!("-l={}", p.smoothing_length))
            .arg(format!("-c={}", p.cube_size))
            .arg(format!("-t={SPLASHSURF_ISO}"))
            .arg(format!("-n={}", rayon::current_num_threads()))
            .args(SPLASHSURF_FLAGS)
            .arg("-o")
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .context("running splashsurf")?;
        anyhow::ensure!(status.success(), "splashsurf failed on {}", frame.display());
        best = best.min(t.elapsed().as_secs_f64() * 1e3);
        hashes.push(blake3::hash(&std::fs::read(&out)?));
    }
    let mesh = crate::io::ply_mesh::read_ply_mesh(&out)?;
    let mut figs = measured("splashsurf", &mesh, particles, radius, pool);
    figs.ms = best;
    figs.deterministic = hashes.windows(2).all(|w| w[0] == w[1]);
    Ok(figs)
}

/// Where a still pool's flatness is measured, if the scene is one: a single box of water filling the
/// container's floor, nothing else in the tank. The rectangle keeps 10 r from the walls; the level is the
/// block's top.
pub fn pool_of(s: &scene::Scene) -> Option<Pool> {
    let [block] = &s.fluid[..] else { return None };
    let (lo, hi) = (block.min?, block.max?);
    let (c, r) = (&s.container, s.simulation.particle_radius);
    let fills = |a: usize| lo[a] <= c.min[a] && hi[a] >= c.max[a];
    let alone = s.obstacle.is_empty()
        && s.rigid_bodies.is_empty()
        && s.boundaries.is_empty()
        && s.hemisphere.is_empty();
    (alone && fills(0) && fills(2)).then(|| {
        let inset = |a: usize| [(c.min[a] + 10.0 * r) as f32, (c.max[a] - 10.0 * r) as f32];
        Pool {
            x: inset(0),
            z: inset(2),
            floor: c.min[1] as f32,
            level: hi[1] as f32,
        }
    })
}

/// The frame rate to simulate at and the number of the frame at `time` (frame F at (F − 1) / fps): the
/// scene's own `fps` where `time` is one of its frames, so the frame is the one `hysph sim` writes; else one
/// frame after the first.
fn frame_at(time: f64, fps: f64) -> (f64, usize) {
    let k = (time * fps).round();
    match k >= 1.0 && (k / fps - time).abs() <= 1e-9 * time {
        true => (fps, k as usize + 1),
        false => (1.0 / time, 2),
    }
}

/// A frame to reconstruct: a scene's frame at `time`.
#[derive(Clone, Debug)]
pub struct Case {
    pub scene: PathBuf,
    /// s.
    pub time: f64,
}

/// What `hysph bench reconstruct` reconstructs, and where.
pub struct Bench<'a> {
    pub cases: &'a [Case],
    /// Cache root of the simulated frames.
    pub out: &'a Path,
    /// Markdown report ("-" for none).
    pub report: &'a Path,
    /// Overrides for every scene.
    pub sets: &'a [String],
}

impl Bench<'_> {
    /// Simulates each scene to its time (cached under `out`), then reconstructs that frame by each of our
    /// methods and by splashsurf; prints the figure lines and writes the report section.
    pub fn run(&self, log: LogFormat) -> anyhow::Result<()> {
        let mut figs = Vec::new();
        let mut params = None;
        let peer = splashsurf_version();
        for case in self.cases {
            let mut all = self.sets.to_vec();
            let fps = scene::load(&case.scene, &all)?.scene.simulation.fps;
            let (fps, number) = frame_at(case.time, fps);
            all.push(format!("simulation.end_time={}", case.time));
            all.push(format!("simulation.fps={fps}"));
            let loaded = scene::load(&case.scene, &all)?;
            crate::pipeline::run::simulation(&loaded, self.out, log)?;
            let frame = layout::stage_dir(self.out, &loaded.name, layout::SIM)
                .join(layout::frame_name(number));
            let radius = loaded.scene.simulation.particle_radius as f32;
            let work = layout::scene_dir(self.out, &loaded.name).join("bench-reconstruct");
            let pool = pool_of(&loaded.scene);
            let p = loaded.scene.surface.clone();
            let mut frame_figs = FrameFigures {
                frame: frame.display().to_string(),
                time: case.time,
                particles: 0,
                radius,
                methods: Vec::new(),
            };
            for (label, q) in methods(&p) {
                eprintln!("[bench] {label}: {} …", frame.display());
                let (n, m) = ours(&frame, radius, (label, &q), 3, &work, pool.as_ref())?;
                frame_figs.particles = n;
                frame_figs.methods.push(m);
            }
            if peer.is_some() {
                eprintln!("[bench] splashsurf: {} …", frame.display());
                let n = frame_figs.particles;
                let m = splashsurf(&frame, radius, &p, (n, 3), &work, pool.as_ref())?;
                frame_figs.methods.push(m);
            }
            figs.push(frame_figs);
            params = Some(p);
        }
        let lines = surface_lines(&figs);
        for l in &lines {
            println!("{l}");
        }
        if report::wanted(self.report) {
            let params = params.unwrap_or_default();
            let machine = report::Machine::now();
            let md = section(&machine, &params, peer.as_deref(), &figs, &lines);
            report::write_bench_section(self.report, "reconstruct", &md)?;
        }
        Ok(())
    }
}

/// The flatness as "mean tilt T° over N vertices, height std S r".
fn flatness_text(f: &Flatness, radius: f32) -> String {
    format!(
        "mean tilt {:.2}° over {} vertices, height std {:.3} r",
        f.mean_tilt_deg,
        f.vertices,
        f.height_std / radius as f64
    )
}

/// One line per frame and method, for the terminal and the closing notes.
pub fn surface_lines(figs: &[FrameFigures]) -> Vec<String> {
    let mut lines = Vec::new();
    for f in figs {
        for m in &f.methods {
            let steps = m.timings.map_or(String::new(), |t| {
                format!(
                    " (kernels {:.0}, density map {:.0}, marching cubes {:.0}, merge {:.0}, smoothing \
                     weights {:.0}, smoothing and normals {:.0})",
                    t.kernels,
                    t.density_map,
                    t.marching_cubes,
                    t.merge,
                    t.smoothing_weights,
                    t.smoothing_and_normals
                )
            });
            let flat = m.flatness.map_or(String::new(), |fl| {
                format!("; {}", flatness_text(&fl, f.radius))
            });
            lines.push(format!(
                "{} (t = {} s, {} particles) {}: {:.0} ms{steps}, {} triangles, volume {:.3} of the \
                 particles', {} components, deterministic {}{flat}",
                f.frame,
                f.time,
                f.particles,
                m.method,
                m.ms,
                m.triangles,
                m.volume_ratio,
                m.components,
                m.deterministic
            ));
        }
        if !f.methods.iter().any(|m| m.method == "splashsurf") {
            lines.push(format!(
                "{}: splashsurf not installed (cargo install splashsurf)",
                f.frame
            ));
        }
    }
    lines
}

/// Our mesh smoothing as the section says it.
fn smoothing_text(p: &Parameters) -> String {
    match p.smoothing_weights {
        true => format!(
            "{} feature-aware smoothing iterations (weights from {} to {} neighbours)",
            p.smoothing_iterations, p.splash_neighbours, p.calm_neighbours
        ),
        false => format!("{} Taubin smoothing passes", p.smoothing_iterations),
    }
}

/// The report section: the settings of every reconstruction, one row per frame and method, the figure
/// lines.
fn section(
    machine: &report::Machine,
    p: &Parameters,
    splashsurf: Option<&str>,
    figs: &[FrameFigures],
    lines: &[String],
) -> String {
    let mut md = format!(
        "## Surface reconstruction: ours against the splashsurf CLI\n\n\
         Machine: {} cores, {} threads for ours and for splashsurf (`-n`). Cube size {} r and smoothing length {} r\n\
         (kernel support {} r) for every method.\n\
         Ours: iso {}, {}; anisotropic kernels with R = {} r, k_r = {}, N_ε = {}, k_n = {}, λ = {}.\n\
         {}: iso {SPLASHSURF_ISO} (`-t`) and its recommended smoothing, `{}`.\n\
         Times are the best of 3 and include reading the particles and writing the PLY (splashsurf: the \
         whole process).\n\
         Volume: the mesh's signed volume over N (2r)³. Components: triangles sharing a vertex are \
         connected. Still pool (a\n\
         scene whose water fills the tank's floor): over the vertices 10 r or more from the walls, above \
         mid-depth, with an\n\
         upward normal (n_y > 0.5), the area-weighted mean angle of the normals from +y and the height \
         std.\n\n",
        machine.cores,
        machine.threads,
        p.cube_size,
        p.smoothing_length,
        2.0 * p.smoothing_length,
        p.iso,
        smoothing_text(p),
        p.anisotropy_radius,
        p.max_anisotropy,
        p.min_neighbours,
        p.sparse_scale,
        p.centre_smoothing,
        splashsurf.unwrap_or("splashsurf (not installed here)"),
        SPLASHSURF_FLAGS.join(" ")
    );
    let mut table = Table::new(&[
        "frame",
        "t (s)",
        "particles",
        "method",
        "ms",
        "triangles",
        "volume / particles'",
        "components",
        "deterministic",
        "mean tilt (°)",
        "height std (r)",
    ]);
    for f in figs {
        for m in &f.methods {
            let flat = |g: fn(&Flatness, f32) -> String| {
                m.flatness.map_or_else(|| "–".into(), |fl| g(&fl, f.radius))
            };
            table.row(&[
                f.frame.clone(),
                f.time.to_string(),
                f.particles.to_string(),
                m.method.clone(),
                format!("{:.0}", m.ms),
                m.triangles.to_string(),
                format!("{:.3}", m.volume_ratio),
                m.components.to_string(),
                m.deterministic.to_string(),
                flat(|fl, _| format!("{:.2}", fl.mean_tilt_deg)),
                flat(|fl, r| format!("{:.3}", fl.height_std / r as f64)),
            ]);
        }
    }
    md.push_str(&table.finish());
    md.push_str(&report::figure_block(lines));
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/benchmarks.md keeps its format: the section of fixed figures, a splashing frame and a still
    /// pool, each by ours and by splashsurf.
    #[test]
    fn the_report_section_keeps_its_format() {
        let m = |method: &str, ms: f64, triangles: usize, flat: Option<f64>| MethodFigures {
            method: method.into(),
            ms,
            triangles,
            volume_ratio: 1.0123 + triangles as f64 * 1e-8,
            components: triangles / 10000,
            deterministic: method != "splashsurf",
            flatness: flat.map(|tilt| Flatness {
                vertices: 1234,
                mean_tilt_deg: tilt,
                mean_height: 0.19,
                height_std: tilt * 1e-4,
            }),
            timings: (method != "splashsurf").then_some(crate::surface::Timings {
                kernels: 40.8,
                density_map: 300.2,
                marching_cubes: 200.7,
                merge: 50.1,
                smoothing_weights: 20.3,
                smoothing_and_normals: 30.4,
                blocks: 5,
            }),
        };
        let figs = [
            FrameFigures {
                frame: "out/a.ply".into(),
                time: 0.6,
                particles: 59319,
                radius: 0.0125,
                methods: vec![
                    m("isotropic", 916.4, 678272, None),
                    m("anisotropic", 1216.4, 700123, None),
                    m("splashsurf", 1019.3, 1163476, None),
                ],
            },
            FrameFigures {
                frame: "out/pool.ply".into(),
                time: 1.5,
                particles: 5184,
                radius: 0.01,
                methods: vec![
                    m("isotropic", 91.6, 61234, Some(12.345)),
                    m("anisotropic", 131.6, 62345, Some(0.875)),
                    m("splashsurf", 120.2, 90210, Some(0.5)),
                ],
            },
        ];
        let machine = report::Machine {
            cores: 2,
            threads: 2,
            load: "0.50".into(),
        };
        // Fixed parameters, so that tuning the defaults does not change the expected text.
        let p = Parameters {
            cube_size: 0.5,
            iso: 0.5,
            smoothing_length: 2.0,
            anisotropy_radius: 8.0,
            max_anisotropy: 4.0,
            min_neighbours: 15,
            sparse_scale: 1.0,
            centre_smoothing: 0.0,
            smoothing_iterations: 50,
            smoothing_weights: true,
            splash_neighbours: 10.0,
            calm_neighbours: 18.0,
            ..Default::default()
        };
        let got = section(
            &machine,
            &p,
            Some("splashsurf 0.14.1"),
            &figs,
            &surface_lines(&figs),
        );
        assert_eq!(got, include_str!("testdata/surface_section.md"));
        let taubin = Parameters {
            smoothing_iterations: 5,
            smoothing_weights: false,
            ..p
        };
        assert!(section(&machine, &taubin, None, &figs, &[])
            .contains("Ours: iso 0.5, 5 Taubin smoothing passes; anisotropic kernels"));
        // Without splashsurf each frame says so.
        let ours: Vec<FrameFigures> = figs
            .iter()
            .map(|f| FrameFigures {
                methods: f.methods[..1].to_vec(),
                ..f.clone()
            })
            .collect();
        let lines = surface_lines(&ours);
        assert_eq!(lines.len(), 4);
        assert_eq!(
            lines[3],
            "out/pool.ply: splashsurf not installed (cargo install splashsurf)"
        );
    }

    #[test]
    fn the_frame_at_a_time_is_the_scenes_own_where_it_has_one() {
        assert_eq!(frame_at(1.5, 20.0), (20.0, 31));
        assert_eq!(frame_at(0.6, 30.0), (30.0, 19));
        assert_eq!(frame_at(0.01, 30.0), (100.0, 2));
        assert_eq!(frame_at(0.125, 30.0), (8.0, 2));
    }

    #[test]
    fn the_still_pool_is_a_pool_and_the_dam_break_is_not() {
        let pool = scene::load(Path::new("assets/scenes/still_pool.toml"), &[]).unwrap();
        let p = pool_of(&pool.scene).unwrap();
        let close =
            |a: [f32; 2], b: [f32; 2]| (a[0] - b[0]).abs() < 1e-6 && (a[1] - b[1]).abs() < 1e-6;
        assert!(
            close(p.x, [-0.15, 0.15]) && close(p.z, [-0.15, 0.15]),
            "{p:?}"
        );
        assert_eq!((p.floor, p.level), (0.0, 0.2));
        let dam = scene::load(Path::new("assets/scenes/dam_break_59k.toml"), &[]).unwrap();
        assert_eq!(pool_of(&dam.scene), None);
    }
}
