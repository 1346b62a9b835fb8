//! `hysph bench ocean`: the `ocean` stage's work per frame (the cascades' surfaces, the far-field mesh
//! when the scene writes one, the files), on the scene's `[ocean]` or a default sea (the section's
//! defaults: eight 128² cascades, displacement maps), timed over consecutive frames; written as the
//! `ocean` section of docs/benchmarks.md. The targets (docs/waves.md): ≤ 0.1 s per frame on 2 threads,
//! ≤ 1 MB of files per frame.

use super::report::{self, Table};
use crate::pipeline::ocean::{frame_files, make_frame, sea_of, FrameTimes};
use crate::scene::{self, LoadedScene};
use std::path::Path;
use std::time::Instant;

/// The default scene: a 4 × 1 × 2 m tank with a relaxation band on −x, in the `[ocean]` defaults' sea
/// (JONSWAP Hs = 0.1 m, Tp = 1.2 s, eight cascades of 128², the largest 40 peak wavelengths).
pub const DEFAULT_SCENE: &str = r#"
name = "ocean_bench"
[simulation]
particle_radius = 0.02
end_time = 1.0
fps = 30.0
[container]
min = [0.0, 0.0, 0.0]
max = [4.0, 1.0, 2.0]
[[fluid]]
min = [0.0, 0.0, 0.0]
max = [4.0, 0.5, 2.0]
[[relaxation_zone]]
wall = "-x"
level = 0.5
target = { type = "still" }
box = { min = [0.0, 0.0, 0.0], max = [0.5, 1.0, 2.0] }
[ocean]
level = 0.5
"#;

/// What the bench measured.
#[derive(Clone, Debug, serde::Serialize)]
pub struct OceanFigures {
    pub scene: String,
    pub resolution: u32,
    pub cascades: u32,
    /// The largest cascade's side, m.
    pub tile_size: f64,
    /// "exr", "ply" or "both".
    pub output: String,
    pub extent: f64,
    pub frames: usize,
    pub vertices: usize,
    pub triangles: usize,
    /// Frame 1's files, bytes.
    pub file_bytes: u64,
    /// Sea::new, once per run, ms.
    pub tile_ms: f64,
    /// Means per frame, ms.
    pub surface_ms: f64,
    pub mesh_ms: f64,
    pub write_ms: f64,
    pub frame_ms: f64,
    /// The fastest and the slowest frame, ms (on a shared machine the fastest is the nearest to the
    /// uncontended cost).
    pub best_ms: f64,
    pub worst_ms: f64,
    /// Frame 1's files on a 1-thread pool are the same bytes.
    pub deterministic: bool,
}

/// Makes frames 1..=`frames` of `loaded` into `dir`, timing each.
pub fn measure(loaded: &LoadedScene, frames: usize, dir: &Path) -> anyhow::Result<OceanFigures> {
    let o = (loaded.scene.ocean.as_ref())
        .ok_or_else(|| anyhow::anyhow!("{}: no [ocean] section", loaded.file.display()))?;
    std::fs::create_dir_all(dir)?;
    let t = Instant::now();
    let sea = sea_of(o);
    let tile_ms = t.elapsed().as_secs_f64() * 1e3;
    let mut times: Vec<FrameTimes> = Vec::new();
    for frame in 1..=frames {
        times.push(make_frame(loaded, &sea, frame, dir)?);
    }
    let single = dir.join("single_thread");
    std::fs::create_dir_all(&single)?;
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()?
        .install(|| make_frame(loaded, &sea, 1, &single))?;
    let files = frame_files(o, 1);
    let mut deterministic = true;
    for f in &files {
        deterministic &= std::fs::read(dir.join(f))? == std::fs::read(single.join(f))?;
    }
    let mesh = crate::pipeline::layout::ocean_name(1);
    let f = match o.output.ply() {
        true => crate::pipeline::ocean::frame_mesh_counts(&std::fs::read(dir.join(mesh))?),
        false => (0, 0),
    };
    let mean = |part: fn(&FrameTimes) -> f64| {
        times.iter().map(part).sum::<f64>() / times.len() as f64 * 1e3
    };
    let total = |t: &FrameTimes| t.surface + t.mesh + t.write;
    Ok(OceanFigures {
        scene: loaded.file.display().to_string(),
        resolution: o.resolution,
        cascades: o.cascades,
        tile_size: crate::scene::ocean::tile_size(o),
        output: format!("{:?}", o.output).to_lowercase(),
        extent: crate::scene::ocean::mesh_extent(o),
        frames,
        vertices: f.0,
        triangles: f.1,
        file_bytes: times[0].bytes,
        tile_ms,
        surface_ms: mean(|t| t.surface),
        mesh_ms: mean(|t| t.mesh),
        write_ms: mean(|t| t.write),
        frame_ms: mean(total),
        best_ms: times.iter().map(total).fold(f64::INFINITY, f64::min) * 1e3,
        worst_ms: times.iter().map(total).fold(0.0, f64::max) * 1e3,
        deterministic,
    })
}

/// The figure line.
pub fn ocean_line(f: &OceanFigures) -> String {
    format!(
        "ocean {} cascades of {}², L0 = {:.2} m, output {} (extent {} m: {} vertices, {} triangles): {} \
         bytes per frame (target ≤ 1 MB); sea {:.1} ms once; per frame (mean of {}) surfaces {:.1} ms + \
         mesh {:.1} ms + files {:.1} ms = {:.1} ms (best {:.1} ms, worst {:.1} ms; target ≤ 100 ms), \
         deterministic {}",
        f.cascades,
        f.resolution,
        f.tile_size,
        f.output,
        f.extent,
        f.vertices,
        f.triangles,
        f.file_bytes,
        f.tile_ms,
        f.frames,
        f.surface_ms,
        f.mesh_ms,
        f.write_ms,
        f.frame_ms,
        f.best_ms,
        f.worst_ms,
        f.deterministic
    )
}

/// `hysph bench ocean` on `file` (or [`DEFAULT_SCENE`]) for `frames` frames into `out`: prints the figure
/// line and writes the report section (unless `report` is "-").
pub fn bench(
    file: Option<&Path>,
    frames: usize,
    out: &Path,
    report: &Path,
    sets: &[String],
) -> anyhow::Result<()> {
    let loaded = match file {
        Some(f) => scene::load(f, sets)?,
        None => scene::parse(
            DEFAULT_SCENE,
            "ocean bench",
            Path::new("ocean_bench.toml"),
            sets,
        )?,
    };
    let dir = out.join("ocean_bench");
    let figs = measure(&loaded, frames.max(1), &dir)?;
    std::fs::remove_dir_all(&dir)?;
    let line = ocean_line(&figs);
    println!("{line}");
    if report::wanted(report) {
        let md = section(&report::Machine::now(), &figs, &line);
        report::write_bench_section(report, "ocean", &md)?;
    }
    Ok(())
}

/// The report section: the machine, a table of the parts, the figure line.
fn section(machine: &report::Machine, f: &OceanFigures, line: &str) -> String {
    let mut md = format!(
        "## Ocean stage: the far field per frame, {}\n\n\
         Machine: {} cores, {} worker threads, load average {}. Per frame: `Tile::surface` of every cascade\n\
         (eight fields in four FFTs each), the far-field mesh (`ocean::far_field`) when the scene writes one,\n\
         and the files (displacement maps, the PLY), frames 1–{} at the scene's fps; the sea is made once per\n\
         run. Targets: ≤ 100 ms and ≤ 1 MB per frame on 2 threads. Wall times: on a loaded machine (load\n\
         average above the cores) the mean is the load's as much as the code's.\n\n",
        f.scene, machine.cores, machine.threads, machine.load, f.frames
    );
    let mut table = Table::new(&[
        "cascades",
        "N",
        "L0 m",
        "output",
        "extent m",
        "vertices",
        "surface ms",
        "mesh ms",
        "files ms",
        "bytes",
        "frame ms",
        "best ms",
        "worst ms",
        "deterministic",
    ]);
    table.row(&[
        f.cascades.to_string(),
        f.resolution.to_string(),
        format!("{:.2}", f.tile_size),
        f.output.clone(),
        f.extent.to_string(),
        f.vertices.to_string(),
        format!("{:.1}", f.surface_ms),
        format!("{:.1}", f.mesh_ms),
        format!("{:.1}", f.write_ms),
        f.file_bytes.to_string(),
        format!("{:.1}", f.frame_ms),
        format!("{:.1}", f.best_ms),
        format!("{:.1}", f.worst_ms),
        f.deterministic.to_string(),
    ]);
    md.push_str(&table.finish());
    md.push_str(&report::figure_block(&[line.to_string()]));
    md
}
