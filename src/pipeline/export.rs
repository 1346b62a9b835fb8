//! The export stage (folder `vdb/`): one OpenVDB file `fluid_0001.vdb …` per simulation frame with a level
//! set `surface` and fog grids `density` (water volume fraction φ), `velocity` (vec3, m/s) and `vorticity`
//! (|∇×v|, 1/s), sampled by [`crate::surface::volume`] with the `[surface]` kernel and iso value on voxels
//! of `[export] voxel_size`, written through `openvdb-sys` (deterministic bytes, docs/vdb.md). A per-frame
//! stage ([`super::frames`]) beside the surface stage: both read only the simulation.

use super::frames::FrameStage;
use crate::io::{ply, vdb};
use crate::scene::{LoadedScene, VdbCompression};
use crate::surface::volume::{self, VolumeSettings};
use anyhow::Context;
use std::path::Path;

pub const STAGE: &str = "vdb";

/// `fluid_0001.vdb` for F = 1.
pub fn volume_name(frame: usize) -> String {
    format!("fluid_{frame:04}.vdb")
}

pub struct Export;

impl Export {
    fn settings(scene: &LoadedScene) -> VolumeSettings {
        let r = scene.scene.simulation.particle_radius as f32;
        let (s, e) = (&scene.scene.surface, &scene.scene.export);
        VolumeSettings {
            voxel_size: e.voxel_size as f32 * r,
            support: 2.0 * s.smoothing_length * r,
            volume: (2.0 * r).powi(3),
            iso: s.iso,
            half_width: e.half_width as f32,
            min_density: e.min_density as f32,
        }
    }
}

impl FrameStage for Export {
    fn name(&self) -> &'static str {
        STAGE
    }

    fn command(&self) -> &'static str {
        "export"
    }

    fn parameters(&self, scene: &LoadedScene) -> String {
        let s = &scene.scene.surface;
        format!(
            "particle_radius = {}\nsmoothing_length = {}\niso = {}\n{}",
            scene.scene.simulation.particle_radius,
            s.smoothing_length,
            s.iso,
            toml::to_string(&scene.scene.export).expect("parameters serialise")
        )
    }

    fn files(&self, _scene: &LoadedScene, frame: usize) -> Vec<String> {
        vec![volume_name(frame)]
    }

    fn make(
        &self,
        scene: &LoadedScene,
        input: &Path,
        frame: usize,
        dir: &Path,
    ) -> anyhow::Result<()> {
        let particles = ply::read_particles(input)?;
        let s = Self::settings(scene);
        let f = volume::sample(&particles.x, &particles.v, &s);
        let mut file = vdb::VdbFile::new(s.voxel_size as f64);
        file.level_set("surface", s.half_width, &f.surface)?
            .fog("density", &f.density)?
            .vec3("velocity", &f.velocity)?
            .fog("vorticity", &f.vorticity)?;
        let compression = match scene.scene.export.compression {
            VdbCompression::Blosc => vdb::Compression::Blosc,
            VdbCompression::Zip => vdb::Compression::Zip,
            VdbCompression::None => vdb::Compression::None,
        };
        let path = dir.join(volume_name(frame));
        file.write(&path, compression)
            .with_context(|| format!("cannot write {}", path.display()))
    }
}
