//! Scene files: load TOML with `--set` overrides, validate with errors that name the file, line and key,
//! and turn the scene into particles and a [`SimConfig`](crate::sph::SimConfig).
//!
//! The files depend one way only, from the bottom up: [`schema`] (the format), [`error`], `keys` (key
//! paths and their lines), [`loaded`] ([`LoadedScene`]), [`prepared`], [`waves`] (relaxation zones and
//! their target seas), [`config`] (the solver's
//! `SimConfig`, by `TryFrom`); then the builders [`geometry`] (meshes) → [`sampling`] (particles) →
//! [`bodies`], [`colliders`], [`guide`] (the `[guide]` as the solver's guidance), each taking what it
//! needs as arguments; then [`build`] (the scene at t = 0)
//! on top of them, and [`settle`] (the import stage's settled start, which builds a simulation the same way);
//! and `ocean` (the `[ocean]` section into the spectral ocean's types, and its rules), `validate` (each section checks itself) and `overrides` (`--set`), which this
//! file's [`load`] uses. No file uses this one: it declares the files and re-exports their types.

pub mod bodies;
pub mod build;
pub mod colliders;
pub mod config;
pub mod error;
pub mod geometry;
pub mod guide;
mod keys;
pub mod loaded;
pub mod ocean;
mod overrides;
pub mod prepared;
pub mod resolution;
pub mod sampling;
pub mod schema;
pub mod settle;
mod validate;
pub mod waves;

pub use error::SceneError;
pub use loaded::LoadedScene;
pub use prepared::Prepared;
pub use schema::{
    BoxSpec, ExportSettings, FluidBlock, HemisphereSpec, MeshBoundary, Scale, Scene,
    SettleSettings, SimulationSettings, VdbCompression,
};

use std::path::Path;

/// Reads `file`, applies `KEY=VALUE` overrides and validates. Nothing is written.
pub fn load(file: &Path, sets: &[String]) -> Result<LoadedScene, SceneError> {
    let fname = file.display().to_string();
    let source = std::fs::read_to_string(file).map_err(|e| SceneError::Read {
        file: fname.clone(),
        message: e.to_string(),
    })?;
    parse(&source, &fname, file, sets)
}

/// [`load`] from text (`fname` names it in errors).
pub fn parse(
    source: &str,
    fname: &str,
    file: &Path,
    sets: &[String],
) -> Result<LoadedScene, SceneError> {
    // A reader error at a value (a wrong type, an unknown variant) is headed by the value's key.
    let at = |span: Option<std::ops::Range<usize>>, message: String| {
        let key = span.as_ref().and_then(|s| keys::path_at(source, s.start));
        let message = match key {
            Some(key) => format!("{key}: {message}"),
            None => message,
        };
        keys::error_in(fname, source, span, message)
    };
    // The file alone first, so schema errors point at its lines.
    let mut scene: Scene =
        toml::from_str(source).map_err(|e| at(e.span(), e.message().to_string()))?;
    let mut overridden = Vec::new();
    if !sets.is_empty() {
        let file_table: toml::Table =
            toml::from_str(source).map_err(|e| at(e.span(), e.message().to_string()))?;
        let mut table = file_table.clone();
        for arg in sets {
            let path = overrides::apply_set(&mut table, arg)?;
            overridden.push((path, arg.clone()));
        }
        scene = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| {
                // Name the override the reader fails on, not all of them.
                let message = e.message().to_string();
                let arg = overrides::culprit(&file_table, sets, &message)
                    .unwrap_or_else(|| sets.join(" "));
                SceneError::Set { arg, message }
            })?;
    }
    let name = match &scene.name {
        Some(n) => n.clone(),
        None => file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into()),
    };
    let problem = validate::validate(&scene, &name).into_iter().next();
    if let Some((path, message)) = problem.or_else(|| config::problem(&scene)) {
        if let Some((_, arg)) = overridden
            .iter()
            .find(|(p, _)| path.starts_with(p.as_str()))
        {
            return Err(SceneError::Set {
                arg: arg.clone(),
                message: format!("{path}: {message}"),
            });
        }
        return Err(keys::error_at(fname, source, &path, message));
    }
    resolve_mesh_paths(&mut scene, file);
    if scene.camera.is_none() {
        let v = |a: [f64; 3]| glam::Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
        scene.camera = Some(crate::preview::Camera::framing(
            v(scene.container.min),
            v(scene.container.max),
        ));
    }
    Ok(LoadedScene {
        scene,
        name,
        file: file.to_path_buf(),
        source: source.to_string(),
    })
}

/// Makes every relative mesh path relative to the scene file's folder, and absolute, so the resolved
/// scene written into the cache still finds the meshes.
fn resolve_mesh_paths(scene: &mut Scene, file: &Path) {
    let base = file.parent().unwrap_or(Path::new(""));
    let resolve = |m: &mut String| {
        let p = base.join(&*m);
        *m = std::fs::canonicalize(&p)
            .or_else(|_| std::path::absolute(&p))
            .unwrap_or(p)
            .to_string_lossy()
            .into_owned();
    };
    scene
        .boundaries
        .iter_mut()
        .for_each(|b| resolve(&mut b.mesh));
    scene
        .rigid_bodies
        .iter_mut()
        .filter_map(|b| b.mesh.as_mut())
        .for_each(resolve);
    scene
        .fluid
        .iter_mut()
        .filter_map(|f| f.mesh.as_mut())
        .for_each(resolve);
}
