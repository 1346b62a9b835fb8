//! [`LoadedScene`]: a scene as `scene::load` gives it, validated, every default filled in, with the text
//! it came from for errors that point at a key's line.

use super::error::SceneError;
use super::keys;
use super::schema::Scene;
use std::path::PathBuf;

/// A loaded, validated scene with every default filled in.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    /// Cache folder name.
    pub name: String,
    pub file: PathBuf,
    /// The scene file's text, for errors that point at a key's line.
    pub(super) source: String,
}

impl LoadedScene {
    /// An error about the key at `path` (e.g. `boundaries[0].mesh`), pointing at its line in the file.
    pub fn error_at(&self, path: &str, message: String) -> SceneError {
        keys::error_at(
            &self.file.display().to_string(),
            &self.source,
            path,
            message,
        )
    }

    /// The scene with every default written out, as TOML, headed by the tool version.
    pub fn resolved_toml(&self) -> Result<String, SceneError> {
        let mut scene = self.scene.clone();
        scene.name = Some(self.name.clone());
        let text = toml::to_string(&scene).map_err(|e| SceneError::File {
            file: self.file.display().to_string(),
            message: format!("cannot write the resolved scene as TOML: {e}"),
        })?;
        Ok(format!(
            "# Resolved by hysph {} from {}: every default filled in.\n{text}",
            env!("CARGO_PKG_VERSION"),
            self.file.display(),
        ))
    }
}
