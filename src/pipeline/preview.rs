//! The `preview` stage: `preview/frame_0001.png …`, each simulation frame's particles from the scene's camera,
//! coloured by speed (or by a frame property, `preview.color_by`) with a colour bar (one fixed range for the whole run, so colours compare between
//! frames), and once every frame is there `contact_sheet.png` and the plots of `sim/stats.csv`
//! (`density_error.png`, `iterations.png`). A per-frame stage ([`super::frames`]) drawn by
//! [`crate::preview`].
//!
//! For a scene with `[whitewater]` each picture also shows the frame's diffuse particles
//! (`whitewater/whitewater_NNNN.ply`, which the whitewater stage makes first) as flat dots over the
//! splats: bubbles light grey-blue, then foam and spray white over them; `finish` also plots
//! `whitewater/counts.csv` as `whitewater_counts.png`, and the stage's key includes the `[whitewater]`
//! section (with the simulation's key, upstream of both, that is what the whitewater key covers).

use super::frames::FrameStage;
use super::layout::{self, picture_name, whitewater_name};
use super::manifest::Manifest;
use crate::io::{diffuse, ply};
use crate::preview::{self, Camera, Dots, RenderSettings, Splats};
use crate::scene::LoadedScene;
use anyhow::Context;
use glam::Vec3A;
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

/// Colour of bubbles' dots: light grey-blue, dimmer than spray and foam.
pub const BUBBLE_COLOUR: [u8; 3] = [150, 172, 200];
/// Colour of spray's and foam's dots.
pub const FOAM_COLOUR: [u8; 3] = [245, 247, 250];
/// World radius of a diffuse particle's dot, in particle radii.
pub const DOT_RADIUS: f32 = 0.35;

/// Whether the pictures draw whitewater: the scene has a `[whitewater]` section (the whitewater
/// stage's own test, not imported: that stage reads the simulation's key, whose module reads the stage
/// table that lists this stage).
fn uses_whitewater(scene: &LoadedScene) -> bool {
    scene.scene.whitewater.is_some()
}

/// The whitewater stage's folder beside the preview folder `dir`.
fn whitewater_dir(dir: &Path) -> std::path::PathBuf {
    dir.parent()
        .expect("a stage folder is inside its scene folder")
        .join(layout::WHITEWATER)
}

/// Positions of frame `frame`'s diffuse particles by kind (spray, foam, bubbles), from the complete
/// whitewater stage beside `dir` (the commands run it, or find it cached, before the preview); an error
/// when that stage is missing, unfinished or the frame's file damaged.
fn diffuse_positions(dir: &Path, frame: usize) -> anyhow::Result<[Vec<Vec3A>; 3]> {
    let ww = whitewater_dir(dir);
    let name = whitewater_name(frame);
    let m = Manifest::load(&ww)
        .filter(|m| m.complete)
        .with_context(|| {
            format!(
                "{}: no finished whitewater stage of this scene; run `hysph whitewater` first",
                ww.display()
            )
        })?;
    let entry = (m.frames.iter())
        .find(|e| e.frame == frame && e.file == name)
        .with_context(|| format!("{}: {name} is not in the manifest", ww.display()))?;
    if let Some(bad) = entry.check(&ww) {
        anyhow::bail!("{}: {}", bad.path.display(), bad.problem);
    }
    let path = ww.join(&name);
    let particles =
        diffuse::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
    // Indexed by `Kind`'s values: 0 spray, 1 foam, 2 bubble.
    let mut by_kind: [Vec<Vec3A>; 3] = Default::default();
    for d in &particles {
        by_kind[d.kind as usize].push(Vec3A::from(d.x));
    }
    Ok(by_kind)
}

impl FrameStage for Preview {
    fn name(&self) -> &'static str {
        layout::PREVIEW
    }

    fn parameters(&self, scene: &LoadedScene) -> String {
        let mut text = format!(
            "particle_radius = {}\nspeed_max = {}\n{}\n{}",
            scene.scene.simulation.particle_radius,
            speed_max(scene),
            toml::to_string(&scene.scene.preview).expect("serialises"),
            toml::to_string(&camera(scene)).expect("serialises")
        );
        // Only with whitewater, so a scene without it keeps its key and pictures. The simulation's key is
        // upstream of this one, so with the section this covers all the whitewater key does.
        if let Some(ww) = &scene.scene.whitewater {
            text.push_str(&format!(
                "\n[whitewater]\n{}\ndots = {DOT_RADIUS} {FOAM_COLOUR:?} {BUBBLE_COLOUR:?}",
                toml::to_string(ww).expect("serialises")
            ));
        }
        text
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
        let mut settings = RenderSettings::new(
            p.width,
            p.height,
            scene.scene.simulation.particle_radius as f32,
        );
        let scalar = match p.property() {
            None => {
                settings.range = (0.0, speed_max(scene));
                preview::render::speeds(&particles.v)
            }
            Some(name) => {
                let [lo, hi] = p.range.unwrap_or([0.0, 1.0]);
                settings.range = (lo as f32, hi as f32);
                (particles.property(name))
                    .with_context(|| format!("{} has no property {name}", input.display()))?
                    .to_vec()
            }
        };
        settings.colormap = p.colormap;
        let diffuse = if uses_whitewater(scene) {
            Some(diffuse_positions(dir, frame)?)
        } else {
            None
        };
        let radius = DOT_RADIUS * settings.radius;
        let dots: Vec<Dots> = diffuse
            .iter()
            .flat_map(|[spray, foam, bubbles]| {
                [
                    (bubbles, BUBBLE_COLOUR),
                    (foam, FOAM_COLOUR),
                    (spray, FOAM_COLOUR),
                ]
                .map(|(positions, colour)| Dots {
                    positions,
                    radius,
                    colour,
                })
            })
            .collect();
        let image = preview::render_with_dots(
            &Splats::new(&particles.x, &scalar),
            &dots,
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
        // The plots first: a damaged stats.csv (which no manifest lists) then stops the stage before it
        // writes any whole-run file.
        let stats = upstream.join(layout::STATS);
        let plots = preview::plots::plot_stats(&stats, dir)
            .with_context(|| format!("cannot plot {}", stats.display()))?;
        preview::contact_sheet::write_contact_sheet(
            &dir.join(layout::CONTACT_SHEET),
            &frames,
            &preview::contact_sheet::SheetLayout::default(),
        )
        .context("cannot write the contact sheet")?;
        let mut files = vec![layout::CONTACT_SHEET.to_string()];
        for p in plots {
            files.push(
                p.file_name()
                    .expect("plots have names")
                    .to_string_lossy()
                    .into_owned(),
            );
        }
        if uses_whitewater(scene) {
            let counts = whitewater_dir(dir).join(layout::WHITEWATER_COUNTS);
            preview::plots::plot_whitewater_counts(
                &counts,
                &dir.join(layout::WHITEWATER_COUNTS_PLOT),
            )
            .context("cannot plot the whitewater counts")?;
            files.push(layout::WHITEWATER_COUNTS_PLOT.to_string());
        }
        Ok(files)
    }
}
