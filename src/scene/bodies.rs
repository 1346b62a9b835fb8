//! The scene's rigid bodies as [`crate::rigid`] specs: boundary particles sampled in the body frame, mass
//! properties, and the static colliders (container walls, obstacles, mesh boundaries) they collide with.
//!
//! A body box's boundary particles are a shell of ⌈h/2r⌉ lattice layers whose outer layer lies r inside the
//! box's faces: water particles stop one spacing from that layer, so the water's edge (r from its particles)
//! is the box's face, and the volume the body displaces is the box's own, the one its mass is computed from.
//! For the same reason the container's contact walls are r inside its faces and the obstacles' r outside.
//! A mesh body carries the Poisson-disk samples of `[[boundaries]]` meshes (scene::geometry, on its
//! surface, Akinci volumes, cached like theirs), so its water's edge lies about r outside the mesh: the
//! buoyancy acts on the mesh grown by r while its mass is the mesh's own (docs/rigid-bodies.md).
//! Contacts keep one particle spacing between touching shapes (rigid::RigidBodies::new): a box resting on
//! the floor stands on one layer of water particles.

use super::error::SceneError;
use super::geometry::{self, SceneMesh};
use super::loaded::LoadedScene;
use super::sampling::{box_shell, wall_layout};
use super::schema::{BoxSpec, PaddleKind, Scene, Side, WaveSpec};
use crate::geometry::Mesh;
use crate::ocean::{wavemaker, Kinematics};
use crate::rigid::{BodySpec, Motion, Paddle, RigidBodies, Shape, StaticShape};
use crate::sph::boundary;
use crate::sph::boundary::WallLayout;
use crate::sph::kernel::CubicSpline;
use crate::sph::simulation::fluid_volume;
use crate::sph::SimConfig;
use glam::{EulerRot, Quat, Vec3, Vec3A};
use rapier3d::prelude::MassProperties;
use std::path::Path;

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

/// Whether the point `p` lies within `margin` of body `k`'s box at its initial pose (false for a mesh
/// body: scene::sampling tests those with their mesh).
pub fn near_body(scene: &Scene, k: usize, p: [f64; 3], margin: f64) -> bool {
    let b = &scene.rigid_bodies[k];
    let Some(c) = &b.cuboid else { return false };
    let centre: Vec3 = (v3(c.min) + v3(c.max)) * 0.5;
    let half = (v3(c.max) - v3(c.min)) * 0.5;
    let local = rotation(b.rotate).inverse() * (v3(p) - centre);
    (local.abs() - half).max_element() < margin as f32
}

/// The name body `k` has in the outputs.
pub fn body_name(scene: &Scene, k: usize) -> String {
    scene.rigid_bodies[k]
        .name
        .clone()
        .unwrap_or_else(|| format!("body{k}"))
}

/// Body `k`'s surface in its body frame (the box centred on the origin, or the scaled mesh), for the
/// exports.
pub fn body_mesh(ls: &LoadedScene, k: usize) -> Result<Mesh, SceneError> {
    let b = &ls.scene.rigid_bodies[k];
    if let Some(c) = &b.cuboid {
        return Ok(box_mesh(Vec3A::from((v3(c.max) - v3(c.min)) * 0.5)));
    }
    let m = ls.body_mesh(k)?;
    Ok(m.obj.mesh.scaled(m.placement.scale))
}

/// A box of half extents `h` centred on the origin, 8 corners and 12 outward-wound triangles.
fn box_mesh(h: Vec3A) -> Mesh {
    let vertices = (0..8)
        .map(|c| {
            let s = |bit: u32| if c & (1 << bit) != 0 { 1.0 } else { -1.0 };
            h * Vec3A::new(s(0), s(1), s(2))
        })
        .collect();
    // Two counter-clockwise (seen from outside) triangles per face; corner index bit a = +axis a.
    #[rustfmt::skip]
    let triangles = vec![
        [0, 2, 3], [0, 3, 1], // −z
        [4, 5, 7], [4, 7, 6], // +z
        [0, 1, 5], [0, 5, 4], // −y
        [2, 6, 7], [2, 7, 3], // +y
        [0, 4, 6], [0, 6, 2], // −x
        [1, 3, 7], [1, 7, 5], // +x
    ];
    Mesh::new(vertices, triangles)
}

/// The mesh bodies' meshes placed at their initial poses, for keeping fluid particles out of them.
pub fn placed_body_meshes(ls: &LoadedScene) -> Result<Vec<Mesh>, SceneError> {
    (0..ls.scene.rigid_bodies.len())
        .filter(|&k| ls.scene.rigid_bodies[k].mesh.is_some())
        .map(|k| ls.body_mesh(k).map(|m| m.placed()))
        .collect()
}

/// Mass properties of a uniform body of `shape` and `density`.
fn mass_properties(shape: &Shape, density: f32) -> MassProperties {
    match shape {
        Shape::Cuboid(half) => MassProperties::from_cuboid(density, *half),
        Shape::Mesh {
            vertices,
            triangles,
        } => MassProperties::from_trimesh(density, vertices, triangles),
    }
}

/// A body's shape and boundary particles in its body frame, where the frame is, and its volume.
struct Sampled {
    shape: Shape,
    translation: Vec3,
    particles: Vec<Vec3A>,
    volume: Vec<f32>,
    solid_volume: f64,
}

/// A box body's shell of boundary particles on the wall layout `w`, its first layer r − o inside its faces
/// (on the fluid lattice, r inside), in the body frame (the box's centre).
fn box_body(c: &BoxSpec, r: f64, w: &WallLayout, config: &SimConfig) -> Sampled {
    let d = 2.0 * r;
    let inset = r - w.offset as f64;
    let half = (v3(c.max) - v3(c.min)) * 0.5;
    let local = BoxSpec {
        min: [
            -half.x as f64 + inset,
            -half.y as f64 + inset,
            -half.z as f64 + inset,
        ],
        max: [
            half.x as f64 - inset,
            half.y as f64 - inset,
            half.z as f64 - inset,
        ],
    };
    let (particles, cell) = box_shell(&local, w.spacing as f64, w.layers, false);
    let volume = boundary::volumes(fluid_volume(config), d as f32, &vec![cell; particles.len()]);
    let size = 2.0 * half;
    Sampled {
        shape: Shape::Cuboid(half),
        translation: (v3(c.min) + v3(c.max)) * 0.5,
        particles,
        volume,
        solid_volume: (size.x * size.y * size.z) as f64,
    }
}

/// The name wave maker `k` has in the outputs.
pub fn wave_maker_name(scene: &Scene, k: usize) -> String {
    scene.wave_maker[k]
        .name
        .clone()
        .unwrap_or_else(|| format!("wave_maker{k}"))
}

/// The direction of `side` as an angle in the x–z plane from +x towards +z (radians).
pub fn side_angle(side: Side) -> f64 {
    match side {
        Side::PlusX => 0.0,
        Side::MinusX => std::f64::consts::PI,
        Side::PlusZ => std::f64::consts::FRAC_PI_2,
        Side::MinusZ => -std::f64::consts::FRAC_PI_2,
    }
}

/// The sea wave maker `k` makes (ocean::wavemaker; x = 0 at the paddle, t = 0 at its start), over the
/// depth level − container floor; `None` for a wave type a paddle cannot make (validation rejects it).
pub fn wave_maker_sea(scene: &Scene, k: usize) -> Option<Kinematics> {
    let w = &scene.wave_maker[k];
    let depth = w.level - scene.container.min[1];
    let dir = side_angle(w.direction);
    match w.wave {
        WaveSpec::Regular {
            height,
            period,
            phase,
        } => Some(wavemaker::regular(
            height,
            period,
            depth,
            dir,
            phase.to_radians(),
        )),
        WaveSpec::Jonswap {
            hs,
            tp,
            gamma,
            seed,
            components,
        } => Some(wavemaker::jonswap(
            hs,
            tp,
            gamma,
            seed,
            components as usize,
            depth,
            dir,
        )),
        WaveSpec::Still | WaveSpec::Ocean => None,
    }
}

/// Wave maker `k`'s paddle signal (ocean::wavemaker::Signal).
pub fn wave_maker_signal(scene: &Scene, k: usize) -> Option<wavemaker::Signal> {
    let w = &scene.wave_maker[k];
    let kind = match w.kind {
        PaddleKind::Piston => wavemaker::Paddle::Piston,
        PaddleKind::Flap => wavemaker::Paddle::Flap,
    };
    Some(wavemaker::Signal::for_sea(
        &wave_maker_sea(scene, k)?,
        kind,
        w.start,
        w.ramp,
    ))
}

/// Wave maker `k` as a scripted paddle: the signal's strokes, the unit direction the waves travel, the
/// flap's hinge on the container floor under the paddle's centre and its lever, level − floor.
pub fn paddle(scene: &Scene, k: usize) -> Option<Paddle> {
    let w = &scene.wave_maker[k];
    let signal = wave_maker_signal(scene, k)?;
    let (axis, sign) = w.direction.axis_sign();
    let mut a = Vec3::ZERO;
    a[axis] = sign as f32;
    let c = &w.cuboid;
    let floor = scene.container.min[1];
    Some(Paddle {
        strokes: signal
            .strokes
            .iter()
            .map(|s| [s.amplitude, s.omega, s.phase])
            .collect(),
        start: signal.start,
        ramp: signal.ramp,
        flap: w.kind == PaddleKind::Flap,
        axis: a,
        hinge: v3([
            0.5 * (c.min[0] + c.max[0]),
            floor,
            0.5 * (c.min[2] + c.max[2]),
        ]),
        lever: w.level - floor,
    })
}

/// Whether `p` lies within `margin` of wave maker `k`'s box at rest.
pub fn near_wave_maker(scene: &Scene, k: usize, p: [f64; 3], margin: f64) -> bool {
    let c = &scene.wave_maker[k].cuboid;
    (0..3).all(|a| p[a] > c.min[a] - margin && p[a] < c.max[a] + margin)
}

/// The bodies of the scene and the world that moves them, for the solver settings `config`; mesh samples
/// come from (and go to) `cache`.
pub fn rigid_bodies(
    ls: &LoadedScene,
    config: &SimConfig,
    cache: Option<&Path>,
) -> Result<RigidBodies, SceneError> {
    let scene = &ls.scene;
    let r = scene.simulation.particle_radius;
    let d = 2.0 * r;
    let walls = wall_layout(scene);
    let kernel = CubicSpline::new(config.support);
    let mut specs = Vec::new();
    for (k, b) in scene.rigid_bodies.iter().enumerate() {
        let sampled = match &b.cuboid {
            Some(c) => box_body(c, r, &walls, config),
            None => {
                let m: SceneMesh = ls.body_mesh(k)?;
                let (samples, _) = geometry::local_samples(&m, d, &kernel, cache).map_err(|e| {
                    ls.error_at(
                        &format!("rigid_bodies[{k}].mesh"),
                        format!("cannot store the mesh samples: {e}"),
                    )
                })?;
                let local = m.obj.mesh.scaled(m.placement.scale);
                Sampled {
                    solid_volume: local.signed_volume(),
                    shape: Shape::Mesh {
                        vertices: local.points(),
                        triangles: local.triangles,
                    },
                    translation: v3(b.translate),
                    particles: samples.x,
                    volume: samples.volume,
                }
            }
        };
        let motion = if b.kinematic {
            Motion::Kinematic {
                velocity: v3(b.velocity),
                angular_velocity: v3(b.angular_velocity),
                start: b.start,
                end: b.end,
            }
        } else {
            let density = b
                .density
                .unwrap_or_else(|| b.mass.unwrap_or(0.0) / sampled.solid_volume);
            let mut mass = mass_properties(&sampled.shape, density as f32);
            if let Some(c) = b.centre_of_mass {
                mass.local_com = v3(c);
            }
            Motion::Dynamic { mass }
        };
        specs.push(BodySpec {
            name: body_name(scene, k),
            shape: sampled.shape,
            motion,
            translation: sampled.translation,
            rotation: rotation(b.rotate),
            velocity: v3(b.velocity),
            angular_velocity: v3(b.angular_velocity),
            friction: b.friction as f32,
            volume: sampled.volume,
            particles: sampled.particles,
        });
    }
    for k in 0..scene.wave_maker.len() {
        let w = &scene.wave_maker[k];
        let sampled = box_body(&w.cuboid, r, &walls, config);
        let script = paddle(scene, k).ok_or_else(|| {
            ls.error_at(
                &format!("wave_maker[{k}].wave.type"),
                "a paddle makes \"regular\" or \"jonswap\" waves".into(),
            )
        })?;
        specs.push(BodySpec {
            name: wave_maker_name(scene, k),
            shape: sampled.shape,
            motion: Motion::Paddle(script),
            translation: sampled.translation,
            rotation: Quat::IDENTITY,
            velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            friction: 0.5,
            volume: sampled.volume,
            particles: sampled.particles,
        });
    }
    Ok(RigidBodies::new(
        specs,
        &statics(ls)?,
        v3(scene.simulation.gravity).into(),
        d as f32,
    ))
}

/// Contact shapes of the container's six walls (1 m thick slabs behind faces r inside the container), of
/// the obstacles (grown by r) and of the mesh boundaries.
fn statics(ls: &LoadedScene) -> Result<Vec<StaticShape>, SceneError> {
    let scene = &ls.scene;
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
    for b in &scene.beach {
        let placed = super::sampling::Beach::new(scene, b).mesh(scene, 4.0 * r);
        out.push(StaticShape {
            shape: Shape::Mesh {
                vertices: placed.points(),
                triangles: placed.triangles,
            },
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
        });
    }
    for m in ls.boundary_meshes()? {
        let placed = m.placed();
        out.push(StaticShape {
            shape: Shape::Mesh {
                vertices: placed.points(),
                triangles: placed.triangles,
            },
            translation: Vec3::ZERO,
            rotation: Quat::IDENTITY,
        });
    }
    Ok(out)
}
