//! The scene's meshes: `[[boundaries]]` and mesh `[[fluid]]` blocks read from OBJ and placed, with errors
//! that name the scene file, the key and the mesh file's line; mesh boundaries Poisson-disk sampled with
//! Akinci volumes and cached on disk (docs/geometry.md).
//!
//! A boundary is sampled in its scaled frame (scale changes distances, rotation and translation do not),
//! then posed: the samples and volumes depend on the mesh file, the scale and the kernel only, so two
//! placements of one mesh share one sampling, and a rigid body can carry the same samples.

use super::error::SceneError;
use super::loaded::LoadedScene;
use super::schema::{MeshBoundary, Scene};
use crate::geometry::{check_closed, obj, sampling, Mesh, Placement};
use crate::io::samples;
use crate::sph::boundary::akinci_volumes;
use crate::sph::kernel::CubicSpline;
use glam::{DVec3, Vec3A};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Poisson-disk distance of mesh boundary samples, in particle diameters 2r.
pub const SAMPLE_DISTANCE: f64 = 0.7;

/// Bumped whenever the sampling or the volumes change, so old cache files are not used.
const SAMPLER_VERSION: u32 = 1;

/// A mesh of the scene, read and checked.
#[derive(Clone, Debug)]
pub struct SceneMesh {
    /// Where it is in the scene file, e.g. `boundaries[0]` or `fluid[1]`.
    pub key: String,
    pub file: PathBuf,
    pub obj: obj::LoadedObj,
    pub placement: Placement,
}

impl SceneMesh {
    /// The mesh in scene coordinates.
    pub fn placed(&self) -> Mesh {
        self.obj.mesh.placed(&self.placement)
    }
}

/// A placement from the scene's keys.
pub fn placement(m: &MeshBoundary) -> Placement {
    let v = |a: [f64; 3]| DVec3::from_array(a);
    Placement {
        scale: v(m.scale.axes()),
        rotate_deg: v(m.rotate),
        translate: v(m.translate),
    }
}

/// How one mesh was turned into particles (a boundary sampled, or a fluid block filled), for the import
/// stage's log.
#[derive(Clone, Debug)]
pub struct SampleReport {
    pub key: String,
    pub file: PathBuf,
    /// Boundary particles sampled, or fluid particles filled in.
    pub particles: usize,
    /// A fluid block's mesh, not a boundary's.
    pub fluid: bool,
    /// Whether the samples came from the cache.
    pub cached: bool,
    pub seconds: f64,
    pub degenerate: usize,
}

impl LoadedScene {
    /// Reads the mesh of `key` (e.g. `boundaries[0]`); with `closed`, also checks it bounds a volume.
    fn read_mesh(
        &self,
        key: &str,
        m: &MeshBoundary,
        closed: bool,
    ) -> Result<SceneMesh, SceneError> {
        let file = PathBuf::from(&m.mesh);
        let obj =
            obj::load(&file).map_err(|e| self.error_at(&format!("{key}.mesh"), e.to_string()))?;
        if closed {
            check_closed(&obj.mesh).map_err(|e| {
                self.error_at(
                    &format!("{key}.mesh"),
                    format!(
                        "{}: the mesh must be closed {}, but {e}",
                        file.display(),
                        if key.starts_with("fluid") {
                            "to fill it with fluid"
                        } else {
                            "to be a rigid body (it needs a volume)"
                        }
                    ),
                )
            })?;
        }
        Ok(SceneMesh {
            key: key.to_string(),
            file,
            obj,
            placement: placement(m),
        })
    }

    /// The `[[boundaries]]` meshes, in scene order.
    pub fn boundary_meshes(&self) -> Result<Vec<SceneMesh>, SceneError> {
        (self.scene.boundaries.iter().enumerate())
            .map(|(i, m)| self.read_mesh(&format!("boundaries[{i}]"), m, false))
            .collect()
    }

    /// Per fluid block, its mesh if it is a mesh block (checked closed).
    pub fn fluid_meshes(&self) -> Result<Vec<Option<SceneMesh>>, SceneError> {
        (self.scene.fluid.iter().enumerate())
            .map(|(i, f)| {
                f.as_mesh()
                    .map(|m| self.read_mesh(&format!("fluid[{i}]"), &m, true))
                    .transpose()
            })
            .collect()
    }

    /// Rigid body `k`'s mesh (checked closed: a body needs a volume), if it is a mesh body.
    pub fn body_mesh(&self, k: usize) -> Result<SceneMesh, SceneError> {
        let b = &self.scene.rigid_bodies[k];
        let m = MeshBoundary {
            mesh: b.mesh.clone().unwrap_or_default(),
            translate: b.translate,
            rotate: b.rotate,
            scale: b.scale,
        };
        self.read_mesh(&format!("rigid_bodies[{k}]"), &m, true)
    }

    /// The scene with every mesh path replaced by the BLAKE3 of the file's bytes, for cache keys: a key
    /// follows the mesh's content, not where the file is (unreadable files keep their path).
    pub fn keyed_scene(&self) -> Scene {
        let mut s = self.scene.clone();
        let digest = |p: &mut String| {
            if let Ok(bytes) = std::fs::read(&*p) {
                *p = format!("blake3:{}", blake3::hash(&bytes).to_hex());
            }
        };
        s.boundaries.iter_mut().for_each(|b| digest(&mut b.mesh));
        s.rigid_bodies
            .iter_mut()
            .filter_map(|b| b.mesh.as_mut())
            .for_each(digest);
        s.fluid
            .iter_mut()
            .filter_map(|f| f.mesh.as_mut())
            .for_each(digest);
        s
    }
}

/// Samples of a mesh boundary in its scaled frame with their volumes V_b (m³).
#[derive(Clone, Debug, PartialEq)]
pub struct LocalSamples {
    pub x: Vec<Vec3A>,
    pub volume: Vec<f32>,
}

/// The cache key of a sampling: the mesh file's hash, the scale, the sample distance, the kernel support
/// and the sampler's version.
pub fn samples_key(digest: &blake3::Hash, scale: DVec3, distance: f64, support: f32) -> String {
    let text = format!(
        "hysph {} mesh samples v{SAMPLER_VERSION}\nmesh {}\nscale {:?}\ndistance {distance:?}\nsupport {support:?}\nseed {}\n",
        env!("CARGO_PKG_VERSION"),
        digest.to_hex(),
        scale.to_array(),
        sampling::SEED
    );
    blake3::hash(text.as_bytes()).to_hex().to_string()
}

/// Poisson-disk samples of `mesh` (already scaled) at `distance` with Akinci volumes for `kernel`.
pub fn sample_local(mesh: &Mesh, distance: f64, kernel: &CubicSpline) -> LocalSamples {
    let x: Vec<Vec3A> = sampling::poisson_disk(mesh, distance, sampling::SEED)
        .into_iter()
        .map(Vec3A::from)
        .collect();
    let volume = akinci_volumes(kernel, &x);
    LocalSamples { x, volume }
}

/// The samples of a scene mesh in its scaled frame (a rigid body's frame): from `cache` (a folder) if it
/// holds them, else sampled and, with a cache, stored there; and whether they came from the cache.
pub fn local_samples(
    mesh: &SceneMesh,
    spacing: f64,
    kernel: &CubicSpline,
    cache: Option<&Path>,
) -> std::io::Result<(LocalSamples, bool)> {
    let scale = mesh.placement.scale;
    let distance = SAMPLE_DISTANCE * spacing;
    let key = samples_key(&mesh.obj.digest, scale, distance, kernel.support());
    let file = cache.map(|d| d.join(format!("{}.bin", &key[..16])));
    if let Some((x, volume)) = file.as_deref().and_then(|f| samples::read(f, &key).ok()) {
        return Ok((LocalSamples { x, volume }, true));
    }
    let s = sample_local(&mesh.obj.mesh.scaled(scale), distance, kernel);
    if let Some(f) = &file {
        if let Some(dir) = f.parent() {
            std::fs::create_dir_all(dir)?;
        }
        samples::write(f, &key, &s.x, &s.volume)?;
    }
    Ok((s, false))
}

/// [`local_samples`] posed into the scene by the mesh's rotation and translation, with a report.
pub fn boundary_samples(
    mesh: &SceneMesh,
    spacing: f64,
    kernel: &CubicSpline,
    cache: Option<&Path>,
) -> std::io::Result<(LocalSamples, SampleReport)> {
    let start = Instant::now();
    let (local, cached) = local_samples(mesh, spacing, kernel, cache)?;
    let p = &mesh.placement;
    let r = p.rotation();
    let posed = LocalSamples {
        x: (local.x.iter())
            .map(|q| Vec3A::from((r * q.as_dvec3() + p.translate).as_vec3()))
            .collect(),
        volume: local.volume,
    };
    let report = SampleReport {
        key: mesh.key.clone(),
        file: mesh.file.clone(),
        particles: posed.x.len(),
        cached,
        seconds: start.elapsed().as_secs_f64(),
        degenerate: mesh.obj.degenerate,
        fluid: false,
    };
    Ok((posed, report))
}
