//! Rigid bodies in the water: a rapier3d world of dynamic and kinematic bodies, each carrying its boundary
//! particles, coupled two-way with the fluid as Akinci et al. 2012 do.
//!
//! Each time step the fluid sees every body at its pose and velocity at the step's start (the body's
//! particles are placed with [`RigidBodies::place`]); the pressure and divergence-free solves record the
//! reaction of every boundary term they apply to a fluid particle on the body particle it came from
//! ([`crate::sph::fields::Pairs::record_reaction`]); that impulse and angular impulse become a force and a
//! torque for the step, and rapier advances the bodies by the fluid's Δt under gravity, resolving contacts
//! between bodies, the container and the obstacles. Kinematic bodies follow their scripted velocity and take
//! no reaction. Body states are checkpointed in full (rapier's serde state), so a resumed run continues bit
//! for bit. The fluid solver sees the bodies only through [`MovingSolids`], which [`RigidBodies`]
//! implements.

pub use crate::sph::coupling::{BodyPose, Contact, Frame, MovingSolids, Samples, Wrench};
use glam::{Quat, Vec3, Vec3A};
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

/// The collision shape of a body or a static obstacle, in its own frame.
#[derive(Clone, Debug)]
pub enum Shape {
    /// A box of these half extents, centred on the frame's origin.
    Cuboid(Vec3),
    /// A closed triangle mesh (dynamic bodies collide through its convex decomposition).
    Mesh {
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
    },
}

/// How a body moves.
#[derive(Clone, Debug)]
pub enum Motion {
    /// Moved by gravity, the fluid and contacts, with these mass properties (body frame).
    Dynamic { mass: MassProperties },
    /// Scripted: this linear and angular velocity from `start` to `end` (s), at rest otherwise.
    Kinematic {
        velocity: Vec3,
        angular_velocity: Vec3,
        start: f64,
        end: f64,
    },
    /// Scripted wave-maker paddle (scene::bodies builds it from ocean::wavemaker).
    Paddle(Paddle),
}

/// A wave-maker paddle's script: X(t) = R(t − start) Σ s sin(ω(t − start) − φ), the half-cosine ramp
/// R(τ) = (1 − cos(πτ/ramp))/2 up to `ramp`; the same numbers as `ocean::wavemaker::Signal`.
///
/// A piston translates by X(t) along `axis`. A flap turns about the horizontal line through `hinge`
/// perpendicular to `axis` by θ = atan(X(t)/`lever`), X being the stroke at the still-water level
/// `lever` above the hinge. For the fluid, the body moves at the exact dX/dt (dθ/dt) at each step's
/// start; for rapier, each step's velocity is the chord from the body's pose now to the scripted pose
/// at the step's end, so the pose follows X(t) without drift whatever the steps are.
#[derive(Clone, Debug, PartialEq)]
pub struct Paddle {
    /// (s, ω, φ) per component: m, rad/s, rad.
    pub strokes: Vec<[f64; 3]>,
    pub start: f64,
    pub ramp: f64,
    pub flap: bool,
    /// Unit horizontal direction the waves travel.
    pub axis: Vec3,
    /// A point on the flap's hinge line (the floor under the paddle).
    pub hinge: Vec3,
    /// Hinge to still-water level, m.
    pub lever: f64,
}

impl Paddle {
    fn ramp(&self, tau: f64) -> (f64, f64) {
        if tau <= 0.0 {
            (0.0, 0.0)
        } else if tau >= self.ramp {
            (1.0, 0.0)
        } else {
            let w = std::f64::consts::PI / self.ramp;
            (0.5 * (1.0 - (w * tau).cos()), 0.5 * w * (w * tau).sin())
        }
    }

    /// X(t) and dX/dt (m, m/s).
    pub fn stroke(&self, t: f64) -> (f64, f64) {
        let tau = t - self.start;
        let (r, dr) = self.ramp(tau);
        if r == 0.0 && dr == 0.0 {
            return (0.0, 0.0);
        }
        let (mut x, mut u) = (0.0, 0.0);
        for &[s, w, p] in &self.strokes {
            let (sn, cs) = (w * tau - p).sin_cos();
            x += s * sn;
            u += s * w * cs;
        }
        (r * x, dr * x + r * u)
    }

    /// The flap's rotation axis: positive θ tips the top towards `axis` (up × axis).
    fn hinge_axis(&self) -> Vec3 {
        Vec3::Y.cross(self.axis)
    }

    /// θ(t) = atan(X/lever) and dθ/dt.
    fn angle(&self, t: f64) -> (f64, f64) {
        let (x, u) = self.stroke(t);
        let l = self.lever;
        (x.atan2(l), u * l / (l * l + x * x))
    }

    /// The body frame's pose at `t` for a body whose frame is at `rest` (translation; rotation identity).
    fn pose(&self, t: f64, rest: Vec3) -> (Vec3, Quat) {
        if self.flap {
            let q = Quat::from_axis_angle(self.hinge_axis(), self.angle(t).0 as f32);
            (self.hinge + q * (rest - self.hinge), q)
        } else {
            (rest + self.axis * self.stroke(t).0 as f32, Quat::IDENTITY)
        }
    }
}

/// One body as the scene describes it, with its boundary particles sampled in the body frame.
#[derive(Clone, Debug)]
pub struct BodySpec {
    pub name: String,
    pub shape: Shape,
    pub motion: Motion,
    /// Initial pose of the body frame.
    pub translation: Vec3,
    pub rotation: Quat,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    /// Coulomb friction of its contacts with other bodies and walls.
    pub friction: f32,
    /// Boundary particles in the body frame.
    pub particles: Vec<Vec3A>,
    /// Their volumes V_b (sph::boundary: lattice cells for boxes, Akinci's sums for meshes).
    pub volume: Vec<f32>,
}

/// A static collider for the bodies' contacts: the container's walls, obstacles.
#[derive(Clone, Debug)]
pub struct StaticShape {
    pub shape: Shape,
    pub translation: Vec3,
    pub rotation: Quat,
}

/// rapier's whole state, serialised into checkpoints.
#[derive(Serialize, Deserialize)]
struct World {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    ccd: CCDSolver,
}

struct Body {
    spec: BodySpec,
    handle: RigidBodyHandle,
}

/// The bodies of a run and the rapier world that moves them.
pub struct RigidBodies {
    world: World,
    pipeline: PhysicsPipeline,
    parameters: IntegrationParameters,
    gravity: Vec3,
    bodies: Vec<Body>,
}

fn collider(shape: &Shape, dynamic: bool) -> ColliderBuilder {
    match shape {
        Shape::Cuboid(h) => ColliderBuilder::cuboid(h.x, h.y, h.z),
        Shape::Mesh {
            vertices,
            triangles,
        } if dynamic => ColliderBuilder::convex_decomposition(vertices, triangles),
        Shape::Mesh {
            vertices,
            triangles,
        } => ColliderBuilder::trimesh(vertices.clone(), triangles.clone())
            .expect("static meshes are checked when the scene is loaded"),
    }
}

impl RigidBodies {
    /// The world of `bodies` among the fixed `statics`, under `gravity`. Every collider has a contact skin
    /// of `gap`/2, so touching shapes stay `gap` apart: one particle spacing keeps a layer of water
    /// between a body and a wall, where SPH would otherwise squeeze the last particles through the wall.
    pub fn new(bodies: Vec<BodySpec>, statics: &[StaticShape], gravity: Vec3A, gap: f32) -> Self {
        let mut world = World {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            ccd: CCDSolver::new(),
        };
        for s in statics {
            let c = collider(&s.shape, false)
                .position(Pose::from_parts(s.translation, s.rotation))
                .friction(0.5)
                .contact_skin(0.5 * gap);
            world.colliders.insert(c);
        }
        let bodies = bodies
            .into_iter()
            .map(|spec| {
                let pose = Pose::from_parts(spec.translation, spec.rotation);
                let builder = match &spec.motion {
                    Motion::Dynamic { mass } => {
                        RigidBodyBuilder::dynamic().additional_mass_properties(*mass)
                    }
                    Motion::Kinematic { .. } | Motion::Paddle(_) => {
                        RigidBodyBuilder::kinematic_velocity_based()
                    }
                };
                let rb = builder
                    .pose(pose)
                    .linvel(spec.velocity)
                    .angvel(spec.angular_velocity)
                    .can_sleep(false);
                let handle = world.bodies.insert(rb);
                let dynamic = matches!(spec.motion, Motion::Dynamic { .. });
                // The mass comes from the body's own properties, not from the collider's volume.
                let c = collider(&spec.shape, dynamic)
                    .density(0.0)
                    .friction(spec.friction)
                    .contact_skin(0.5 * gap);
                world
                    .colliders
                    .insert_with_parent(c, handle, &mut world.bodies);
                Body { spec, handle }
            })
            .collect();
        let mut me = Self {
            world,
            pipeline: PhysicsPipeline::new(),
            parameters: IntegrationParameters::default(),
            gravity: Vec3::from(gravity),
            bodies,
        };
        me.script(0.0);
        me
    }

    /// The boundary particles of all bodies, body after body: body-frame positions and cell volumes.
    pub fn particles(&self) -> impl Iterator<Item = (usize, &BodySpec)> {
        self.bodies.iter().map(|b| &b.spec).enumerate()
    }

    /// Sets the kinematic bodies' velocities for the step starting at `time` (paddles: the exact dX/dt
    /// or dθ/dt, the velocity the fluid sees).
    fn script(&mut self, time: f64) {
        for b in &self.bodies {
            let rb = &mut self.world.bodies[b.handle];
            match &b.spec.motion {
                &Motion::Kinematic {
                    velocity,
                    angular_velocity,
                    start,
                    end,
                } => {
                    let on = time >= start && time < end;
                    rb.set_linvel(if on { velocity } else { Vec3::ZERO }, true);
                    rb.set_angvel(if on { angular_velocity } else { Vec3::ZERO }, true);
                }
                Motion::Paddle(p) if p.flap => {
                    let w = p.hinge_axis() * p.angle(time).1 as f32;
                    rb.set_angvel(w, true);
                    rb.set_linvel(w.cross(rb.center_of_mass() - p.hinge), true);
                }
                Motion::Paddle(p) => {
                    rb.set_linvel(p.axis * p.stroke(time).1 as f32, true);
                    rb.set_angvel(Vec3::ZERO, true);
                }
                Motion::Dynamic { .. } => {}
            }
        }
    }

    /// Gives the paddles the chord velocities that take them from their pose now to their scripted
    /// pose at `end` over `dt` (rapier moves the centre of mass by linvel·dt and turns about it).
    fn chord(&mut self, end: f64, dt: f32) {
        for b in &self.bodies {
            if let Motion::Paddle(p) = &b.spec.motion {
                let rb = &mut self.world.bodies[b.handle];
                let (target, q) = p.pose(end, b.spec.translation);
                let com_target = target + q * rb.local_center_of_mass();
                rb.set_linvel((com_target - rb.center_of_mass()) / dt, true);
                let mut turn = q * rb.position().rotation.inverse();
                if turn.w < 0.0 {
                    turn = -turn;
                }
                let (axis, angle) = turn.to_axis_angle();
                rb.set_angvel(axis * angle / dt, true);
            }
        }
    }
}

impl MovingSolids for RigidBodies {
    fn len(&self) -> usize {
        self.bodies.len()
    }

    fn samples(&self, k: usize) -> Samples<'_> {
        let spec = &self.bodies[k].spec;
        Samples {
            x: &spec.particles,
            volume: &spec.volume,
        }
    }

    /// Writes the world positions and velocities of every body's boundary particles, body after body.
    fn place(&self, x: &mut [Vec3A], v: &mut [Vec3A]) {
        let mut k = 0;
        for b in &self.bodies {
            let rb = &self.world.bodies[b.handle];
            let pose = rb.position();
            let (com, lin, ang) = (rb.center_of_mass(), rb.linvel(), rb.angvel());
            for p in &b.spec.particles {
                let w = pose.transform_point(Vec3::from(*p));
                x[k] = Vec3A::from(w);
                v[k] = Vec3A::from(lin + ang.cross(w - com));
                k += 1;
            }
        }
    }

    /// Each body's centre of mass, world frame.
    fn centres(&self) -> Vec<Vec3A> {
        self.bodies
            .iter()
            .map(|b| Vec3A::from(self.world.bodies[b.handle].center_of_mass()))
            .collect()
    }

    /// Each body's frame and velocities now, for the fluid's contacts with it.
    fn frames(&self) -> Vec<Frame> {
        self.bodies
            .iter()
            .map(|b| {
                let rb = &self.world.bodies[b.handle];
                let p = rb.position();
                Frame {
                    rotation: p.rotation,
                    translation: Vec3A::from(p.translation),
                    centre_of_mass: Vec3A::from(rb.center_of_mass()),
                    velocity: Vec3A::from(rb.linvel()),
                    angular_velocity: Vec3A::from(rb.angvel()),
                }
            })
            .collect()
    }

    /// Gives each dynamic body the reaction of the fluid particles (of `mass`) pushed out of it, in order.
    fn take_contacts(&mut self, contacts: &[Contact], mass: f32) {
        for c in contacts {
            let b = &self.bodies[c.body];
            if let Motion::Dynamic { .. } = b.spec.motion {
                let rb = &mut self.world.bodies[b.handle];
                rb.apply_impulse_at_point(Vec3::from(-mass * c.dv), Vec3::from(c.point), true);
            }
        }
    }

    /// Advances the bodies by `dt` with the fluid's `wrenches` of the step (impulses over `dt`), then
    /// scripts the kinematic ones for the step starting at `time` + `dt`.
    fn step(&mut self, wrenches: &[Wrench], dt: f32, time: f64) {
        for (b, w) in self.bodies.iter().zip(wrenches) {
            let rb = &mut self.world.bodies[b.handle];
            rb.reset_forces(false);
            rb.reset_torques(false);
            rb.add_force((w.impulse / dt as f64).as_vec3(), true);
            rb.add_torque((w.angular / dt as f64).as_vec3(), true);
        }
        self.chord(time + dt as f64, dt);
        self.parameters.dt = dt;
        let w = &mut self.world;
        self.pipeline.step(
            self.gravity,
            &self.parameters,
            &mut w.islands,
            &mut w.broad_phase,
            &mut w.narrow_phase,
            &mut w.bodies,
            &mut w.colliders,
            &mut w.impulse_joints,
            &mut w.multibody_joints,
            &mut SoftBodySet::new(),
            &mut w.ccd,
            &(),
            &(),
        );
        self.script(time + dt as f64);
    }

    /// Every body's pose and velocities now.
    fn poses(&self) -> Vec<BodyPose> {
        self.bodies
            .iter()
            .map(|b| {
                let rb = &self.world.bodies[b.handle];
                let p = rb.position();
                BodyPose {
                    name: b.spec.name.clone(),
                    translation: p.translation.to_array(),
                    rotation: p.rotation.to_array(),
                    velocity: rb.linvel().to_array(),
                    angular_velocity: rb.angvel().to_array(),
                    centre_of_mass: rb.center_of_mass().to_array(),
                }
            })
            .collect()
    }

    /// rapier's state, for a checkpoint.
    fn save(&self) -> Vec<u8> {
        serde_json::to_vec(&self.world).expect("rapier's state serialises")
    }

    /// Continues from a [`Self::save`] of a run of the same scene.
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.world = serde_json::from_slice(bytes).map_err(|e| e.to_string())?;
        Ok(())
    }
}
