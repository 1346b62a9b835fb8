//! Non-penetration of solids. Akinci boundary particles push fluid away only through pressure, and the
//! pressure solvers correct compression only (C_i > 0). A particle with few fluid neighbours (a splash,
//! the thin crest of water pushed up a moving paddle) can stay below ρ_0 while it overlaps a wall's
//! particles, so nothing stops it sinking into the wall. After every step, [`Colliders::resolve`]
//! therefore moves every fluid particle whose centre lies inside a solid to the nearest point of that
//! solid's surface, [`SKIN`] · r outside it, and removes the part of its velocity into the solid relative
//! to the solid's surface velocity (an inelastic, frictionless contact, as position-based fluids handle
//! collisions; Macklin & Müller 2013). A particle outside every solid is left bit for bit as it was.
//!
//! The solids are the shapes the scene declares, not their sampled surfaces grown by a margin: box
//! obstacles, hemispheres (a dome above its base plane), closed meshes ([`MeshRegion`] keeps a margin,
//! which the scene sets to 0), and each rigid body's box or closed mesh in the body's frame; a box
//! pushes through its nearest face whose target stays in the container. The container is a clamp: a
//! centre outside [min, max] is put back on its faces and its outward velocity removed. Open meshes bound
//! no volume and are left to their particles. A particle pushed out of a body is a [`Contact`], whose
//! reaction the body takes.

pub use super::coupling::{Contact, Frame};
use glam::{Vec3, Vec3A};
use parry3d::query::PointQuery;
use parry3d::shape::TriMesh;
use rayon::prelude::*;

/// How far outside the exclusion region a pushed particle is put, as a fraction of r: enough that the
/// rounding of the position (and of a body's pose) cannot leave it a hair inside.
const SKIN: f32 = 1e-3;

/// The part of space a solid keeps fluid centres out of, in the solid's own frame.
pub enum Region {
    /// The box [min, max] (obstacles and box bodies).
    Box { min: Vec3A, max: Vec3A },
    /// The dome of this radius above the plane through its base centre.
    Dome { centre: Vec3A, radius: f32 },
    /// A closed mesh and everything within `margin` of its surface.
    Mesh(Box<MeshRegion>),
}

pub struct MeshRegion {
    /// With pseudo-normals (TriMeshFlags::ORIENTED), so points inside are told from points outside.
    pub trimesh: TriMesh,
    pub margin: f32,
    /// The mesh's bounds grown by the margin: a cheap test before the mesh query.
    pub lo: Vec3A,
    pub hi: Vec3A,
}

impl Region {
    /// An axis-aligned box around the region, in its frame.
    fn bounds(&self) -> (Vec3A, Vec3A) {
        match self {
            Region::Box { min, max } => (*min, *max),
            Region::Dome { centre, radius } => (
                *centre - Vec3A::new(*radius, 0.0, *radius),
                *centre + Vec3A::splat(*radius),
            ),
            Region::Mesh(m) => (m.lo, m.hi),
        }
    }

    /// If `p` lies in the region: the nearest point outside it (on its border plus [`SKIN`]) and the
    /// outward normal there. A box pushes through the nearest face that `allowed` accepts the target
    /// of (so water under a box standing on the floor is not pushed into the floor), else the nearest.
    fn exit(&self, p: Vec3A, skin: f32, allowed: &dyn Fn(Vec3A) -> bool) -> Option<(Vec3A, Vec3A)> {
        match self {
            Region::Box { min, max } => {
                if p.cmple(*min).any() || p.cmpge(*max).any() {
                    return None;
                }
                let mut best: Option<(f32, bool, Vec3A, Vec3A)> = None;
                for axis in 0..3 {
                    for (face, sign) in [(min[axis], -1.0f32), (max[axis], 1.0)] {
                        let depth = (p[axis] - face).abs();
                        let mut target = p;
                        target[axis] = face + sign * skin;
                        let mut normal = Vec3A::ZERO;
                        normal[axis] = sign;
                        let ok = allowed(target);
                        let better = match best {
                            None => true,
                            Some((d, was_ok, _, _)) => {
                                (ok && !was_ok) || (ok == was_ok && depth < d)
                            }
                        };
                        if better {
                            best = Some((depth, ok, target, normal));
                        }
                    }
                }
                best.map(|(_, _, t, n)| (t, n))
            }
            Region::Dome { centre, radius } => {
                let d = p - *centre;
                if d.y <= 0.0 || d.length_squared() >= radius * radius {
                    return None;
                }
                let n = d.try_normalize().unwrap_or(Vec3A::Y);
                Some((*centre + (radius + skin) * n, n))
            }
            Region::Mesh(m) => {
                if p.cmplt(m.lo).any() || p.cmpgt(m.hi).any() {
                    return None;
                }
                let q = Vec3::from(p);
                let proj = m.trimesh.project_local_point(q, false);
                let to_surface = Vec3A::from(proj.point) - p;
                let distance = to_surface.length();
                if !proj.is_inside && distance >= m.margin {
                    return None;
                }
                // Outward: from the surface towards p outside, from p towards the surface inside.
                let n = if proj.is_inside {
                    to_surface / distance
                } else {
                    -to_surface / distance
                };
                if !n.is_finite() {
                    return None;
                }
                Some((Vec3A::from(proj.point) + (m.margin + skin) * n, n))
            }
        }
    }
}

impl Frame {
    fn to_local(self, p: Vec3A) -> Vec3A {
        self.rotation.inverse() * (p - self.translation)
    }

    fn to_world(self, p: Vec3A) -> Vec3A {
        self.rotation * p + self.translation
    }

    /// A world-frame axis-aligned box around the body-frame box [lo, hi].
    fn world_bounds(self, (lo, hi): (Vec3A, Vec3A)) -> (Vec3A, Vec3A) {
        let (mut a, mut b) = (Vec3A::splat(f32::MAX), Vec3A::splat(f32::MIN));
        for k in 0..8 {
            let corner = Vec3A::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            );
            let w = self.to_world(corner);
            (a, b) = (a.min(w), b.max(w));
        }
        (a, b)
    }

    fn velocity_at(self, p: Vec3A) -> Vec3A {
        self.velocity + self.angular_velocity.cross(p - self.centre_of_mass)
    }
}

/// The velocity change that removes the part of `v` moving into a solid (outward normal `n`) relative
/// to its surface velocity `surface`; zero where the particle moves away from it.
fn stop_into(v: Vec3A, n: Vec3A, surface: Vec3A) -> Vec3A {
    -(v - surface).dot(n).min(0.0) * n
}

/// What [`Colliders::resolve`] did.
#[derive(Debug, Default, PartialEq)]
pub struct Resolved {
    /// Fluid particles moved out of a solid.
    pub moved: usize,
    /// The largest distance a particle was moved, m: how deep the deepest one had entered (plus the skin).
    pub deepest: f32,
    /// The contacts with rigid bodies, in particle order, for their reactions.
    pub contacts: Vec<Contact>,
}

/// Every solid of a scene, for [`Colliders::resolve`].
#[derive(Default)]
pub struct Colliders {
    /// Fluid centres stay in [min, max] (the container's box); `None` for no container check.
    pub container: Option<(Vec3A, Vec3A)>,
    /// Static solids, world frame.
    pub statics: Vec<Region>,
    /// Each rigid body's region, in its frame, by body index.
    pub bodies: Vec<(usize, Region)>,
    /// r, the particle radius: pushed particles land 10⁻³ r outside a solid.
    pub radius: f32,
}

impl Colliders {
    pub fn is_empty(&self) -> bool {
        self.container.is_none() && self.statics.is_empty() && self.bodies.is_empty()
    }

    /// Whether `p` lies inside one of the static solids (the container's box is not one of them).
    pub fn in_static_solid(&self, p: Vec3A) -> bool {
        self.statics
            .iter()
            .any(|r| r.exit(p, 0.0, &|_| true).is_some())
    }

    /// Whether `p` lies inside a static solid or inside a rigid body at its frame in `frames` (by body
    /// index; bodies without a frame are left out).
    pub fn in_solid(&self, frames: &[Frame], p: Vec3A) -> bool {
        self.in_static_solid(p)
            || self.bodies.iter().any(|(body, region)| {
                frames
                    .get(*body)
                    .is_some_and(|f| region.exit(f.to_local(p), 0.0, &|_| true).is_some())
            })
    }

    /// Moves every fluid particle out of every solid and removes its velocity into the solid. Each
    /// particle is treated on its own, so the result does not depend on the thread count.
    /// `frames` are the bodies' frames now, by body index.
    pub fn resolve(&self, frames: &[Frame], x: &mut [Vec3A], v: &mut [Vec3A]) -> Resolved {
        if self.is_empty() {
            return Resolved::default();
        }
        let skin = SKIN * self.radius;
        let (lo, hi) = self
            .container
            .unwrap_or((Vec3A::splat(f32::MIN), Vec3A::splat(f32::MAX)));
        let in_container = |p: Vec3A| p.cmpge(lo).all() && p.cmple(hi).all();
        // Most particles are far from every solid: find the few inside a solid's bounds (or outside
        // the container) first, then treat those one by one, in index order.
        let bounds: Vec<(Vec3A, Vec3A)> = (self.statics.iter().map(|r| r.bounds()))
            .chain(
                self.bodies
                    .iter()
                    .map(|(body, r)| frames[*body].world_bounds(r.bounds())),
            )
            .collect();
        let near = |p: &Vec3A| {
            !in_container(*p)
                || bounds
                    .iter()
                    .any(|(l, h)| p.cmpge(*l).all() && p.cmple(*h).all())
        };
        let candidates: Vec<usize> = (x.par_iter().enumerate())
            .with_min_len(4096)
            .filter(|(_, p)| near(p))
            .map(|(i, _)| i)
            .collect();
        let mut hits = Vec::new();
        let mut deepest = 0.0f32;
        for i in candidates {
            let (x, v) = (&mut x[i], &mut v[i]);
            let before = *x;
            let mut contact = None;
            for region in &self.statics {
                if let Some((q, n)) = region.exit(*x, skin, &in_container) {
                    *x = q;
                    *v += stop_into(*v, n, Vec3A::ZERO);
                }
            }
            for (body, region) in &self.bodies {
                let f = &frames[*body];
                let allowed = |q: Vec3A| in_container(f.to_world(q));
                if let Some((q, n)) = region.exit(f.to_local(*x), skin, &allowed) {
                    let (q, n) = (f.to_world(q), f.rotation * n);
                    let dv = stop_into(*v, n, f.velocity_at(q));
                    *x = q;
                    *v += dv;
                    if dv != Vec3A::ZERO {
                        contact = Some(Contact {
                            body: *body,
                            dv,
                            point: q,
                        });
                    }
                }
            }
            if !in_container(*x) {
                for axis in 0..3 {
                    if x[axis] < lo[axis] {
                        x[axis] = lo[axis];
                        v[axis] = v[axis].max(0.0);
                    } else if x[axis] > hi[axis] {
                        x[axis] = hi[axis];
                        v[axis] = v[axis].min(0.0);
                    }
                }
            }
            if *x != before {
                deepest = deepest.max((*x - before).length());
                hits.push(contact);
            }
        }
        Resolved {
            moved: hits.len(),
            deepest,
            contacts: hits.into_iter().flatten().collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    fn none(_: Vec3A) -> bool {
        true
    }

    #[test]
    fn a_box_pushes_through_its_nearest_allowed_face() {
        let b = Region::Box {
            min: Vec3A::ZERO,
            max: Vec3A::ONE,
        };
        assert!(b.exit(Vec3A::splat(1.5), 0.0, &none).is_none());
        let (q, n) = b.exit(Vec3A::new(0.5, 0.9, 0.5), 0.01, &none).unwrap();
        assert_eq!((q, n), (Vec3A::new(0.5, 1.0 + 0.01, 0.5), Vec3A::Y));
        // The floor face is nearest but not allowed: the side face takes it.
        let above_floor = |p: Vec3A| p.y > 0.0;
        let (q, n) = b
            .exit(Vec3A::new(0.2, 0.05, 0.5), 0.0, &above_floor)
            .unwrap();
        assert_eq!((q, n), (Vec3A::new(0.0, 0.05, 0.5), -Vec3A::X));
    }

    #[test]
    fn a_dome_pushes_radially_and_ignores_what_is_below_its_base() {
        let d = Region::Dome {
            centre: Vec3A::ZERO,
            radius: 1.0,
        };
        assert!(d.exit(Vec3A::new(0.5, -0.1, 0.0), 0.0, &none).is_none());
        let (q, n) = d.exit(Vec3A::new(0.0, 0.5, 0.0), 0.0, &none).unwrap();
        assert!((q - Vec3A::Y).length() < 1e-6 && (n - Vec3A::Y).length() < 1e-6);
    }

    #[test]
    fn a_mesh_keeps_points_out_of_it_and_out_of_its_margin() {
        // The unit cube, triangles wound counter-clockwise seen from outside.
        let vertices: Vec<Vec3A> = (0..8)
            .map(|k| Vec3A::new((k & 1) as f32, (k >> 1 & 1) as f32, (k >> 2 & 1) as f32))
            .collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        let cube = crate::geometry::Mesh::new(vertices, triangles);
        assert!(cube.signed_volume() > 0.99, "outward winding");
        let m = Region::Mesh(Box::new(MeshRegion {
            trimesh: cube.to_trimesh(),
            margin: 0.1,
            lo: Vec3A::splat(-0.1),
            hi: Vec3A::splat(1.1),
        }));
        // Inside, nearest the top face: out through it, to the margin.
        let (q, n) = m.exit(Vec3A::new(0.5, 0.8, 0.5), 0.0, &none).unwrap();
        assert!((q - Vec3A::new(0.5, 1.1, 0.5)).length() < 1e-5, "{q}");
        assert!((n - Vec3A::Y).length() < 1e-5);
        // Outside but within the margin: to the margin as well.
        let (q, _) = m.exit(Vec3A::new(1.05, 0.5, 0.5), 0.0, &none).unwrap();
        assert!((q - Vec3A::new(1.1, 0.5, 0.5)).length() < 1e-5, "{q}");
        assert!(m.exit(Vec3A::new(1.2, 0.5, 0.5), 0.0, &none).is_none());
    }

    #[test]
    fn a_moving_body_takes_the_velocity_into_it_and_reports_the_contact() {
        let c = Colliders {
            container: Some((Vec3A::splat(-10.0), Vec3A::splat(10.0))),
            statics: Vec::new(),
            bodies: vec![(
                0,
                Region::Box {
                    min: Vec3A::splat(-0.5),
                    max: Vec3A::splat(0.5),
                },
            )],
            radius: 0.0,
        };
        // The body is at x = 1 moving +x at 2 m/s; the particle sits in its +x face moving at 1 m/s.
        let frames = [Frame {
            rotation: Quat::IDENTITY,
            translation: Vec3A::new(1.0, 0.0, 0.0),
            centre_of_mass: Vec3A::new(1.0, 0.0, 0.0),
            velocity: Vec3A::new(2.0, 0.0, 0.0),
            angular_velocity: Vec3A::ZERO,
        }];
        let mut x = vec![Vec3A::new(1.45, 0.0, 0.0), Vec3A::new(3.0, 0.0, 0.0)];
        let mut v = vec![Vec3A::new(1.0, 0.5, 0.0), Vec3A::new(1.0, 0.0, 0.0)];
        let done = c.resolve(&frames, &mut x, &mut v);
        assert_eq!(x, [Vec3A::new(1.5, 0.0, 0.0), Vec3A::new(3.0, 0.0, 0.0)]);
        assert_eq!(v, [Vec3A::new(2.0, 0.5, 0.0), Vec3A::new(1.0, 0.0, 0.0)]);
        assert_eq!(done.moved, 1);
        assert_eq!(
            done.contacts,
            [Contact {
                body: 0,
                dv: Vec3A::new(1.0, 0.0, 0.0),
                point: Vec3A::new(1.5, 0.0, 0.0),
            }]
        );
    }

    #[test]
    fn the_container_clamps_and_stops_the_outward_velocity() {
        let c = Colliders {
            container: Some((Vec3A::ZERO, Vec3A::ONE)),
            radius: 0.0,
            ..Default::default()
        };
        let mut x = vec![Vec3A::new(-0.1, 0.5, 1.2)];
        let mut v = vec![Vec3A::new(-1.0, 3.0, 2.0)];
        let done = c.resolve(&[], &mut x, &mut v);
        assert_eq!((done.moved, done.contacts.len()), (1, 0));
        assert_eq!(x[0], Vec3A::new(0.0, 0.5, 1.0));
        assert_eq!(v[0], Vec3A::new(0.0, 3.0, 0.0));
    }
}
