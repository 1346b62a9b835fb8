//! The `vdb` stage (configured by the scene's `[export]` section): one OpenVDB file `fluid_0001.vdb …` per simulation frame with a level
//! set `surface` and fog grids `density` (water volume fraction φ), `velocity` (vec3, m/s) and `vorticity`
//! (|∇×v|, 1/s), sampled by [`crate::surface::volume`] with the `[surface]` kernel and iso value on voxels
//! of `[export] voxel_size`, written through `openvdb-sys` (deterministic bytes, docs/vdb.md). A per-frame
//! stage ([`super::frames`]) beside the surface stage: both read only the simulation. Scenes with rigid bodies
//! also get `body_<name>_0001.ply …`, each body's surface moved to its pose of the frame.

use super::frames::FrameStage;
use super::layout::{self, body_mesh_name, volume_name};
use crate::io::{mesh, ply, vdb};
use crate::scene::{bodies, LoadedScene, VdbCompression};
use crate::surface::volume::{self, VolumeSettings};
use anyhow::Context;
use glam::Vec3A;
use std::path::Path;

/// Every rigid body's mesh moved to its pose in the simulation's `bodies_NNNN.json` beside `input`.
fn write_bodies(scene: &LoadedScene, input: &Path, frame: usize, dir: &Path) -> anyhow::Result<()> {
    let poses_path = input.with_file_name(layout::bodies_name(frame));
    let poses: layout::BodiesFrame = serde_json::from_slice(
        &std::fs::read(&poses_path)
            .with_context(|| format!("cannot read {}", poses_path.display()))?,
    )
    .with_context(|| format!("{}: not a bodies file", poses_path.display()))?;
    for k in 0..scene.scene.rigid_bodies.len() {
        let name = bodies::body_name(&scene.scene, k);
        let pose = poses
            .bodies
            .iter()
            .find(|p| p.name == name)
            .with_context(|| format!("{}: no pose for body {name}", poses_path.display()))?;
        let rotation = glam::Quat::from_array(pose.rotation);
        let translation = Vec3A::from_array(pose.translation);
        let mut mesh = bodies::body_mesh(scene, k)?;
        for v in &mut mesh.vertices {
            *v = rotation * *v + translation;
        }
        let path = dir.join(body_mesh_name(&name, frame));
        let comment = format!("hysph body {name} frame {frame} t={:.9}", poses.time);
        mesh::write_ply(&path, &mesh, &comment)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// The `vdb` stage.
pub struct Vdb;

impl Vdb {
    fn settings(scene: &LoadedScene) -> VolumeSettings {
        let r = scene.scene.simulation.particle_radius as f32;
        let (s, e) = (&scene.scene.surface, &scene.scene.export);
        VolumeSettings {
            voxel_size: e.voxel_size as f32 * r,
            iso: s.iso,
            half_width: e.half_width as f32,
            min_density: e.min_density as f32,
        }
    }
}

impl FrameStage for Vdb {
    fn name(&self) -> &'static str {
        layout::VDB
    }

    fn parameters(&self, scene: &LoadedScene) -> String {
        format!(
            "particle_radius = {}\n{}{}",
            scene.scene.simulation.particle_radius,
            scene.scene.surface.kernel_text(),
            toml::to_string(&scene.scene.export).expect("parameters serialise")
        )
    }

    fn files(&self, scene: &LoadedScene, frame: usize) -> Vec<String> {
        let mut files = vec![volume_name(frame)];
        files.extend(
            (0..scene.scene.rigid_bodies.len())
                .map(|k| body_mesh_name(&bodies::body_name(&scene.scene, k), frame)),
        );
        files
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
        let radius = scene.scene.simulation.particle_radius as f32;
        let kernels = crate::surface::kernels(&particles.x, radius, &scene.scene.surface);
        let f = volume::sample(&kernels, &particles.v, &s);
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
            .with_context(|| format!("cannot write {}", path.display()))?;
        if !scene.scene.rigid_bodies.is_empty() {
            write_bodies(scene, input, frame, dir)?;
        }
        Ok(())
    }
}
