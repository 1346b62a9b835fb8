//! The scene at t = 0: the import stage's particles ([`LoadedScene::prepare_in`]) and the simulation with
//! its bodies and colliders ([`LoadedScene::build_with`]). This is the one file that calls the per-concept
//! builders (geometry → sampling → bodies, colliders), each of which takes what it needs as arguments.

use super::bodies;
use super::colliders;
use super::error::SceneError;
use super::geometry::{self, SampleReport};
use super::loaded::LoadedScene;
use super::prepared::Prepared;
use super::sampling::{self, Solid};
use crate::rigid::RigidBodies;
use crate::sph::boundary;
use crate::sph::coupling::{BodyPose, Contact, Frame, MovingSolids, Samples, Wrench};
use crate::sph::kernel::CubicSpline;
use crate::sph::particles::Boundary;
use crate::sph::simulation::fluid_volume;
use crate::sph::{SimConfig, Simulation};
use glam::Vec3A;
use std::path::Path;

/// How the bodies of a simulation [`LoadedScene::assemble`] builds move.
pub(super) enum Bodies {
    /// Two-way coupled and scripted, as the scene says.
    Free,
    /// Held at their scene poses: placed, never stepped, taking no reaction (the settle).
    Held,
}

/// Rigid bodies and wave makers held at their scene poses.
struct Held(RigidBodies);

impl MovingSolids for Held {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn samples(&self, k: usize) -> Samples<'_> {
        self.0.samples(k)
    }
    fn place(&self, x: &mut [Vec3A], v: &mut [Vec3A]) {
        self.0.place(x, v)
    }
    fn centres(&self) -> Vec<Vec3A> {
        self.0.centres()
    }
    fn frames(&self) -> Vec<Frame> {
        self.0.frames()
    }
    fn take_contacts(&mut self, _: &[Contact], _: f32) {}
    fn step(&mut self, _: &[Wrench], _: f32, _: f64) {}
    fn save(&self) -> Vec<u8> {
        self.0.save()
    }
    fn restore(&mut self, bytes: &[u8]) -> Result<(), String> {
        self.0.restore(bytes)
    }
    fn poses(&self) -> Vec<BodyPose> {
        self.0.poses()
    }
}

impl LoadedScene {
    /// Reads every mesh of the scene, so a bad one is reported before anything runs.
    pub fn check_meshes(&self) -> Result<(), SceneError> {
        self.boundary_meshes()?;
        for k in 0..self.scene.rigid_bodies.len() {
            if self.scene.rigid_bodies[k].mesh.is_some() {
                self.body_mesh(k)?;
            }
        }
        for m in self.fluid_meshes()?.iter().flatten() {
            sampling::fluid_solid(self, m)?;
        }
        Ok(())
    }

    /// Samples the scene's particles (the import stage's work), reading and sampling its meshes; with
    /// `cache`, mesh samples are taken from and stored in that folder. Also returns how each mesh boundary
    /// was sampled.
    pub fn prepare_in(
        &self,
        cache: Option<&Path>,
    ) -> Result<(Prepared, Vec<SampleReport>), SceneError> {
        let scene = &self.scene;
        let d = 2.0 * scene.simulation.particle_radius;
        let boundary_meshes = self.boundary_meshes()?;
        let fluid_meshes = self.fluid_meshes()?;
        let mut solids: Vec<Solid> = boundary_meshes
            .iter()
            .map(|m| Solid::new(&m.placed()))
            .collect();
        // Mesh bodies keep water out like mesh boundaries (their samples are on the surface too).
        solids.extend(bodies::placed_body_meshes(self)?.iter().map(Solid::new));
        let fluid_solids = fluid_meshes
            .iter()
            .map(|m| {
                m.as_ref()
                    .map(|m| sampling::fluid_solid(self, m))
                    .transpose()
            })
            .collect::<Result<Vec<_>, _>>()?;
        let near_body = |p: [f64; 3], margin: f64| {
            (0..scene.rigid_bodies.len()).any(|k| bodies::near_body(scene, k, p, margin))
                || (0..scene.wave_maker.len()).any(|k| bodies::near_wave_maker(scene, k, p, margin))
        };
        let (fluid_x, fluid_v, per_block) =
            sampling::fluid_particles(scene, &fluid_solids, &solids, near_body);

        let config = self.sim_config()?;
        let (mut x, cell) = sampling::boundary_particles(scene);
        let mut volume =
            boundary::volumes(fluid_volume(&config), 2.0 * config.particle_radius, &cell);
        let kernel = CubicSpline::new(config.support);
        let mut reports: Vec<SampleReport> = (fluid_meshes.iter().zip(&per_block))
            .filter_map(|(m, &n)| {
                let m = m.as_ref()?;
                Some(SampleReport {
                    key: m.key.clone(),
                    file: m.file.clone(),
                    particles: n,
                    cached: false,
                    seconds: 0.0,
                    degenerate: m.obj.degenerate,
                    fluid: true,
                })
            })
            .collect();
        for m in &boundary_meshes {
            let (s, r) = geometry::boundary_samples(m, d, &kernel, cache).map_err(|e| {
                self.error_at(
                    &format!("{}.mesh", m.key),
                    format!("cannot write the sample cache: {e}"),
                )
            })?;
            x.extend(s.x);
            volume.extend(s.volume);
            reports.push(r);
        }
        Ok((
            Prepared {
                fluid_x,
                fluid_v,
                boundary: Boundary {
                    x,
                    volume,
                    velocity: Vec::new(),
                },
            },
            reports,
        ))
    }

    /// [`Self::prepare_in`] without a cache.
    pub fn prepare(&self) -> Result<Prepared, SceneError> {
        Ok(self.prepare_in(None)?.0)
    }

    /// The simulation at t = 0 from prepared particles, with its rigid bodies; mesh bodies' samples come
    /// from (and go to) `mesh_cache`.
    pub fn build_with(
        &self,
        p: Prepared,
        mesh_cache: Option<&Path>,
    ) -> Result<Simulation, SceneError> {
        let mut config = self.sim_config()?;
        config.zones = super::waves::zones(self)?;
        config.guide = super::guide::spec(self, &config.zones)?;
        self.assemble(config, p, mesh_cache, Bodies::Free)
    }

    /// The simulation of `config` and the particles `p`, with the scene's colliders and its rigid bodies
    /// and wave makers, moving or `Bodies::Held` at their scene poses; mesh bodies' samples come from (and
    /// go to) `mesh_cache`.
    pub(super) fn assemble(
        &self,
        config: SimConfig,
        p: Prepared,
        mesh_cache: Option<&Path>,
        bodies: Bodies,
    ) -> Result<Simulation, SceneError> {
        let rigid = match self.scene.rigid_bodies.is_empty() && self.scene.wave_maker.is_empty() {
            true => None,
            false => Some(bodies::rigid_bodies(self, &config, mesh_cache)?),
        };
        let colliders = colliders::colliders(self, rigid.as_ref())?;
        let mut sim = Simulation::new(config, p.fluid_x, p.fluid_v, p.boundary);
        sim.set_colliders(colliders);
        match (rigid, bodies) {
            (None, _) => {}
            (Some(rigid), Bodies::Free) => sim.add_bodies(rigid),
            (Some(rigid), Bodies::Held) => sim.add_bodies(Held(rigid)),
        }
        Ok(sim)
    }

    /// [`Self::build_with`] without a mesh cache.
    pub fn build_from(&self, p: Prepared) -> Result<Simulation, SceneError> {
        self.build_with(p, None)
    }

    /// The simulation at t = 0: fluid particles, velocities and boundary particles (see [`Self::prepare`]).
    pub fn build(&self) -> Result<Simulation, SceneError> {
        self.build_from(self.prepare()?)
    }
}
