//! One stage alone: `hysph import`, `hysph sim`, `hysph whitewater`, and the per-frame stages `hysph surface|vdb|preview|ocean` (each
//! after the simulation, which it runs or resumes first if needed).

use super::{print_warnings, CacheArgs, FramesArgs};
use crate::pipeline::frames::FrameStage;
use crate::pipeline::progress::LogFormat;
use crate::pipeline::{import, layout};

/// `hysph import`: the scene's particles at t = 0 (made, or taken from the cache), and the resolved scene
/// beside them.
pub fn import(a: &CacheArgs) -> anyhow::Result<()> {
    let loaded = a.load()?;
    // The simulation's lock covers its import and the resolved scene.
    let _lock = crate::pipeline::lock::StageLock::take(
        &layout::scene_dir(&a.out, &loaded.name),
        layout::SIM,
    )?;
    let i = import::ensure(&loaded, &a.out)?;
    import::write_resolved_scene(&loaded, &a.out)?;
    println!(
        "import: {} fluid and {} boundary particles in {} ({})",
        i.particles.fluid_x.len(),
        i.particles.boundary.x.len(),
        layout::stage_dir(&a.out, &loaded.name, layout::IMPORT).display(),
        if i.cached { "from the cache" } else { "made" }
    );
    Ok(())
}

/// `hysph sim`: the simulation stage, made or resumed until complete.
pub fn sim(a: &CacheArgs, log: LogFormat) -> anyhow::Result<()> {
    let loaded = a.load()?;
    print_warnings(&loaded);
    crate::pipeline::run::simulation(&loaded, &a.out, log)
}

/// `hysph whitewater`: spray, foam and bubbles from the simulation, which it runs or resumes first.
pub fn whitewater(a: &CacheArgs, log: LogFormat) -> anyhow::Result<()> {
    let loaded = a.load()?;
    crate::pipeline::run::whitewater(&loaded, &a.out, log)
}

/// `hysph surface|vdb|preview|ocean`: `stage` on the frames asked for, after the simulation.
pub fn frames(stage: &dyn FrameStage, a: &FramesArgs, log: LogFormat) -> anyhow::Result<()> {
    let loaded = a.cache.load()?;
    crate::pipeline::run::after_simulation(stage, &loaded, &a.cache.out, a.frames, log)
}
