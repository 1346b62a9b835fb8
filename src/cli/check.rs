//! `hysph check`: a scene file (and overrides) checked without running anything.

use super::{print_warnings, SceneArgs};

/// Loads and validates the scene and its meshes, prints its warnings on stderr and the resolved scene on
/// stdout.
pub fn run(a: &SceneArgs) -> anyhow::Result<()> {
    let loaded = a.load()?;
    loaded.check_meshes()?;
    print_warnings(&loaded);
    print!("{}", loaded.resolved_toml()?);
    Ok(())
}
