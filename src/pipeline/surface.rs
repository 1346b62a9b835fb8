//! The `surface` stage: `OUT/<scene>/surface/surface_0001.ply …` (binary PLY with normals and, when
//! `surface.velocity` is set, per-vertex `vx vy vz speed` from [`crate::surface::attributes`]; `.obj`
//! beside it, positions and normals only, when `surface.obj` is set), one mesh per simulation frame by
//! [`crate::surface::reconstruct`], with the parameters of the scene's `[surface]` section. A per-frame
//! stage ([`super::frames`]).

use super::frames::FrameStage;
use super::layout::{self, surface_name};
use crate::io::{mesh, ply};
use crate::scene::LoadedScene;
use anyhow::Context;
use glam::Vec3A;
use std::path::Path;

/// The per-vertex velocity properties of a surface PLY, in file order (m/s).
pub const VELOCITY_PROPERTIES: [&str; 4] = ["vx", "vy", "vz", "speed"];

/// The columns of [`VELOCITY_PROPERTIES`] at `vertices`: the particles' velocities interpolated with the
/// colour field's kernels, and their length.
fn velocity_columns(
    particles: &ply::ParticleFrame,
    vertices: &[Vec3A],
    kernels: &crate::surface::kernels::Kernels,
) -> Vec<Vec<f32>> {
    let u = crate::surface::attributes::velocities(kernels, &particles.v, vertices);
    vec![
        u.iter().map(|u| u.x).collect(),
        u.iter().map(|u| u.y).collect(),
        u.iter().map(|u| u.z).collect(),
        u.iter().map(|u| u.length()).collect(),
    ]
}

/// The `surface` stage.
pub struct Surface;

impl FrameStage for Surface {
    fn name(&self) -> &'static str {
        layout::SURFACE
    }

    fn parameters(&self, scene: &LoadedScene) -> String {
        format!(
            "particle_radius = {}\n{}",
            scene.scene.simulation.particle_radius,
            toml::to_string(&scene.scene.surface).expect("parameters serialise")
        )
    }

    fn files(&self, scene: &LoadedScene, frame: usize) -> Vec<String> {
        let mut files = vec![surface_name(frame, "ply")];
        if scene.scene.surface.obj {
            files.push(surface_name(frame, "obj"));
        }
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
        let p = &scene.scene.surface;
        let radius = scene.scene.simulation.particle_radius as f32;
        let kernels = crate::surface::kernels(&particles.x, radius, p);
        let (surface, _) = crate::surface::reconstruct_from(&kernels, &particles.x, radius, p);
        let comment = format!(
            "hysph {} surface of frame {frame}: {} particles, cube {} r, iso {}",
            env!("CARGO_PKG_VERSION"),
            particles.x.len(),
            p.cube_size,
            p.iso
        );
        let columns = if p.velocity {
            velocity_columns(&particles, &surface.vertices, &kernels)
        } else {
            Vec::new()
        };
        let extras: Vec<(&str, &[f32])> = VELOCITY_PROPERTIES
            .iter()
            .zip(&columns)
            .map(|(name, values)| (*name, &values[..]))
            .collect();
        let path = dir.join(surface_name(frame, "ply"));
        mesh::write_ply_with(&path, &surface, &extras, &comment)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if p.obj {
            let path = dir.join(surface_name(frame, "obj"));
            mesh::write_obj(&path, &surface, &comment)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        Ok(())
    }
}
