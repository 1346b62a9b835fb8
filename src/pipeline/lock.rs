//! Stage locks: an exclusive OS file lock on `OUT/<scene>/.<stage>.lock`, released when dropped or when
//! the process dies. The simulation (with the import and the resolved scene) and the whitewater stage
//! hold theirs for a whole run, so each has one writer at a time and may remove the temporaries a killed
//! writer left; a per-frame stage holds its own only while it changes its manifest, so farm tasks can
//! make disjoint frames at once ([`super::frames`]).

use super::layout;
use anyhow::Context;
use std::fs::File;
use std::path::Path;

/// An exclusive lock on a stage of a scene folder, held until dropped.
pub struct StageLock(File);

impl StageLock {
    /// Waits for and takes the lock of `stage` in `scene_dir` (which is made if missing).
    pub fn take(scene_dir: &Path, stage: &str) -> anyhow::Result<Self> {
        std::fs::create_dir_all(scene_dir)
            .with_context(|| format!("cannot create the output folder {}", scene_dir.display()))?;
        let path = scene_dir.join(layout::lock_name(stage));
        let f = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .with_context(|| format!("cannot open the lock file {}", path.display()))?;
        f.lock()
            .with_context(|| format!("cannot lock {}", path.display()))?;
        Ok(Self(f))
    }
}

impl Drop for StageLock {
    fn drop(&mut self) {
        let _ = self.0.unlock();
    }
}
