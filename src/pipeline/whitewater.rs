//! The whitewater stage: `OUT/<scene>/whitewater/whitewater_NNNN.ply` (the diffuse particles of frame F,
//! [`crate::io::diffuse`]), `counts.csv` (per frame: spray, foam and bubbles, and what was made and
//! removed), optionally `foam_NNNN.vdb` (a fog grid `foam`: foam particles per voxel of edge 2r), and
//! `manifest.json`; its wall time per frame goes to `OUT/<scene>/timings/whitewater.csv` (not a cache).
//! It runs for scenes with a `[whitewater]` section, on the finished simulation
//! ([`crate::whitewater::advance_frame`] between each two saved frames).
//!
//! Sequential and resumable: frame F needs frame F − 1's particles, which its PLY holds exactly, so
//! every frame is a checkpoint. A run keeps the longest run of frames that still hash right and goes on
//! from the last; a killed run ends byte-identical to an uninterrupted one. Its key is the simulation's
//! and the `[whitewater]` section: changing `[whitewater]` re-makes this stage and the stages that read
//! it (the preview), never the simulation.

use super::layout::{self, foam_volume_name, frame_count, frame_name, whitewater_name};
use super::manifest::{FileEntry, Manifest};
use crate::io::{atomic, diffuse, ply, vdb};
use crate::scene::LoadedScene;
use crate::whitewater::{self, Diffuse, Domain, Fluid, Kind, Report};
use anyhow::Context;
use glam::Vec3A;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

const STAGE: &str = layout::WHITEWATER;

/// The header of `counts.csv`.
pub const COUNTS_HEADER: &str = "frame,time,spray,foam,bubbles,generated,expired,left,capped";

/// The header of `timings/whitewater.csv`: the wall time of each frame (reading the frame, the
/// substeps, writing the files).
pub const TIMINGS_HEADER: &str = "frame,time,wall_ms";

/// Whether `scene` has a `[whitewater]` section.
pub fn used_by(scene: &LoadedScene) -> bool {
    scene.scene.whitewater.is_some()
}

/// BLAKE3 of the tool version, the simulation's key and the `[whitewater]` section.
pub fn cache_key(scene: &LoadedScene) -> String {
    let text = format!(
        "hysph {} stage {STAGE}\nupstream {}\n{}",
        env!("CARGO_PKG_VERSION"),
        super::sim::cache_key(scene),
        toml::to_string(&scene.scene.whitewater).expect("settings serialise")
    );
    blake3::hash(text.as_bytes()).to_hex().to_string()
}

/// Progress of one finished frame.
pub struct FrameProgress {
    pub frame: usize,
    pub frames: usize,
    pub counts: [usize; 3],
    pub report: Report,
    pub wall_seconds: f64,
}

/// What a finished run reports.
pub struct Summary {
    pub dir: PathBuf,
    pub frames: usize,
    pub cached_frames: usize,
    /// The most diffuse particles in any frame.
    pub peak: usize,
    pub wall_seconds: f64,
}

/// The foam density of `particles`: foam particles per voxel of edge `voxel`, splatted trilinearly onto
/// the voxel centres, in voxel order.
pub fn foam_density(particles: &[Diffuse], voxel: f32) -> Vec<([i32; 3], f32)> {
    let mut grid: BTreeMap<[i32; 3], f32> = BTreeMap::new();
    for d in particles.iter().filter(|d| d.kind == Kind::Foam) {
        let p = Vec3A::from(d.x) / voxel - Vec3A::splat(0.5);
        let base = p.floor();
        let f = p - base;
        for k in 0..8 {
            let o = [k & 1, (k >> 1) & 1, (k >> 2) & 1];
            let w: f32 = (0..3)
                .map(|a| if o[a] == 1 { f[a] } else { 1.0 - f[a] })
                .product();
            let c = [0, 1, 2].map(|a| base[a] as i32 + o[a]);
            *grid.entry(c).or_default() += w;
        }
    }
    grid.into_iter().filter(|(_, w)| *w > 0.0).collect()
}

/// The rigid bodies' frames (wave makers included) in the simulation's `bodies_NNNN.json` of `frame`, by
/// body index.
fn body_frames(sim_dir: &Path, frame: usize) -> anyhow::Result<Vec<crate::sph::collision::Frame>> {
    let path = sim_dir.join(layout::bodies_name(frame));
    let poses: layout::BodiesFrame = serde_json::from_slice(
        &std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?,
    )
    .with_context(|| format!("{}: not a bodies file", path.display()))?;
    Ok(poses
        .bodies
        .iter()
        .map(|b| crate::sph::collision::Frame {
            rotation: glam::Quat::from_array(b.rotation),
            translation: Vec3A::from_array(b.translation),
            centre_of_mass: Vec3A::from_array(b.centre_of_mass),
            velocity: Vec3A::from_array(b.velocity),
            angular_velocity: Vec3A::from_array(b.angular_velocity),
        })
        .collect())
}

/// Runs (or resumes) the whitewater stage of `scene` on its finished simulation in `out/<scene>/sim/`.
pub fn run(
    scene: &LoadedScene,
    out: &Path,
    mut progress: impl FnMut(&FrameProgress),
) -> anyhow::Result<Summary> {
    let settings = scene.scene.whitewater.as_ref().with_context(|| {
        format!(
            "{}: the scene has no [whitewater] section for the `whitewater` stage",
            scene.file.display()
        )
    })?;
    let root = layout::scene_dir(out, &scene.name);
    let sim_dir = root.join(layout::SIM);
    let sim = Manifest::load(&sim_dir)
        .filter(|m| m.complete && m.key == super::sim::cache_key(scene))
        .with_context(|| {
            format!(
                "{}: no finished simulation of this scene; run `hysph sim` first",
                sim_dir.display()
            )
        })?;
    let s = &scene.scene.simulation;
    let frames = frame_count(s.end_time, s.fps);
    anyhow::ensure!(
        sim.frames.len() == frames,
        "{}: the simulation has {} of {frames} frames",
        sim_dir.display(),
        sim.frames.len()
    );
    let dir = root.join(STAGE);
    // One process at a time makes this stage: the others wait, then find its frames cached.
    let _lock = super::lock::StageLock::take(&root, STAGE)?;
    let key = cache_key(scene);
    let mut manifest = Manifest::new(STAGE, &key, frames);
    let with_vdb = settings.foam_vdb;
    let frame_files = |frame: usize| {
        let mut f = vec![whitewater_name(frame)];
        if with_vdb {
            f.push(foam_volume_name(frame));
        }
        f
    };
    let mut done = 0;
    let counts_path = dir.join(layout::WHITEWATER_COUNTS);
    let mut csv = format!("{COUNTS_HEADER}\n");
    match Manifest::load(&dir) {
        Some(m) if m.key == key => {
            // counts.csv as the manifest recorded it; without it (damaged) the run starts over.
            let counts = m.table_text(&dir, layout::WHITEWATER_COUNTS);
            // The longest run of frames from 1 with all their files hashing right.
            let good = |f: usize| {
                frame_files(f).iter().all(|name| {
                    (m.frames.iter())
                        .any(|e| e.frame == f && e.file == *name && e.check(&dir).is_none())
                })
            };
            if let Some(counts) = counts {
                done = (1..=frames).take_while(|&f| good(f)).count();
                crate::io::stats::keep_rows_of(&mut csv, &counts, done as u64);
                manifest.frames = m.frames.into_iter().filter(|e| e.frame <= done).collect();
            }
        }
        Some(m) => layout::set_aside(&dir, &m.key)?,
        None => layout::clear_unreadable(&dir)?,
    }
    let timings_path = layout::timings_path(&root, STAGE);
    for d in [&dir, &root.join(layout::TIMINGS)] {
        std::fs::create_dir_all(d).with_context(|| format!("cannot create {}", d.display()))?;
    }
    // What a killed run left half-written (this process holds the stage's lock).
    atomic::remove_temporaries(&dir, |_| true)?;
    atomic::remove_temporaries(&root.join(layout::TIMINGS), |t| {
        t == layout::timings_name(STAGE)
    })?;
    let mut timings = format!("{TIMINGS_HEADER}\n");
    crate::io::stats::keep_rows(&mut timings, &timings_path, done as u64);
    let mut particles = if done > 0 {
        let last = dir.join(whitewater_name(done));
        diffuse::read(&last).with_context(|| format!("cannot resume from {}", last.display()))?
    } else {
        Vec::new()
    };
    if done == frames {
        eprintln!(
            "[{STAGE}] {frames} frames cached and verified in {}",
            dir.display()
        );
    } else if done > 0 {
        eprintln!("[{STAGE}] resuming after frame {done}");
    }

    let r = s.particle_radius as f32;
    let with_bodies = !scene.scene.rigid_bodies.is_empty() || !scene.scene.wave_maker.is_empty();
    let rigid = match with_bodies {
        true => Some(crate::scene::bodies::rigid_bodies(
            scene,
            &scene.sim_config()?,
            Some(&root.join(layout::MESHES)),
        )?),
        false => None,
    };
    let colliders = crate::scene::colliders::colliders(scene, rigid.as_ref())?;
    let c = &scene.scene.container;
    let bounds = (
        Vec3A::from_array(c.min.map(|v| v as f32)),
        Vec3A::from_array(c.max.map(|v| v as f32)),
    );
    let start = Instant::now();
    let read = |frame: usize| {
        let path = sim_dir.join(frame_name(frame));
        ply::read_particles(&path).with_context(|| format!("cannot read {}", path.display()))
    };
    let mut before = if done > 0 && done < frames {
        Some(read(done)?)
    } else {
        None
    };
    for frame in done + 1..=frames {
        let t = Instant::now();
        let after = read(frame)?;
        let mut report = Report::default();
        if let Some(b) = &before {
            // The bodies where the frame being made has them.
            let frames = match with_bodies {
                true => body_frames(&sim_dir, frame)?,
                false => Vec::new(),
            };
            let solid = |p: Vec3A| colliders.in_solid(&frames, p);
            let domain = Domain {
                radius: r,
                support: (s.support_factor * s.particle_radius) as f32,
                gravity: Vec3A::from_array(s.gravity.map(|g| g as f32)),
                bounds,
                solid: &solid,
            };
            report = whitewater::advance_frame(
                settings,
                &domain,
                Fluid { x: &b.x, v: &b.v },
                Fluid {
                    x: &after.x,
                    v: &after.v,
                },
                frame as u32,
                (1.0 / s.fps) as f32,
                &mut particles,
            );
        }
        let time = (frame - 1) as f64 / s.fps;
        let name = whitewater_name(frame);
        let comment = format!(
            "hysph {} whitewater frame {frame} t={time:.9}",
            env!("CARGO_PKG_VERSION")
        );
        diffuse::write(&dir.join(&name), &particles, &comment)
            .with_context(|| format!("cannot write {name}"))?;
        manifest.frames.push(FileEntry::of(&dir, frame, &name)?);
        if with_vdb {
            let voxel = 2.0 * r;
            let mut file = vdb::VdbFile::new(voxel as f64);
            file.fog("foam", &foam_density(&particles, voxel))?;
            let name = foam_volume_name(frame);
            file.write(&dir.join(&name), vdb::Compression::Blosc)
                .with_context(|| format!("cannot write {name}"))?;
            manifest.frames.push(FileEntry::of(&dir, frame, &name)?);
        }
        let counts = whitewater::counts(&particles);
        let wall = t.elapsed().as_secs_f64();
        csv.push_str(&format!(
            "{frame},{time:.6},{},{},{},{},{},{},{}\n",
            counts[0],
            counts[1],
            counts[2],
            report.generated,
            report.expired,
            report.left,
            report.capped,
        ));
        atomic::write_bytes(&counts_path, csv.as_bytes())
            .with_context(|| format!("cannot write {}", counts_path.display()))?;
        manifest.record_table(&dir, layout::WHITEWATER_COUNTS)?;
        timings.push_str(&format!("{frame},{time:.6},{:.1}\n", wall * 1e3));
        atomic::write_bytes(&timings_path, timings.as_bytes())
            .with_context(|| format!("cannot write {}", timings_path.display()))?;
        manifest.complete = frame == frames;
        manifest
            .save(&dir)
            .with_context(|| format!("cannot write the manifest in {}", dir.display()))?;
        progress(&FrameProgress {
            frame,
            frames,
            counts,
            report,
            wall_seconds: start.elapsed().as_secs_f64(),
        });
        before = Some(after);
    }
    // The most at once, over the rows kept from an earlier run too.
    let peak = (csv.lines().skip(1))
        .filter_map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (2..5)
                .map(|k| v.get(k)?.parse::<usize>().ok())
                .sum::<Option<usize>>()
        })
        .max()
        .unwrap_or(0);
    Ok(Summary {
        dir,
        frames,
        cached_frames: done,
        peak,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}
