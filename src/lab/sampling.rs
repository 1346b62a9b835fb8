//! `hysph bench sampling`: the Poisson-disk sampling of a scene's mesh boundaries (with their Akinci
//! volumes), timed from reading the OBJ on, without the sample cache; written as the `sampling` section of
//! docs/benchmarks.md.

use super::report::{self, Table};
use crate::scene::{self, LoadedScene};
use std::path::Path;
use std::time::Instant;

/// Repeats of each sampling; the best time counts.
const REPEATS: usize = 5;

/// One mesh boundary sampled at the scene's spacing, without the cache.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SamplingFigures {
    /// The scene key, e.g. `boundaries[0]`.
    pub key: String,
    pub mesh: String,
    pub triangles: usize,
    /// Surface area after scaling, m².
    pub area_m2: f64,
    pub particle_radius: f64,
    pub samples: usize,
    /// Best of the repeats: read the OBJ, scale, Poisson-disk sample, Akinci volumes, ms.
    pub best_ms: f64,
    /// Every repeat gave the same samples and volumes.
    pub deterministic: bool,
}

/// Times the sampling of every distinct mesh boundary (file and scale) of `scene`, `repeats` times.
pub fn sampling(scene: &LoadedScene, repeats: usize) -> anyhow::Result<Vec<SamplingFigures>> {
    use crate::scene::geometry::{sample_local, SAMPLE_DISTANCE};
    let r = scene.scene.simulation.particle_radius;
    let kernel = crate::sph::kernel::CubicSpline::new(scene.sim_config()?.support);
    let mut seen = Vec::new();
    let mut figs = Vec::new();
    for m in scene.boundary_meshes()? {
        let id = (m.obj.digest, m.placement.scale.to_array().map(f64::to_bits));
        if seen.contains(&id) {
            continue;
        }
        seen.push(id);
        let (mut best, mut results) = (f64::INFINITY, Vec::new());
        for _ in 0..repeats.max(1) {
            let t = Instant::now();
            let mesh = crate::geometry::obj::load(&m.file)?
                .mesh
                .scaled(m.placement.scale);
            let s = sample_local(&mesh, SAMPLE_DISTANCE * 2.0 * r, &kernel);
            best = best.min(t.elapsed().as_secs_f64() * 1e3);
            results.push(s);
        }
        let scaled = m.obj.mesh.scaled(m.placement.scale);
        figs.push(SamplingFigures {
            key: m.key.clone(),
            mesh: m
                .file
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned(),
            triangles: scaled.triangles.len(),
            area_m2: scaled.area(),
            particle_radius: r,
            samples: results[0].x.len(),
            best_ms: best,
            deterministic: results.windows(2).all(|w| w[0] == w[1]),
        });
    }
    Ok(figs)
}

/// One line per sampled mesh.
pub fn sampling_lines(figs: &[SamplingFigures]) -> Vec<String> {
    figs.iter()
        .map(|f| {
            format!(
                "{} {}: {} triangles, {:.3} m², r = {} m: \
                 {} samples in {:.0} ms (best), deterministic {}",
                f.key,
                f.mesh,
                f.triangles,
                f.area_m2,
                f.particle_radius,
                f.samples,
                f.best_ms,
                f.deterministic
            )
        })
        .collect()
}

/// `hysph bench sampling` on the scene `file` (with overrides `sets`): prints the figure lines and writes
/// the report section (unless `report` is "-").
pub fn bench(file: &Path, report: &Path, sets: &[String]) -> anyhow::Result<()> {
    let loaded = scene::load(file, sets)?;
    let figs = sampling(&loaded, REPEATS)?;
    let lines = sampling_lines(&figs);
    for l in &lines {
        println!("{l}");
    }
    if report::wanted(report) {
        let md = section(&report::Machine::now(), file, &figs, &lines);
        report::write_bench_section(report, "sampling", &md)?;
    }
    Ok(())
}

/// The report section: the machine, one row per sampled mesh, the figure lines.
fn section(
    machine: &report::Machine,
    file: &Path,
    figs: &[SamplingFigures],
    lines: &[String],
) -> String {
    let mut md = format!(
        "## Mesh boundary sampling: {}\n\n\
         Machine: {} cores, {} worker threads, load average {}. \
         Poisson-disk samples at {} × 2r with their Akinci volumes,\n\
         from reading the OBJ on, without the sample cache; best of {REPEATS}.\n\n",
        file.display(),
        machine.cores,
        machine.threads,
        machine.load,
        crate::scene::geometry::SAMPLE_DISTANCE
    );
    let mut table = Table::new(&[
        "boundary",
        "mesh",
        "triangles",
        "area m²",
        "r m",
        "samples",
        "ms",
        "deterministic",
    ]);
    for f in figs {
        table.row(&[
            f.key.clone(),
            f.mesh.clone(),
            f.triangles.to_string(),
            format!("{:.3}", f.area_m2),
            f.particle_radius.to_string(),
            f.samples.to_string(),
            format!("{:.0}", f.best_ms),
            f.deterministic.to_string(),
        ]);
    }
    md.push_str(&table.finish());
    md.push_str(&report::figure_block(lines));
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/benchmarks.md keeps its format: the section of fixed figures, as the bench wrote it before the
    /// lab had a table writer.
    #[test]
    fn the_report_section_keeps_its_format() {
        let f = |key: &str| SamplingFigures {
            key: key.into(),
            mesh: "lighthouse.obj".into(),
            triangles: 1234,
            area_m2: 12.34567,
            particle_radius: 0.0125,
            samples: 45678,
            best_ms: 123.4,
            deterministic: true,
        };
        let figs = [f("boundaries[0]"), f("boundaries[1]")];
        let machine = report::Machine {
            cores: 2,
            threads: 2,
            load: "1.23".into(),
        };
        let file = Path::new("assets/scenes/dam_break_59k_lighthouses.toml");
        assert_eq!(
            section(&machine, file, &figs, &sampling_lines(&figs)),
            include_str!("testdata/sampling_section.md")
        );
    }
}
