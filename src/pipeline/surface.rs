//! The `surface` stage: `OUT/<scene>/surface/surface_0001.ply …` (binary PLY with normals; `.obj` beside it
//! when `surface.obj` is set), one mesh per simulation frame by [`crate::surface::reconstruct`], with the
//! parameters of the scene's `[surface]` section. A per-frame stage ([`super::frames`]).

use super::frames::FrameStage;
use super::layout::{self, surface_name};
use crate::io::{mesh, ply};
use crate::scene::LoadedScene;
use anyhow::Context;
use std::path::Path;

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
        let surface = crate::surface::reconstruct(&particles.x, radius, p);
        let comment = format!(
            "hysph {} surface of frame {frame}: {} particles, cube {} r, iso {}",
            env!("CARGO_PKG_VERSION"),
            particles.x.len(),
            p.cube_size,
            p.iso
        );
        let path = dir.join(surface_name(frame, "ply"));
        mesh::write_ply(&path, &surface, &comment)
            .with_context(|| format!("cannot write {}", path.display()))?;
        if p.obj {
            let path = dir.join(surface_name(frame, "obj"));
            mesh::write_obj(&path, &surface, &comment)
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        Ok(())
    }
}
