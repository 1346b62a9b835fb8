//! The surface stage: `OUT/<scene>/surface/surface_0001.ply …` (binary PLY with normals; `.obj` beside it when
//! `surface.obj` is set), one mesh per simulation frame by [`crate::surface::reconstruct`], with the
//! parameters of the scene's `[surface]` section. A per-frame stage ([`super::frames`]).

use super::frames::FrameStage;
use crate::io::{mesh, ply};
use crate::scene::LoadedScene;
use anyhow::Context;
use std::path::Path;

pub const STAGE: &str = "surface";

/// `surface_0001.ply` for F = 1.
pub fn mesh_name(frame: usize, ext: &str) -> String {
    format!("surface_{frame:04}.{ext}")
}

pub struct Surface;

impl FrameStage for Surface {
    fn name(&self) -> &'static str {
        STAGE
    }

    fn command(&self) -> &'static str {
        "reconstruct"
    }

    fn parameters(&self, scene: &LoadedScene) -> String {
        format!(
            "particle_radius = {}\n{}",
            scene.scene.simulation.particle_radius,
            toml::to_string(&scene.scene.surface).expect("parameters serialise")
        )
    }

    fn files(&self, scene: &LoadedScene, frame: usize) -> Vec<String> {
        let mut files = vec![mesh_name(frame, "ply")];
        if scene.scene.surface.obj {
            files.push(mesh_name(frame, "obj"));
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
        let surface = crate::surface::reconstruct(&particles.x, radius, p);
        let comment = format!(
            "hysph {} surface of frame {frame}: {} particles, cube {} r, iso {}",
            env!("CARGO_PKG_VERSION"),
            particles.x.len(),
            p.cube_size,
            p.iso
        );
        let path = dir.join(mesh_name(frame, "ply"));
        mesh::write_ply(&path, &surface, &comment)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if p.obj {
            let path = dir.join(mesh_name(frame, "obj"));
            mesh::write_obj(&path, &surface, &comment)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        Ok(())
    }
}
