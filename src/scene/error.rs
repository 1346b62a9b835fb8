//! The scene's one error type: every message names the file (or the `--set` argument) and, where it
//! points into the file, the line and column.

/// A scene that failed to load. Every message names the file (or the `--set` argument) and, where it
/// points into the file, the line and column.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{file}: cannot read the scene file: {message}")]
    Read { file: String, message: String },
    #[error("{file}:{line}:{column}: {message}")]
    At {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: {message}")]
    File { file: String, message: String },
    #[error("--set {arg}: {message}")]
    Set { arg: String, message: String },
}
