//! Per-frame stages (`surface`, `vdb`, `preview`, `ocean`; [`super::stage::STAGES`]): each frame's files depend only on that frame of
//! the simulation, so a stage can run on a range of frames (`--frames 10-20`), and several processes — farm
//! array tasks — can work on disjoint ranges of one cache at once.
//!
//! Safety with many processes: every file is written to a per-process temporary name and renamed; the
//! manifest is only changed under an exclusive lock on `OUT/<scene>/.<stage>.lock` (an OS file lock, released
//! if the process dies), re-read from disk and merged entry by entry, so no process overwrites another's
//! entries. A frame whose entries hash right is never made again; a bad or missing one is re-made.

use super::layout;
use super::lock::StageLock;
use super::manifest::{FileEntry, Manifest};
use crate::io::atomic;
use crate::scene::LoadedScene;
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// An inclusive range of frame numbers (1 = t 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    pub first: usize,
    pub last: usize,
}

impl FrameRange {
    /// Parses `A-B` or `A` (frame numbers from 1).
    pub fn parse(text: &str) -> Result<Self, String> {
        let number = |s: &str| -> Result<usize, String> {
            s.trim()
                .parse::<usize>()
                .ok()
                .filter(|&n| n >= 1)
                .ok_or_else(|| format!("`{s}` is not a frame number (frames count from 1)"))
        };
        let (first, last) = match text.split_once('-') {
            Some((a, b)) => (number(a)?, number(b)?),
            None => (number(text)?, number(text)?),
        };
        if first > last {
            return Err(format!(
                "--frames {text}: the first frame is after the last"
            ));
        }
        Ok(Self { first, last })
    }

    /// The range clipped to a run of `total` frames; an error if it reaches past it.
    pub fn within(range: Option<Self>, total: usize) -> anyhow::Result<Self> {
        let r = range.unwrap_or(Self {
            first: 1,
            last: total,
        });
        anyhow::ensure!(
            r.last <= total,
            "--frames {}-{}: the scene has frames 1-{total}",
            r.first,
            r.last
        );
        Ok(r)
    }
}

/// One per-frame stage.
pub trait FrameStage: Sync {
    /// The stage's name in [`super::stage::STAGES`] (its folder under `OUT/<scene>/`), e.g. `surface`.
    fn name(&self) -> &'static str;
    /// Whether `scene` has anything for this stage (e.g. `ocean` needs an `[ocean]` section); a stage a
    /// scene does not use is skipped by `hysph run`, listed as such by `status` and left out of the farm
    /// scripts. Default: every scene.
    fn used_by(&self, _scene: &LoadedScene) -> bool {
        true
    }
    /// The stage's parameters as text, hashed into its cache key together with the upstream key.
    fn parameters(&self, scene: &LoadedScene) -> String;
    /// The files frame `frame` makes, relative to the stage folder.
    fn files(&self, scene: &LoadedScene, frame: usize) -> Vec<String>;
    /// Makes frame `frame`'s files in `dir` (each written atomically) from the upstream frame file `input`.
    fn make(
        &self,
        scene: &LoadedScene,
        input: &Path,
        frame: usize,
        dir: &Path,
    ) -> anyhow::Result<()>;
    /// Files made from all frames together once every frame is there (e.g. a contact sheet), written into
    /// `dir` from the upstream folder `upstream`; listed in the manifest as frame 0. Default: none.
    fn finish(
        &self,
        _scene: &LoadedScene,
        _upstream: &Path,
        _dir: &Path,
    ) -> anyhow::Result<Vec<String>> {
        Ok(Vec::new())
    }
}

/// The stage's cache key: BLAKE3 of the tool version, the stage name, the upstream key and the parameters.
pub fn cache_key(stage: &dyn FrameStage, scene: &LoadedScene, upstream_key: &str) -> String {
    let text = format!(
        "hysph {} stage {}\nupstream {upstream_key}\n{}",
        env!("CARGO_PKG_VERSION"),
        stage.name(),
        stage.parameters(scene)
    );
    blake3::hash(text.as_bytes()).to_hex().to_string()
}

/// Progress of one frame, for the caller to print.
pub struct FrameDone {
    pub frame: usize,
    pub done: usize,
    pub of: usize,
    pub cached: bool,
    pub wall_seconds: f64,
}

/// What a stage run reports.
pub struct StageSummary {
    pub dir: PathBuf,
    pub range: FrameRange,
    pub made: usize,
    pub cached: usize,
    pub wall_seconds: f64,
}

/// Runs `stage` on `range` (default: all frames) of the simulation in `upstream` (a complete, verified
/// stage folder whose manifest has key `upstream_key`).
pub fn run(
    stage: &dyn FrameStage,
    scene: &LoadedScene,
    out: &Path,
    upstream: &Path,
    upstream_key: &str,
    range: Option<FrameRange>,
    mut progress: impl FnMut(&FrameDone),
) -> anyhow::Result<StageSummary> {
    let start = Instant::now();
    let up = Manifest::load(upstream)
        .with_context(|| format!("no readable manifest in {}", upstream.display()))?;
    let total = up.frames_total;
    let range = FrameRange::within(range, total)?;
    let scene_dir = layout::scene_dir(out, &scene.name);
    let dir = scene_dir.join(stage.name());
    let key = cache_key(stage, scene, upstream_key);
    {
        let _lock = StageLock::take(&scene_dir, stage.name())?;
        match Manifest::load(&dir) {
            Some(m) if m.key == key => {}
            other => {
                match other {
                    Some(old) => layout::set_aside(&dir, &old.key)?,
                    None => layout::clear_unreadable(&dir)?,
                }
                std::fs::create_dir_all(&dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
                empty_manifest(stage, &key, total).save(&dir)?;
            }
        }
    }
    let (mut made, mut cached) = (0, 0);
    let of = range.last - range.first + 1;
    for frame in range.first..=range.last {
        let files = stage.files(scene, frame);
        let current = Manifest::load(&dir).unwrap_or_else(|| empty_manifest(stage, &key, total));
        let good = files.iter().all(|f| {
            current
                .frames
                .iter()
                .any(|e| e.frame == frame && &e.file == f && e.check(&dir).is_none())
        });
        if good {
            cached += 1;
        } else {
            let input = upstream.join(layout::frame_name(frame));
            let entry = up.frames.iter().find(|e| e.frame == frame);
            match entry.and_then(|e| e.check(upstream)) {
                None if entry.is_some() => {}
                Some(bad) => anyhow::bail!("{}: {}", bad.path.display(), bad.problem),
                None => anyhow::bail!("{} has no frame {frame}", upstream.display()),
            }
            atomic::remove_temporaries(&dir, |t| files.iter().any(|f| f == t))?;
            stage.make(scene, &input, frame, &dir)?;
            let entries = files
                .iter()
                .map(|f| FileEntry::of(&dir, frame, f))
                .collect::<std::io::Result<Vec<_>>>()?;
            merge(&scene_dir, stage, &dir, frame, entries)?;
            made += 1;
        }
        progress(&FrameDone {
            frame,
            done: frame - range.first + 1,
            of,
            cached: good,
            wall_seconds: start.elapsed().as_secs_f64(),
        });
    }
    // The whole-run files, by whichever process sees the last frame arrive (or finds them missing), one
    // process at a time (under the lock).
    {
        let _lock = StageLock::take(&scene_dir, stage.name())?;
        let m = Manifest::load(&dir).unwrap_or_else(|| empty_manifest(stage, &key, total));
        let summary_good = m.frames.iter().any(|e| e.frame == 0)
            && m.frames
                .iter()
                .filter(|e| e.frame == 0)
                .all(|e| e.check(&dir).is_none());
        if m.complete && (made > 0 || !summary_good) {
            // A killed finish's temporaries: every one that is not of a frame's files (which other
            // processes may be writing now).
            let of_a_frame =
                |t: &str| (1..=total).any(|f| stage.files(scene, f).iter().any(|x| x == t));
            atomic::remove_temporaries(&dir, |t| !of_a_frame(t))?;
            let files = stage.finish(scene, upstream, &dir)?;
            if !files.is_empty() {
                let entries = files
                    .iter()
                    .map(|f| FileEntry::of(&dir, 0, f))
                    .collect::<std::io::Result<Vec<_>>>()?;
                merge_locked(&dir, 0, entries)?;
            }
        }
    }
    Ok(StageSummary {
        dir,
        range,
        made,
        cached,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

fn empty_manifest(stage: &dyn FrameStage, key: &str, total: usize) -> Manifest {
    Manifest::new(stage.name(), key, total)
}

/// Puts one frame's entries into the manifest on disk, under the lock: re-read, replace that frame's
/// entries, keep the others, sort, save.
fn merge(
    scene_dir: &Path,
    stage: &dyn FrameStage,
    dir: &Path,
    frame: usize,
    entries: Vec<FileEntry>,
) -> anyhow::Result<()> {
    let _lock = StageLock::take(scene_dir, stage.name())?;
    merge_locked(dir, frame, entries)
}

/// [`merge`] by a caller that holds the lock.
fn merge_locked(dir: &Path, frame: usize, entries: Vec<FileEntry>) -> anyhow::Result<()> {
    let mut m = Manifest::load(dir)
        .with_context(|| format!("the manifest in {} vanished during the run", dir.display()))?;
    m.frames.retain(|e| e.frame != frame);
    m.frames.extend(entries);
    m.frames
        .sort_by(|a, b| (a.frame, &a.file).cmp(&(b.frame, &b.file)));
    // Frame 0 holds the whole-run files; complete means every frame 1..=total is there.
    let frames: std::collections::BTreeSet<usize> = m
        .frames
        .iter()
        .map(|e| e.frame)
        .filter(|&f| f > 0)
        .collect();
    m.complete = frames.len() == m.frames_total;
    m.save(dir)
        .with_context(|| format!("cannot write the manifest in {}", dir.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges_parse_and_check() {
        assert_eq!(
            FrameRange::parse("10-20"),
            Ok(FrameRange {
                first: 10,
                last: 20
            })
        );
        assert_eq!(FrameRange::parse("7"), Ok(FrameRange { first: 7, last: 7 }));
        assert!(FrameRange::parse("0-3")
            .unwrap_err()
            .contains("count from 1"));
        assert!(FrameRange::parse("5-3").unwrap_err().contains("after"));
        assert!(FrameRange::parse("a").is_err());
        let r = FrameRange::parse("3-12").unwrap();
        assert!(FrameRange::within(Some(r), 10)
            .unwrap_err()
            .to_string()
            .contains("frames 1-10"));
        assert_eq!(
            FrameRange::within(None, 4).unwrap(),
            FrameRange { first: 1, last: 4 }
        );
    }
}
