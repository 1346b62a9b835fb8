//! `hysph bench surface`: a simulated dam-break frame reconstructed by our surface stage and by the
//! splashsurf CLI at equal cube size and smoothing length, timed and checked for determinism; written as
//! the `reconstruct` section of docs/benchmarks.md.

use super::report::{self, Table};
use crate::pipeline::layout;
use crate::pipeline::progress::LogFormat;
use crate::scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One particle frame reconstructed by us and by the splashsurf CLI at equal
/// cube size and smoothing length.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SurfaceFigures {
    pub frame: String,
    pub particles: usize,
    /// Best of the repeats: read the frame, reconstruct, write the PLY, ms.
    pub ours_ms: f64,
    pub ours_triangles: usize,
    /// Every repeat wrote the same bytes.
    pub ours_deterministic: bool,
    pub ours_timings: crate::surface::Timings,
    /// Best wall time of the splashsurf process (reads, reconstructs, writes), ms; None if not installed.
    pub splashsurf_ms: Option<f64>,
    pub splashsurf_triangles: Option<usize>,
    pub splashsurf_deterministic: Option<bool>,
}

/// Times both reconstructions of `frame` (particle radius `radius`), `repeats` times each, writing into
/// `work`.
pub fn reconstruct_frame(
    frame: &Path,
    radius: f32,
    p: &crate::surface::Parameters,
    repeats: usize,
    work: &Path,
) -> anyhow::Result<SurfaceFigures> {
    use anyhow::Context;
    std::fs::create_dir_all(work)?;
    let mut best = f64::INFINITY;
    let mut hashes = Vec::new();
    let (mut triangles, mut particles, mut timings) = (0, 0, Default::default());
    for k in 0..repeats {
        let out = work.join(format!("ours_{k}.ply"));
        let t = Instant::now();
        let f = crate::io::ply::read_particles(frame)?;
        let (mesh, tm) = crate::surface::reconstruct_timed(&f.x, radius, p);
        crate::io::mesh::write_ply(&out, &mesh, "hysph bench")?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if ms < best {
            (best, timings) = (ms, tm);
        }
        (triangles, particles) = (mesh.triangles.len(), f.x.len());
        hashes.push(blake3::hash(&std::fs::read(&out)?));
    }
    let mut figs = SurfaceFigures {
        frame: frame.display().to_string(),
        particles,
        ours_ms: best,
        ours_triangles: triangles,
        ours_deterministic: hashes.windows(2).all(|w| w[0] == w[1]),
        ours_timings: timings,
        splashsurf_ms: None,
        splashsurf_triangles: None,
        splashsurf_deterministic: None,
    };
    let available = std::process::Command::new("splashsurf")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if available {
        let mut best = f64::INFINITY;
        let mut hashes = Vec::new();
        for k in 0..repeats {
            let out = work.join(format!("splashsurf_{k}.ply"));
            let t = Instant::now();
            let status = std::process::Command::new("splashsurf")
                .arg("reconstruct")
                .arg(frame)
                .args(["-r", &radius.to_string()])
                .args(["-l", &p.smoothing_length.to_string()])
                .args(["-c", &p.cube_size.to_string()])
                .args(["-t", "0.6", "-o"])
                .arg(&out)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .status()
                .context("running splashsurf")?;
            anyhow::ensure!(status.success(), "splashsurf failed on {}", frame.display());
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
            let bytes = std::fs::read(&out)?;
            figs.splashsurf_triangles = ply_face_count(&bytes);
            hashes.push(blake3::hash(&bytes));
        }
        figs.splashsurf_ms = Some(best);
        figs.splashsurf_deterministic = Some(hashes.windows(2).all(|w| w[0] == w[1]));
    }
    Ok(figs)
}

/// `element face N` from a PLY header.
fn ply_face_count(bytes: &[u8]) -> Option<usize> {
    let end = bytes.windows(10).position(|w| w == b"end_header")?;
    let header = std::str::from_utf8(&bytes[..end]).ok()?;
    header
        .lines()
        .find_map(|l| l.strip_prefix("element face "))
        .and_then(|n| n.trim().parse().ok())
}

/// One line per frame, for the terminal and the closing notes.
pub fn surface_lines(figs: &[SurfaceFigures]) -> Vec<String> {
    figs.iter()
        .map(|f| {
            let peer = match (f.splashsurf_ms, f.splashsurf_triangles) {
                (Some(ms), Some(t)) => format!(
                    "; splashsurf {ms:.0} ms, {t} triangles, deterministic {}; \
                     ratio ours/splashsurf {:.2}",
                    f.splashsurf_deterministic == Some(true),
                    f.ours_ms / ms
                ),
                _ => "; splashsurf not installed (cargo install splashsurf)".into(),
            };
            format!(
                "{}: {} particles: ours {:.0} ms (density map {:.0}, marching cubes {:.0}, \
                 merge {:.0}, normals {:.0}), {} triangles, deterministic {}{peer}",
                f.frame,
                f.particles,
                f.ours_ms,
                f.ours_timings.density_map,
                f.ours_timings.marching_cubes,
                f.ours_timings.merge,
                f.ours_timings.smoothing_and_normals,
                f.ours_triangles,
                f.ours_deterministic
            )
        })
        .collect()
}

/// What `hysph bench surface` reconstructs, and where.
pub struct Bench<'a> {
    /// Scenes whose frame at `time` is reconstructed.
    pub scenes: &'a [PathBuf],
    /// Time of the reconstructed frame, s.
    pub time: f64,
    /// Cache root of the simulated frames.
    pub out: &'a Path,
    /// Markdown report ("-" for none).
    pub report: &'a Path,
    /// Overrides for every scene.
    pub sets: &'a [String],
}

impl Bench<'_> {
    /// Simulates each scene to `time` (cached under `out`), then times our reconstruction of that frame
    /// against splashsurf's; prints the figure lines and writes the report section.
    pub fn run(&self, log: LogFormat) -> anyhow::Result<()> {
        let mut figs = Vec::new();
        let mut params = None;
        for path in self.scenes {
            let mut all = self.sets.to_vec();
            all.push(format!("simulation.end_time={}", self.time));
            all.push(format!("simulation.fps={}", 1.0 / self.time));
            // The same work as splashsurf's defaults: no mesh smoothing.
            all.insert(0, "surface.smoothing_iterations=0".into());
            let loaded = scene::load(path, &all)?;
            crate::pipeline::run::simulation(&loaded, self.out, log)?;
            let frame =
                layout::stage_dir(self.out, &loaded.name, layout::SIM).join(layout::frame_name(2));
            let radius = loaded.scene.simulation.particle_radius as f32;
            let work = layout::scene_dir(self.out, &loaded.name).join("bench-surface");
            eprintln!("[bench] reconstructing {} …", frame.display());
            let p = loaded.scene.surface.clone();
            figs.push(reconstruct_frame(&frame, radius, &p, 3, &work)?);
            params = Some(p);
        }
        let lines = surface_lines(&figs);
        for l in &lines {
            println!("{l}");
        }
        if report::wanted(self.report) {
            let params = params.unwrap_or_default();
            let md = section(&report::Machine::now(), self.time, &params, &figs, &lines);
            report::write_bench_section(self.report, "reconstruct", &md)?;
        }
        Ok(())
    }
}

/// The report section: the settings of both reconstructions, one row per frame, the figure lines.
fn section(
    machine: &report::Machine,
    time: f64,
    p: &crate::surface::Parameters,
    figs: &[SurfaceFigures],
    lines: &[String],
) -> String {
    let mut md = format!(
        "## Surface reconstruction: ours against the splashsurf CLI\n\n\
         Machine: {} cores. The dam-break frame at t = {time} s of each scene; \
         cube size {} r, smoothing length {} r\n\
         (kernel support {} r) for both, no mesh smoothing; \
         iso {} for ours (our field is 1/2 at a flat surface), 0.6 for\n\
         splashsurf (its documented choice for its field). \
         Times are the best of 3 and include reading the particles and writing the PLY\n\
         (splashsurf: the whole process).\n\n",
        machine.cores,
        p.cube_size,
        p.smoothing_length,
        2.0 * p.smoothing_length,
        p.iso
    );
    let mut table = Table::new(&[
        "frame",
        "particles",
        "ours ms",
        "ours triangles",
        "ours deterministic",
        "splashsurf ms",
        "splashsurf triangles",
        "splashsurf deterministic",
        "ours / splashsurf",
    ]);
    for f in figs {
        let opt = |v: Option<String>| v.unwrap_or_else(|| "–".into());
        table.row(&[
            f.frame.clone(),
            f.particles.to_string(),
            format!("{:.0}", f.ours_ms),
            f.ours_triangles.to_string(),
            f.ours_deterministic.to_string(),
            opt(f.splashsurf_ms.map(|v| format!("{v:.0}"))),
            opt(f.splashsurf_triangles.map(|v| v.to_string())),
            opt(f.splashsurf_deterministic.map(|v| v.to_string())),
            opt(f.splashsurf_ms.map(|v| format!("{:.2}", f.ours_ms / v))),
        ]);
    }
    md.push_str(&table.finish());
    md.push_str(&report::figure_block(lines));
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/benchmarks.md keeps its format: the section of fixed figures (one frame without splashsurf), as
    /// the bench wrote it before the lab had a table writer.
    #[test]
    fn the_report_section_keeps_its_format() {
        let f = |frame: &str, splashsurf: bool| SurfaceFigures {
            frame: frame.into(),
            particles: 59319,
            ours_ms: 916.4,
            ours_triangles: 678272,
            ours_deterministic: true,
            ours_timings: crate::surface::Timings {
                kernels: 0.0,
                density_map: 300.2,
                marching_cubes: 200.7,
                merge: 50.1,
                smoothing_and_normals: 30.4,
                blocks: 5,
            },
            splashsurf_ms: splashsurf.then_some(1019.3),
            splashsurf_triangles: splashsurf.then_some(1163476),
            splashsurf_deterministic: splashsurf.then_some(true),
        };
        let figs = [f("out/a.ply", true), f("out/b.ply", false)];
        let machine = report::Machine {
            cores: 2,
            threads: 1,
            load: "0.50".into(),
        };
        let p = crate::surface::Parameters::default();
        assert_eq!(
            section(&machine, 0.4, &p, &figs, &surface_lines(&figs)),
            include_str!("testdata/surface_section.md")
        );
    }
}
