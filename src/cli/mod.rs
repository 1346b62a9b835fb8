//! The `hysph` subcommands: each module holds a command's arguments (clap) and what it runs. The binary
//! (src/main.rs) only parses the command line and dispatches here. The commands of the stages carry the
//! stages' names (`import`, `sim`, `surface`, `vdb`, `preview`, as their cache folders); the earlier names
//! `simulate`, `reconstruct` and `export` still work and say the new one ([`renamed`]).

pub mod assets;
pub mod batch;
pub mod bench;
pub mod cache;
pub mod check;
pub mod compare;
pub mod farm;
pub mod run;
pub mod stage;
pub mod waves;

use crate::pipeline::frames::FrameRange;
use crate::scene::{self, LoadedScene};
use std::path::PathBuf;

/// A scene file and its overrides.
#[derive(clap::Args)]
pub struct SceneArgs {
    /// Scene file (TOML), e.g. assets/scenes/dam_break_12k.toml.
    pub scene: PathBuf,
    /// Override a scene field by its dotted path, e.g. --set simulation.end_time=0.5 --set simulation.solver=dfsph.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

impl SceneArgs {
    /// The scene with its overrides applied, validated.
    pub fn load(&self) -> Result<LoadedScene, scene::SceneError> {
        scene::load(&self.scene, &self.sets)
    }
}

/// A scene and the cache root its stages write under (`OUT/<scene name>/<stage>/`).
#[derive(clap::Args)]
pub struct CacheArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Cache root folder.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
}

impl CacheArgs {
    /// The scene with its overrides, validated, and its meshes read (and checked closed where they must
    /// be), so a bad scene or mesh is rejected before any stage writes into the cache.
    pub fn load(&self) -> Result<LoadedScene, scene::SceneError> {
        let loaded = self.scene.load()?;
        loaded.check_meshes()?;
        Ok(loaded)
    }
}

/// A scene, its cache root and a frame range: the arguments of every per-frame stage.
#[derive(clap::Args)]
pub struct FramesArgs {
    #[command(flatten)]
    pub cache: CacheArgs,
    /// Only these frames, e.g. 10-20 or 7 (frames count from 1 at t = 0); for farm tasks.
    #[arg(long, value_parser = FrameRange::parse)]
    pub frames: Option<FrameRange>,
}

/// The scene's warnings ([`LoadedScene::warnings`]) on stderr.
pub fn print_warnings(loaded: &LoadedScene) {
    for w in loaded.warnings() {
        eprintln!("warning: {w}");
    }
}

/// The one line on stderr by which an earlier command name points to its new one.
pub fn renamed(old: &str, new: &str) {
    eprintln!("note: `hysph {old}` is now `hysph {new}`");
}
