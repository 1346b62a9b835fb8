//! The `ocean` stage: the far-field sea of the scene's `[ocean]` section at each frame's time
//! t = (F − 1)/fps, from its cascades ([`crate::ocean::Sea`]). What it writes is `ocean.output`:
//! - "exr" (the default): per cascade C and frame F, `ocean_cC_FFFF.exr`, the cascade's N × N grid as
//!   half-float R = Dx, G = η, B = Dz (m; the still point (x, level, z) is displaced to
//!   (x + Dx, level + η, z + Dz)) and A = ∂Dx/∂x + ∂Dz/∂z (the first-order part of J − 1: summed over
//!   the cascades, J ≈ 1 + Σ A, foam where J < `foam_threshold`), vectors on the world's x and z; grid
//!   point (i, j), at world i L/N (cos α, sin α) + j L/N (−sin α, cos α) in x–z for the cascade's turn α,
//!   is the pixel of column i and row j from the bottom ([`crate::io::exr`]). Once all frames are there,
//!   `cascades.json` says what a renderer needs to place them ([`Description`]).
//! - "ply": `ocean_FFFF.ply`, the summed sea as a mesh over the square `extent` around the tank with a
//!   hole over its inner region ([`crate::ocean::far_field`]); binary, per vertex x y z nx ny nz foam
//!   blend. "both" writes both.
//!
//! A per-frame stage ([`super::frames`]) used only by scenes with an `[ocean]`; it reads nothing of the
//! simulation's frames but their number.

use super::frames::FrameStage;
use super::layout::{self, ocean_map_name, ocean_name};
use crate::io::{atomic, exr, mesh};
use crate::ocean::far_field::{far_field, FarField, Layout, Rect};
use crate::ocean::{Sea, Surface};
use crate::scene::schema::OceanSettings;
use crate::scene::{ocean, LoadedScene};
use anyhow::Context;
use serde::Serialize;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The per-vertex columns of an ocean PLY after the normals, in file order.
pub const PROPERTIES: [&str; 2] = ["foam", "blend"];

/// The `ocean` stage.
pub struct Ocean;

/// Where the far field of `scene` goes: centred on the container's x–z centre, with its hole.
pub fn layout_of(scene: &crate::scene::Scene, o: &OceanSettings) -> Layout {
    let c = &scene.container;
    Layout {
        centre: [0.5 * (c.min[0] + c.max[0]), 0.5 * (c.min[2] + c.max[2])],
        extent: ocean::mesh_extent(o),
        level: o.level,
        hole: ocean::inner_region(scene),
        walls: ocean::footprint(c),
    }
}

/// The last sea made in this process, with the section it was made from: frames of one run share it.
static SEA: Mutex<Option<(OceanSettings, Arc<Sea>)>> = Mutex::new(None);

/// The sea of `o` ([`ocean::sea`]), made once per process and section.
pub fn sea_of(o: &OceanSettings) -> Arc<Sea> {
    let mut cached = SEA.lock().unwrap_or_else(|e| e.into_inner());
    match &*cached {
        Some((settings, sea)) if settings == o => sea.clone(),
        _ => {
            let sea = Arc::new(ocean::sea(o));
            *cached = Some((o.clone(), sea.clone()));
            sea
        }
    }
}

/// Wall times of one frame's parts, s, and the bytes it wrote.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameTimes {
    /// [`crate::ocean::Tile::surface`] of every cascade: eight fields each.
    pub surface: f64,
    /// [`far_field`]: the mesh and its columns (0 without "ply").
    pub mesh: f64,
    /// The files.
    pub write: f64,
    /// Their sizes.
    pub bytes: u64,
}

/// The files frame `frame` of a scene with `o` makes, in the order [`make_frame`] writes them.
pub fn frame_files(o: &OceanSettings, frame: usize) -> Vec<String> {
    let mut files = Vec::new();
    if o.output.exr() {
        files.extend((0..o.cascades as usize).map(|c| ocean_map_name(c, frame)));
    }
    if o.output.ply() {
        files.push(ocean_name(frame));
    }
    files
}

/// The far field of frame `frame` (from 1, at t = (F − 1)/fps) of `scene`, which has an `[ocean]`, from
/// its sea, written into `dir` as [`frame_files`].
pub fn make_frame(
    scene: &LoadedScene,
    sea: &Sea,
    frame: usize,
    dir: &Path,
) -> anyhow::Result<FrameTimes> {
    let o = (scene.scene.ocean.as_ref()).context("the scene has no [ocean] section")?;
    let t = (frame - 1) as f64 / scene.scene.simulation.fps;
    let start = Instant::now();
    let surfaces = sea.surfaces(t);
    let surfaced = Instant::now();
    let mut times = FrameTimes {
        surface: (surfaced - start).as_secs_f64(),
        ..FrameTimes::default()
    };
    let mut written = 0.0;
    if o.output.exr() {
        for (c, s) in surfaces.iter().enumerate() {
            let path = dir.join(ocean_map_name(c, frame));
            let w = Instant::now();
            write_map(&path, s, c, frame)?;
            written += w.elapsed().as_secs_f64();
            times.bytes += std::fs::metadata(&path)?.len();
        }
    }
    if o.output.ply() {
        let m = Instant::now();
        let f = far_field(&surfaces, &layout_of(&scene.scene, o), o.foam_threshold);
        times.mesh = m.elapsed().as_secs_f64();
        let path = dir.join(ocean_name(frame));
        let w = Instant::now();
        write(&path, &f, frame)?;
        written += w.elapsed().as_secs_f64();
        times.bytes += std::fs::metadata(&path)?.len();
    }
    times.write = written;
    Ok(times)
}

/// Writes cascade `cascade`'s fields `s` of frame `frame` as its displacement map.
pub fn write_map(path: &Path, s: &Surface, cascade: usize, frame: usize) -> anyhow::Result<()> {
    let f32s = |f: &dyn Fn(usize) -> f64| (0..s.n * s.n).map(|p| f(p) as f32).collect::<Vec<_>>();
    let world = |p: usize| crate::ocean::tile::to_world(s.rotation, s.displacement[p]);
    let (dx, eta, dz) = (
        f32s(&|p| world(p)[0]),
        f32s(&|p| s.elevation[p]),
        f32s(&|p| world(p)[1]),
    );
    // The trace of the strain, the same on any axes.
    let divergence = f32s(&|p| s.strain[p][0] + s.strain[p][1]);
    let comment = format!(
        "ocean cascade {cascade}, frame {frame}: L = {} m, N = {}, turned {} deg; R = Dx, G = eta, B = Dz \
         (m, world axes), A = dDx/dx + dDz/dz; grid point (i, j), at world i L/N (cos a, sin a) + \
         j L/N (-sin a, cos a) in x-z, is column i, row j from the bottom",
        s.size,
        s.n,
        s.rotation.to_degrees()
    );
    exr::write(
        path,
        &exr::Channels {
            n: s.n,
            r: &dx,
            g: &eta,
            b: &dz,
            a: &divergence,
            name: &format!("ocean cascade {cascade}"),
            comment: &comment,
        },
    )
    .with_context(|| format!("cannot write {}", path.display()))
}

/// The vertex and face counts in the header of an ocean PLY's bytes ((0, 0) if it has none).
pub fn frame_mesh_counts(bytes: &[u8]) -> (usize, usize) {
    let end = bytes
        .windows(10)
        .position(|w| w == b"end_header")
        .unwrap_or(0);
    let header = String::from_utf8_lossy(&bytes[..end]);
    let count = |element: &str| {
        header
            .lines()
            .find_map(|l| l.strip_prefix(&format!("element {element} ")))
            .and_then(|n| n.trim().parse().ok())
            .unwrap_or(0)
    };
    (count("vertex"), count("face"))
}

/// Writes `f` as frame `frame`'s PLY at `path`.
pub fn write(path: &Path, f: &FarField, frame: usize) -> anyhow::Result<()> {
    let comment = format!(
        "hysph {} ocean of frame {frame}: {} vertices, {} triangles",
        env!("CARGO_PKG_VERSION"),
        f.mesh.vertices.len(),
        f.mesh.triangles.len()
    );
    let extras: [(&str, &[f32]); 2] = [(PROPERTIES[0], &f.foam), (PROPERTIES[1], &f.blend)];
    mesh::write_ply_with(path, &f.mesh, &extras, &comment)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// One cascade in `cascades.json`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CascadeEntry {
    /// L, the tile's side (m): its map repeats with this period in x and z.
    pub size: f64,
    /// N, pixels per side.
    pub n: usize,
    /// α, the grid's turn (degrees, from +x towards +z): a world point (x, z) is at
    /// (x cos α + z sin α, −x sin α + z cos α) on the map's axes.
    pub rotation: f64,
    /// The band of wavenumbers it holds, rad/m (the last: up to its grid's reach).
    pub band: [f64; 2],
}

/// `cascades.json`: what a renderer needs to displace a plane with the maps.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Description {
    /// This layout's version.
    pub format: u32,
    /// The still water level y (m).
    pub level: f64,
    pub fps: f64,
    /// Frames 1..=frames.
    pub frames: usize,
    /// The tank's x–z centre.
    pub centre: [f64; 2],
    /// The tank's inner region (where only the SPH surface shows) and its walls, as x–z rectangles.
    pub hole: RectEntry,
    pub walls: RectEntry,
    pub foam_threshold: f64,
    /// The maps' names, with {cascade} and {frame:04} to fill in.
    pub file: String,
    pub cascades: Vec<CascadeEntry>,
}

/// An x–z rectangle.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct RectEntry {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl From<Rect> for RectEntry {
    fn from(r: Rect) -> Self {
        RectEntry {
            min: r.min,
            max: r.max,
        }
    }
}

/// The description of `scene`'s maps.
pub fn description(scene: &LoadedScene, o: &OceanSettings) -> Description {
    let s = &scene.scene;
    let sea = sea_of(o);
    let l = layout_of(s, o);
    // The last band reaches to the grid's Nyquist; say so with a finite number.
    let cascades = sea
        .tiles
        .iter()
        .map(|t| CascadeEntry {
            size: t.params.size,
            n: t.params.n,
            rotation: t.params.rotation.to_degrees(),
            band: [
                t.params.band[0],
                t.params.band[1].min(crate::ocean::cascade::reach(t.params.size, t.params.n)),
            ],
        })
        .collect();
    Description {
        format: 1,
        level: o.level,
        fps: s.simulation.fps,
        frames: layout::frame_count(s.simulation.end_time, s.simulation.fps),
        centre: l.centre,
        hole: l.hole.into(),
        walls: l.walls.into(),
        foam_threshold: o.foam_threshold,
        file: "ocean_c{cascade}_{frame:04}.exr".into(),
        cascades,
    }
}

impl FrameStage for Ocean {
    fn name(&self) -> &'static str {
        layout::OCEAN
    }

    fn used_by(&self, scene: &LoadedScene) -> bool {
        scene.scene.ocean.is_some()
    }

    /// The `[ocean]` section, the container and the relaxation zones (the hole), and the frame times.
    fn parameters(&self, scene: &LoadedScene) -> String {
        let s = &scene.scene;
        serde_json::json!({
            "ocean": s.ocean,
            "container": s.container,
            "relaxation_zone": s.relaxation_zone,
            "fps": s.simulation.fps,
            "end_time": s.simulation.end_time,
        })
        .to_string()
    }

    fn files(&self, scene: &LoadedScene, frame: usize) -> Vec<String> {
        match &scene.scene.ocean {
            Some(o) => frame_files(o, frame),
            None => Vec::new(),
        }
    }

    fn make(
        &self,
        scene: &LoadedScene,
        _input: &Path,
        frame: usize,
        dir: &Path,
    ) -> anyhow::Result<()> {
        let Some(o) = &scene.scene.ocean else {
            return Ok(());
        };
        make_frame(scene, &sea_of(o), frame, dir).map(|_| ())
    }

    /// `cascades.json`, for scenes that write maps.
    fn finish(
        &self,
        scene: &LoadedScene,
        _upstream: &Path,
        dir: &Path,
    ) -> anyhow::Result<Vec<String>> {
        let Some(o) = scene.scene.ocean.as_ref().filter(|o| o.output.exr()) else {
            return Ok(Vec::new());
        };
        let text = serde_json::to_string_pretty(&description(scene, o))? + "\n";
        let path = dir.join(layout::OCEAN_CASCADES);
        atomic::write_bytes(&path, text.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(vec![layout::OCEAN_CASCADES.to_string()])
    }
}
