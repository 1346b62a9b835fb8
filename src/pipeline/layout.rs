//! The cache's file layout, in one place: `OUT/<scene>/` holds `scene.resolved.toml`, one folder per stage
//! (named as the stage: `import`, `sim`, `whitewater`, `surface`, `vdb`, `preview`, `ocean`), the sampled
//! mesh boundaries (`meshes/`), the runs' wall times (`timings/`, not a cache), the stages' lock files
//! (`.<stage>.lock`, [`super::lock`]) and the folders set aside when a stage's key changed
//! (`<stage>@<first 8 hex of the old key>/`) or its manifest was damaged (`<stage>@damaged/`). Every frame
//! file name is made here.

use anyhow::Context;
use std::path::{Path, PathBuf};

/// The import stage's folder (and name).
pub const IMPORT: &str = "import";
/// The simulation stage's folder (and name).
pub const SIM: &str = "sim";
/// The surface-mesh stage's folder (and name).
pub const SURFACE: &str = "surface";
/// The OpenVDB stage's folder (and name).
pub const VDB: &str = "vdb";
/// The preview stage's folder (and name).
pub const PREVIEW: &str = "preview";
/// The far-field ocean stage's folder (and name).
pub const OCEAN: &str = "ocean";
/// The whitewater stage's folder (and name).
pub const WHITEWATER: &str = "whitewater";
/// The whitewater stage's counts per kind and frame.
pub const WHITEWATER_COUNTS: &str = "counts.csv";

/// The resolved scene, beside the stage folders.
pub const RESOLVED_SCENE: &str = "scene.resolved.toml";
/// The folder beside the stages' that keeps sampled mesh boundaries (it goes with the import stage).
pub const MESHES: &str = "meshes";
/// The folder beside the stages' with the wall times of the runs (`timings/sim.csv` per step,
/// `timings/whitewater.csv` per frame): a record of the runs, not a cache, since it differs on every run.
pub const TIMINGS: &str = "timings";
/// The import stage's fluid particles (positions and velocities, [`crate::io::particles`]).
pub const FLUID_PARTICLES: &str = "fluid.bin";
/// The import stage's boundary particles (positions and volumes, [`crate::io::particles`]).
pub const BOUNDARY_PARTICLES: &str = "boundary.bin";
/// The import stage's files, in manifest order.
pub const IMPORT_FILES: [&str; 2] = [FLUID_PARTICLES, BOUNDARY_PARTICLES];
/// The simulation's per-step figures.
pub const STATS: &str = "stats.csv";
/// The simulation's per-frame figures (energies, vorticity).
pub const FRAMES_CSV: &str = "frames.csv";
/// The simulation's checkpoint folder.
pub const CHECKPOINTS: &str = "checkpoints";
/// The preview stage's tiles of the whole run.
pub const CONTACT_SHEET: &str = "contact_sheet.png";
/// The preview stage's plot of the whitewater counts per frame.
pub const WHITEWATER_COUNTS_PLOT: &str = "whitewater_counts.png";

/// `OUT/<scene>/`.
pub fn scene_dir(out: &Path, scene: &str) -> PathBuf {
    out.join(scene)
}

/// `OUT/<scene>/<stage>/`.
pub fn stage_dir(out: &Path, scene: &str, stage: &str) -> PathBuf {
    scene_dir(out, scene).join(stage)
}

/// A stage's table in `timings/`: `<stage>.csv`.
pub fn timings_name(stage: &str) -> String {
    format!("{stage}.csv")
}

/// `OUT/<scene>/timings/<stage>.csv`.
pub fn timings_path(scene_dir: &Path, stage: &str) -> PathBuf {
    scene_dir.join(TIMINGS).join(timings_name(stage))
}

/// Number of frames from t = 0 to `end_time` inclusive at `fps`: frame F is at t = (F − 1)/fps.
pub fn frame_count(end_time: f64, fps: f64) -> usize {
    (end_time * fps + 1e-9).floor() as usize + 1
}

/// `frame_0001.ply` for F = 1: the simulation's particles at t = (F − 1)/fps.
pub fn frame_name(frame: usize) -> String {
    format!("frame_{frame:04}.ply")
}

/// `bodies_0001.json`: the rigid bodies' poses in frame F.
pub fn bodies_name(frame: usize) -> String {
    format!("bodies_{frame:04}.json")
}

/// The content of a `bodies_NNNN.json`, written by the simulation and read by the `vdb` stage.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct BodiesFrame {
    pub time: f64,
    pub bodies: Vec<crate::rigid::BodyPose>,
}

/// `checkpoints/checkpoint_0001.bin`: the full state after frame F, relative to the simulation folder.
pub fn checkpoint_name(frame: usize) -> String {
    format!("{CHECKPOINTS}/checkpoint_{frame:04}.bin")
}

/// `surface_0001.ply` (or `.obj`, by `ext`) for F = 1.
pub fn surface_name(frame: usize, ext: &str) -> String {
    format!("surface_{frame:04}.{ext}")
}

/// `fluid_0001.vdb` for F = 1.
pub fn volume_name(frame: usize) -> String {
    format!("fluid_{frame:04}.vdb")
}

/// `whitewater_0001.ply`: the diffuse particles in frame F.
pub fn whitewater_name(frame: usize) -> String {
    format!("whitewater_{frame:04}.ply")
}

/// `foam_0001.vdb`: the whitewater stage's foam density in frame F.
pub fn foam_volume_name(frame: usize) -> String {
    format!("foam_{frame:04}.vdb")
}

/// `body_<name>_0001.ply`: a rigid body's surface in frame F, in world coordinates.
pub fn body_mesh_name(body: &str, frame: usize) -> String {
    format!("body_{body}_{frame:04}.ply")
}

/// `ocean_0001.ply` for F = 1: the far-field ocean at t = (F − 1)/fps.
pub fn ocean_name(frame: usize) -> String {
    format!("ocean_{frame:04}.ply")
}

/// `ocean_c2_0001.exr` for cascade 2 and F = 1: that cascade's displacement map at t = (F − 1)/fps.
pub fn ocean_map_name(cascade: usize, frame: usize) -> String {
    format!("ocean_c{cascade}_{frame:04}.exr")
}

/// The ocean stage's description of its displacement maps (cascade sides, grid, where the tank is).
pub const OCEAN_CASCADES: &str = "cascades.json";

/// `frame_0001.png` for F = 1.
pub fn picture_name(frame: usize) -> String {
    format!("frame_{frame:04}.png")
}

/// `.<stage>.lock` in the scene folder: the lock on a per-frame stage's manifest.
pub fn lock_name(stage: &str) -> String {
    format!(".{stage}.lock")
}

/// `<stage>@<first 8 hex of key>`: where a stage folder made with `key` is kept aside.
pub fn aside_name(stage: &str, key: &str) -> String {
    format!("{stage}@{}", &key[..8.min(key.len())])
}

/// Whether `name` is a folder set aside from `stage`.
pub fn is_aside_of(name: &str, stage: &str) -> bool {
    name.strip_prefix(stage)
        .is_some_and(|rest| rest.starts_with('@'))
}

/// Moves a stage folder made with another key to [`aside_name`] beside it (replacing an older one of that
/// name), so a changed parameter never throws away a cache; `hysph clean` removes it.
pub fn set_aside(dir: &Path, old_key: &str) -> anyhow::Result<()> {
    move_aside(dir, old_key, "the scene changed")
}

/// The name a damaged stage folder is kept under: `<stage>@damaged`.
pub const DAMAGED: &str = "damaged";

/// Clears the way for a fresh run in the stage folder `dir`, which has no manifest this tool can read.
/// With a `manifest.json` that does not parse or does not match its checksum, the folder is kept aside as
/// `<stage>@damaged` (for the user to look at; `hysph clean` removes it); without one (a run killed before
/// it saved its first manifest) nothing in it was recorded, and it is removed. No folder: nothing to do.
pub fn clear_unreadable(dir: &Path) -> anyhow::Result<()> {
    if dir.join(super::manifest::FILE).exists() {
        move_aside(dir, DAMAGED, "its manifest is damaged")
    } else if dir.exists() {
        std::fs::remove_dir_all(dir).with_context(|| format!("cannot remove {}", dir.display()))
    } else {
        Ok(())
    }
}

/// Renames `dir` to `<stage>@<first 8 characters of tag>` beside it, saying `why`.
fn move_aside(dir: &Path, tag: &str, why: &str) -> anyhow::Result<()> {
    let stage = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let aside = dir.with_file_name(aside_name(&stage, tag));
    if aside.exists() {
        std::fs::remove_dir_all(&aside)?;
    }
    std::fs::rename(dir, &aside)
        .with_context(|| format!("cannot move the old cache to {}", aside.display()))?;
    eprintln!(
        "[{stage}] {why}: previous cache kept in {}",
        aside.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_frame_one() {
        assert_eq!(frame_name(1), "frame_0001.ply");
        assert_eq!(surface_name(12, "obj"), "surface_0012.obj");
        assert_eq!(volume_name(1), "fluid_0001.vdb");
        assert_eq!(picture_name(1), "frame_0001.png");
        assert_eq!(ocean_name(7), "ocean_0007.ply");
        assert_eq!(ocean_map_name(3, 7), "ocean_c3_0007.exr");
        assert_eq!(bodies_name(3), "bodies_0003.json");
        assert_eq!(body_mesh_name("box", 2), "body_box_0002.ply");
        assert_eq!(checkpoint_name(5), "checkpoints/checkpoint_0005.bin");
        assert_eq!(aside_name(SIM, "0123456789abcdef"), "sim@01234567");
        assert!(is_aside_of("sim@01234567", SIM));
        assert!(!is_aside_of("simx@0", SIM) && !is_aside_of(SIM, SIM));
        assert_eq!(aside_name(SIM, DAMAGED), "sim@damaged");
        assert!(is_aside_of("sim@damaged", SIM));
    }
}
