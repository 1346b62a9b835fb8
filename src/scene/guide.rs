//! The scene's `[guide]` in the solver: crate::sph::forces::guide's spec. The target sea comes from
//! scene::waves::sea; the weight lattice covers the container at spacing 2r, each node with its distance
//! to the nearest guided static solid (boxes, hemispheres and beaches by formula, mesh boundaries by
//! parry), so the weight near them is exact and computed once; the guided bodies are found at their
//! current pose by the unit, from their boundary particles.

use super::error::SceneError;
use super::loaded::LoadedScene;
use super::sampling::{vec3, Beach, Solid as MeshSolid};
use super::schema::{BoxSpec, GuideSpec, HemisphereSpec, Scene, WaveSpec};
use crate::sph::forces::guide::Spec;
use crate::sph::forces::lattice::Lattice;
use crate::sph::forces::relaxation::Zone;
use glam::{Vec3, Vec3A};
use rayon::prelude::*;

/// The sections whose items `[guide].solids` can name, in the order the scene samples them.
pub const SECTIONS: [&str; 6] = [
    "obstacle",
    "hemisphere",
    "boundaries",
    "beach",
    "rigid_bodies",
    "wave_maker",
];

/// One solid the guidance leaves the water free near: an item of [`SECTIONS`] (`section`, `index`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Solid {
    pub section: usize,
    pub index: usize,
}

/// The number of items of section `k` of [`SECTIONS`].
fn count(scene: &Scene, k: usize) -> usize {
    [
        scene.obstacle.len(),
        scene.hemisphere.len(),
        scene.boundaries.len(),
        scene.beach.len(),
        scene.rigid_bodies.len(),
        scene.wave_maker.len(),
    ][k]
}

impl Solid {
    /// Its index among the run's moving solids (the rigid bodies, then the wave makers), if it is one.
    fn body(self, scene: &Scene) -> Option<usize> {
        match SECTIONS[self.section] {
            "rigid_bodies" => Some(self.index),
            "wave_maker" => Some(scene.rigid_bodies.len() + self.index),
            _ => None,
        }
    }

    /// Its name as a body, if it is one.
    fn body_name(self, scene: &Scene) -> Option<String> {
        match SECTIONS[self.section] {
            "rigid_bodies" => Some(super::bodies::body_name(scene, self.index)),
            "wave_maker" => Some(super::bodies::wave_maker_name(scene, self.index)),
            _ => None,
        }
    }
}

/// The solids `names` selects (every item of every section for `None`), sorted and without repeats; an
/// error gives the entry's index and what is allowed.
pub fn select(scene: &Scene, names: Option<&[String]>) -> Result<Vec<Solid>, (usize, String)> {
    let all: Vec<Solid> = (0..SECTIONS.len())
        .flat_map(|section| (0..count(scene, section)).map(move |index| Solid { section, index }))
        .collect();
    let Some(names) = names else { return Ok(all) };
    let mut out = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let found: Vec<Solid> = all
            .iter()
            .copied()
            .filter(|&s| {
                let section = SECTIONS[s.section];
                name == section
                    || *name == format!("{section}[{}]", s.index)
                    || s.body_name(scene).as_deref() == Some(name.as_str())
            })
            .collect();
        if found.is_empty() {
            let items: Vec<String> = all
                .iter()
                .map(|&s| format!("{}[{}]", SECTIONS[s.section], s.index))
                .collect();
            return Err((
                k,
                format!(
                    "\"{name}\" names no solid of the scene: allowed are the sections {} (all of one), \
                     an item ({}) or a body's name",
                    SECTIONS.join(", "),
                    match items.is_empty() {
                        true => "the scene has none".to_string(),
                        false => items.join(", "),
                    }
                ),
            ));
        }
        out.extend(found);
    }
    out.sort();
    out.dedup();
    Ok(out)
}

/// The blend distance: the scene's, or 10 r.
pub fn blend_distance(scene: &Scene, g: &GuideSpec) -> f64 {
    g.blend_distance
        .unwrap_or(10.0 * scene.simulation.particle_radius)
}

/// The still level the target is over: the guide's, or the `[ocean]`'s.
pub fn level(scene: &Scene, g: &GuideSpec) -> Option<f64> {
    g.level.or(scene.ocean.as_ref().map(|o| o.level))
}

/// The distance from `p` to the outside of the box `b` (0 inside).
fn box_distance(b: &BoxSpec, p: Vec3A) -> f32 {
    (vec3(b.min) - p)
        .max(p - vec3(b.max))
        .max(Vec3A::ZERO)
        .length()
}

/// The distance from `p` to the dome `h` (0 inside).
fn hemisphere_distance(h: &HemisphereSpec, p: Vec3A) -> f32 {
    ((p - vec3(h.center)).length() - h.radius as f32).max(0.0)
}

/// The distance from `p` to the plane of the beach's slope, from above (0 below it): at most the distance
/// to the beach itself, so the free zone is never smaller than asked.
fn beach_distance(b: &Beach, p: Vec3A) -> f32 {
    let u = b.sign * p[b.axis] as f64;
    let above = (p.y as f64 - b.height(u)).max(0.0);
    (above / (1.0 + b.slope * b.slope).sqrt()) as f32
}

/// The guidance of the scene, if it has a `[guide]`, with the relaxation bands `zones`.
pub fn spec(ls: &LoadedScene, zones: &[Zone]) -> Result<Option<Spec>, SceneError> {
    let scene = &ls.scene;
    let Some(g) = &scene.guide else {
        return Ok(None);
    };
    let target_spec = g
        .target
        .as_ref()
        .ok_or_else(|| ls.error_at("guide.target", "a [guide] needs a target".into()))?;
    let level = level(scene, g).ok_or_else(|| {
        ls.error_at(
            "guide.level",
            "a regular or JONSWAP target needs a level".into(),
        )
    })?;
    let target = super::waves::sea(
        ls,
        "guide.target",
        target_spec,
        level,
        g.direction.to_radians(),
        (g.start, g.ramp),
    )?;
    let solids = select(scene, g.solids.as_deref())
        .map_err(|(k, what)| ls.error_at(&format!("guide.solids[{k}]"), what))?;
    let r = scene.simulation.particle_radius;
    let c = &scene.container;
    let weights = Lattice::new(vec3(c.min), vec3(c.max), (2.0 * r) as f32);
    let mut spec = Spec {
        target,
        tau: g.tau as f32,
        weights,
        static_distance: Vec::new(),
        free_distance: g.free_distance as f32,
        blend_distance: blend_distance(scene, g) as f32,
        free_depth: g.free_depth.map(|d| d as f32),
        bodies: Vec::new(),
        body_spacing: (2.0 * r) as f32,
        bands: zones.iter().map(|z| (z.min, z.max)).collect(),
        target_spacing: {
            // 2h across and h up: a sea costs per column (its phases), and its velocities change over
            // a wavelength across but over the depth's decay upwards.
            let h = (scene.simulation.support_factor * r) as f32;
            Vec3A::new(2.0 * h, h, 2.0 * h)
        },
    };
    let distance = static_distance(ls, &solids, spec.reach())?;
    spec.bodies = (solids.iter())
        .filter_map(|s| s.body(scene))
        .map(|b| b as u32)
        .collect();
    spec.static_distance = (0..weights.len())
        .into_par_iter()
        .map(|n| distance(weights.node(weights.ijk(n))))
        .collect();
    Ok(Some(spec))
}

/// The distance from a point to the nearest static one of `solids` (bodies are left out), m: exact for
/// boxes, hemispheres and meshes, and at most the distance for beaches; meshes report `cap` from
/// there on; ∞ without static solids.
pub fn static_distance(
    ls: &LoadedScene,
    solids: &[Solid],
    cap: f32,
) -> Result<impl Fn(Vec3A) -> f32 + Sync, SceneError> {
    let scene = &ls.scene;
    let meshes = ls.boundary_meshes()?;
    let mut statics: Vec<Box<dyn Fn(Vec3A) -> f32 + Sync>> = Vec::new();
    for s in solids {
        let i = s.index;
        match SECTIONS[s.section] {
            "obstacle" => {
                let b = scene.obstacle[i].clone();
                statics.push(Box::new(move |p| box_distance(&b, p)));
            }
            "hemisphere" => {
                let h = scene.hemisphere[i].clone();
                statics.push(Box::new(move |p| hemisphere_distance(&h, p)));
            }
            "boundaries" => {
                let m = MeshSolid::new(&meshes[i].placed());
                statics.push(Box::new(move |p| m.distance(Vec3::from(p), cap)));
            }
            "beach" => {
                let b = Beach::new(scene, &scene.beach[i]);
                statics.push(Box::new(move |p| beach_distance(&b, p)));
            }
            _ => {}
        }
    }
    Ok(move |p: Vec3A| statics.iter().map(|d| d(p)).fold(f32::INFINITY, f32::min))
}

/// Whether the guide follows the `[ocean]`.
pub fn follows_ocean(scene: &Scene) -> bool {
    (scene.guide.as_ref()).is_some_and(|g| g.target == Some(WaveSpec::Ocean))
}
