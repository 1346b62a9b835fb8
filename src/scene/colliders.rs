//! The scene's solids as the fluid's non-penetration test sees them ([`crate::sph::collision`]): each
//! solid as the scene declares it (the container's box, an obstacle's box, a hemisphere, a closed mesh, a
//! body's box or mesh), whatever the distance of its boundary particles to that surface.

use super::error::SceneError;
use super::loaded::LoadedScene;
use super::sampling::vec3 as v3;
use crate::geometry::{check_closed, Mesh};
use crate::rigid::{RigidBodies, Shape};
use crate::sph::collision::{Colliders, MeshRegion, Region};
use glam::Vec3A;

/// A closed mesh's region (its inside and every point within `margin` of it); `None` for an open mesh.
fn mesh_region(mesh: &Mesh, margin: f32) -> Option<Region> {
    check_closed(mesh).ok()?;
    let (lo, hi) = mesh.bounds();
    Some(Region::Mesh(Box::new(MeshRegion {
        trimesh: mesh.to_trimesh(),
        margin,
        lo: lo - Vec3A::splat(margin),
        hi: hi + Vec3A::splat(margin),
    })))
}

/// The container, the box obstacles, the hemispheres, the closed boundary meshes and the bodies of
/// `rigid` (their shapes in their frames).
pub fn colliders(ls: &LoadedScene, rigid: Option<&RigidBodies>) -> Result<Colliders, SceneError> {
    let s = &ls.scene;
    let r = s.simulation.particle_radius as f32;
    let mut statics: Vec<Region> = s
        .obstacle
        .iter()
        .map(|o| Region::Box {
            min: v3(o.min),
            max: v3(o.max),
        })
        .collect();
    statics.extend(s.hemisphere.iter().map(|h| Region::Dome {
        centre: v3(h.center),
        radius: h.radius as f32,
    }));
    for m in ls.boundary_meshes()? {
        statics.extend(mesh_region(&m.placed(), 0.0));
    }
    for b in &s.beach {
        let beach = super::sampling::Beach::new(s, b);
        statics.extend(mesh_region(&beach.mesh(s, 4.0 * r as f64), 0.0));
    }
    let mut bodies = Vec::new();
    for (k, spec) in rigid.into_iter().flat_map(|r| r.particles()) {
        let region = match &spec.shape {
            // A box body's particles lie r inside its box: the box is the region.
            Shape::Cuboid(half) => Some(Region::Box {
                min: -Vec3A::from(*half),
                max: Vec3A::from(*half),
            }),
            Shape::Mesh {
                vertices,
                triangles,
            } => mesh_region(
                &Mesh::new(
                    vertices.iter().map(|&v| Vec3A::from(v)).collect(),
                    triangles.clone(),
                ),
                0.0,
            ),
        };
        bodies.extend(region.map(|g| (k, g)));
    }
    Ok(Colliders {
        container: Some((v3(s.container.min), v3(s.container.max))),
        statics,
        bodies,
        radius: r,
    })
}
