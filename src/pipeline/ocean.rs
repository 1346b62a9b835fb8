//! The `ocean` stage: `OUT/<scene>/ocean/ocean_0001.ply …`, the far-field sea of the scene's `[ocean]`
//! section at each frame's time t = (F − 1)/fps: the Tessendorf tile's surface
//! ([`crate::ocean::Tile::surface`]) over the square `extent` around the tank, with a hole over the tank's
//! inner region ([`crate::ocean::far_field`], [`crate::scene::ocean::inner_region`]). Binary PLY, per
//! vertex x y z nx ny nz foam blend. A per-frame stage ([`super::frames`]) used only by scenes with an
//! `[ocean]`; it reads nothing of the simulation's frames but their number.

use super::frames::FrameStage;
use super::layout::{self, ocean_name};
use crate::io::mesh;
use crate::ocean::far_field::{far_field, FarField, Layout};
use crate::ocean::Tile;
use crate::scene::schema::OceanSettings;
use crate::scene::{ocean, LoadedScene};
use anyhow::Context;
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

/// The last tile made in this process, with the section it was made from: frames of one run share it.
static TILE: Mutex<Option<(OceanSettings, Arc<Tile>)>> = Mutex::new(None);

/// The tile of `o` ([`ocean::tile`]), made once per process and section.
pub fn tile_of(o: &OceanSettings) -> Arc<Tile> {
    let mut cached = TILE.lock().unwrap_or_else(|e| e.into_inner());
    match &*cached {
        Some((settings, tile)) if settings == o => tile.clone(),
        _ => {
            let tile = Arc::new(ocean::tile(o));
            *cached = Some((o.clone(), tile.clone()));
            tile
        }
    }
}

/// Wall times of one frame's parts, s.
#[derive(Clone, Copy, Debug, Default)]
pub struct FrameTimes {
    /// [`Tile::surface`]: the eight FFTs.
    pub surface: f64,
    /// [`far_field`]: the mesh and its columns.
    pub mesh: f64,
    /// The PLY file.
    pub write: f64,
}

/// The far field of frame `frame` (from 1, at t = (F − 1)/fps) of `scene`, which has an `[ocean]`, on
/// its tile, written to `path`.
pub fn make_frame(
    scene: &LoadedScene,
    tile: &Tile,
    frame: usize,
    path: &Path,
) -> anyhow::Result<FrameTimes> {
    let o = (scene.scene.ocean.as_ref()).context("the scene has no [ocean] section")?;
    let t = (frame - 1) as f64 / scene.scene.simulation.fps;
    let start = Instant::now();
    let surface = tile.surface(t);
    let surfaced = Instant::now();
    let f = far_field(&surface, &layout_of(&scene.scene, o), o.foam_threshold);
    let meshed = Instant::now();
    write(path, &f, frame)?;
    Ok(FrameTimes {
        surface: (surfaced - start).as_secs_f64(),
        mesh: (meshed - surfaced).as_secs_f64(),
        write: meshed.elapsed().as_secs_f64(),
    })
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
        if self.used_by(scene) {
            vec![ocean_name(frame)]
        } else {
            Vec::new()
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
        make_frame(scene, &tile_of(o), frame, &dir.join(ocean_name(frame))).map(|_| ())
    }
}
