//! The scene's rigid bodies as [`crate::rigid`] specs: boundary particles sampled in the body frame, mass
//! properties, and the static colliders (container walls, obstacles) they collide with.
//!
//! A body box's boundary particles are a shell of ⌈h/2r⌉ lattice layers whose outer layer lies r inside the
//! box's faces: water particles stop one spacing from that layer, so the water's edge (r from its particles)
//! is the box's face, and the volume the body displaces is the box's own, the one its mass is computed from.
//! For the same reason the container's contact walls are r inside its faces and the obstacles' r outside.
//! Contacts keep one particle spacing between touching shapes (rigid::RigidBodies::new): a box resting on
//! the floor stands on one layer of water particles.

use super::sampling::{boundary_layers, box_shell};
use super::{BoxSpec, Scene};
use crate::rigid::{BodySpec, Motion, RigidBodies, Shape, StaticShape};
use crate::surface::mesh::Mesh;
use glam::{EulerRot, Quat, Vec3, Vec3A};

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32)
}

/// The rotation of `rotate` (degrees about x, then y, then z).
pub fn rotation(rotate: [f64; 3]) -> Quat {
    let r = rotate.map(|d| d.to_radians() as f32);
    Quat::from_euler(EulerRot::ZYX, r[2], r[1], r[0])
}

fn grown(b: &BoxSpec, by: f64) -> BoxSpec {
    BoxSpec {
        min: b.min.map(|m| m - by),
        max: b.max.map(|m| m + by),
    }
}

/// Whether the point `p` lies within `margin` of body `k`'s box (at its initial pose).
pub fn near_body(scene: &Scene, k: usize, p: [f64; 3], margin: f64) -> bool {
    let b = &scene.rigid_bodies[k];
    let centre: Vec3 = (v3(b.cuboid.min) + v3(b.cuboid.max)) * 0.5;
    let half = (v3(b.cuboid.max) - v3(b.cuboid.min)) * 0.5;
    let local = rotation(b.rotate).inverse() * (v3(p) - centre);
    (local.abs() - half).max_element() < margin as f32
}

/// The bodies of `scene` and the world that moves them.
pub fn rigid_bodies(scene: &Scene) -> RigidBodies {
    let r = scene.simulation.particle_radius;
    let d = 2.0 * r;
    let layers = boundary_layers(scene);
    let specs = scene
        .rigid_bodies
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let centre = (v3(b.cuboid.min) + v3(b.cuboid.max)) * 0.5;
            let size = v3(b.cuboid.max) - v3(b.cuboid.min);
            let half = 0.5 * size;
            let local = BoxSpec {
                min: [-half.x as f64 + r, -half.y as f64 + r, -half.z as f64 + r],
                max: [half.x as f64 - r, half.y as f64 - r, half.z as f64 - r],
            };
            let (particles, cell) = box_shell(&local, d, layers, false);
            let volume = size.x * size.y * size.z;
            let motion = if b.kinematic {
                Motion::Kinematic {
                    velocity: v3(b.velocity),
                    angular_velocity: v3(b.angular_velocity),
                    start: b.start,
                    end: b.end,
                }
            } else {
                let mass = b
                    .mass
                    .unwrap_or_else(|| b.density.unwrap_or(0.0) * volume as f64)
                    as f32;
                let sq = size * size;
                Motion::Dynamic {
                    mass,
                    centre: Vec3::ZERO,
                    inertia: mass / 12.0 * Vec3::new(sq.y + sq.z, sq.x + sq.z, sq.x + sq.y),
                }
            };
            BodySpec {
                name: body_name(scene, k),
                shape: Shape::Cuboid(half),
                motion,
                translation: centre,
                rotation: rotation(b.rotate),
                velocity: v3(b.velocity),
                angular_velocity: v3(b.angular_velocity),
                friction: b.friction as f32,
                cell: vec![cell; particles.len()],
                particles,
            }
        })
        .collect();
    RigidBodies::new(
        specs,
        &statics(scene),
        v3(scene.simulation.gravity).into(),
        d as f32,
    )
}

/// Contact shapes of the container's six walls (1 m thick slabs behind faces r inside the container) and
/// of the obstacles (grown by r).
fn statics(scene: &Scene) -> Vec<StaticShape> {
    let r = scene.simulation.particle_radius;
    let c = grown(&scene.container, -r);
    let (lo, hi) = (v3(c.min), v3(c.max));
    let mid = (lo + hi) * 0.5;
    let half = (hi - lo) * 0.5;
    let thick = 0.5f32;
    let mut out = Vec::new();
    for axis in 0..3 {
        for side in [-1.0f32, 1.0] {
            let mut h = half + Vec3::splat(thick);
            h[axis] = thick;
            let mut t = mid;
            t[axis] += side * (half[axis] + thick);
            out.push(StaticShape {
                shape: Shape::Cuboid(h),
                translation: t,
                rotation: Quat::IDENTITY,
            });
        }
    }
    for o in &scene.obstacle {
        let g = grown(o, r);
        out.push(StaticShape {
            shape: Shape::Cuboid((v3(g.max) - v3(g.min)) * 0.5),
            translation: (v3(g.max) + v3(g.min)) * 0.5,
            rotation: Quat::IDENTITY,
        });
    }
    out
}

/// Body `k`'s surface in its body frame (the box centred on the origin), for the exports.
pub fn body_mesh(scene: &Scene, k: usize) -> Mesh {
    let b = &scene.rigid_bodies[k];
    let h = Vec3A::from((v3(b.cuboid.max) - v3(b.cuboid.min)) * 0.5);
    let vertices = (0..8)
        .map(|c| {
            let s = |bit: u32| if c & (1 << bit) != 0 { 1.0 } else { -1.0 };
            h * Vec3A::new(s(0), s(1), s(2))
        })
        .collect();
    // Two counter-clockwise (seen from outside) triangles per face; corner index bit a = +axis a.
    let triangles = vec![
        [0, 2, 3],
        [0, 3, 1], // −z
        [4, 5, 7],
        [4, 7, 6], // +z
        [0, 1, 5],
        [0, 5, 4], // −y
        [2, 6, 7],
        [2, 7, 3], // +y
        [0, 4, 6],
        [0, 6, 2], // −x
        [1, 3, 7],
        [1, 7, 5], // +x
    ];
    Mesh {
        vertices,
        triangles,
        normals: Vec::new(),
    }
}

/// The name body `k` has in the outputs.
pub fn body_name(scene: &Scene, k: usize) -> String {
    scene.rigid_bodies[k]
        .name
        .clone()
        .unwrap_or_else(|| format!("body{k}"))
}

/// Body particles' count, for reports.
pub fn particle_count(bodies: &RigidBodies) -> usize {
    bodies.particles().map(|(_, s)| s.particles.len()).sum()
}
