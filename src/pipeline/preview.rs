//! The `preview` stage: `preview/frame_0001.png …`, each simulation frame's particles from the scene's camera,
//! coloured by speed with a colour bar (one fixed range for the whole run, so colours compare between
//! frames), and once every frame is there `contact_sheet.png` and the plots of `sim/stats.csv`
//! (`density_error.png`, `iterations.png`). A per-frame stage ([`super::frames`]) drawn by
//! [`crate::preview`].

use super::frames::FrameStage;
use super::layout::{self, picture_name};
use crate::io::ply;
use crate::preview::{self, Camera, RenderSettings, Splats};
use crate::scene::LoadedScene;
use anyhow::Context;
use std::path::Path;

/// The `preview` stage.
pub struct Preview;

/// The top of the speed colour bar: the scene's, or the free-fall speed from the container's top.
pub fn speed_max(scene: &LoadedScene) -> f32 {
    let s = &scene.scene;
    if s.preview.speed_max > 0.0 {
        return s.preview.speed_max as f32;
    }
    let g = s
        .simulation
        .gravity
        .iter()
        .map(|g| g * g)
        .sum::<f64>()
        .sqrt();
    let height = s.container.max[1] - s.container.min[1];
    ((2.0 * g * height).sqrt() as f32).max(0.1)
}

fn camera(scene: &LoadedScene) -> Camera {
    scene.scene.camera.expect("the loader fills in the camera")
}

impl FrameStage for Preview {
    fn name(&self) -> &'static str {
        layout::PREVIEW
    }

    fn parameters(&self, scene: &LoadedScene) -> String {
        format!(
            "particle_radius = {}\nspeed_max = {}\n{}\n{}",
            scene.scene.simulation.particle_radius,
            speed_max(scene),
            toml::to_string(&scene.scene.preview).expect("serialises"),
            toml::to_string(&camera(scene)).expect("serialises")
        )
    }

    fn files(&self, _scene: &LoadedScene, frame: usize) -> Vec<String> {
        vec![picture_name(frame)]
    }

    fn make(
        &self,
        scene: &LoadedScene,
        input: &Path,
        frame: usize,
        dir: &Path,
    ) -> anyhow::Result<()> {
        let particles = ply::read_particles(input)?;
        let p = &scene.scene.preview;
        let speed = preview::render::speeds(&particles.v);
        let mut settings = RenderSettings::new(
            p.width,
            p.height,
            scene.scene.simulation.particle_radius as f32,
        );
        settings.range = (0.0, speed_max(scene));
        settings.colormap = p.colormap;
        let image = preview::render(
            &Splats::new(&particles.x, &speed),
            &camera(scene),
            &settings,
        )
        .with_context(|| format!("cannot render frame {frame}"))?;
        let path = dir.join(picture_name(frame));
        image
            .write_png(&path)
            .with_context(|| format!("cannot write {}", path.display()))
    }

    fn finish(
        &self,
        scene: &LoadedScene,
        upstream: &Path,
        dir: &Path,
    ) -> anyhow::Result<Vec<String>> {
        let s = &scene.scene.simulation;
        let total = layout::frame_count(s.end_time, s.fps);
        // At most 24 tiles, evenly spread over the run.
        let step = total.div_ceil(24).max(1);
        let frames: Vec<_> = (1..=total)
            .step_by(step)
            .map(|f| (f, dir.join(picture_name(f))))
            .collect();
        preview::contact_sheet::write_contact_sheet(
            &dir.join(layout::CONTACT_SHEET),
            &frames,
            &preview::contact_sheet::SheetLayout::default(),
        )
        .context("cannot write the contact sheet")?;
        let mut files = vec![layout::CONTACT_SHEET.to_string()];
        for p in preview::plots::plot_stats(&upstream.join(layout::STATS), dir)? {
            files.push(
                p.file_name()
                    .expect("plots have names")
                    .to_string_lossy()
                    .into_owned(),
            );
        }
        Ok(files)
    }
}
