//! The time step shared by every solver (Algorithm 1 / DFSPH's step):
//! neighbour search → ρ_i, α_i → divergence-free solve (dfsph, hysph) → non-pressure forces
//! ([`super::forces`]: velocity filters, a = g + the units' accelerations) → CFL Δt within the bounds →
//! the units' commits → v* = v + Δt a → pressure solver (updates x, v) → moving solids' step
//! ([`super::coupling`]) → blow-up check → non-penetration of solids ([`super::collision`]).

mod state;

pub use state::{Section, SimState, BODIES_SECTION};

use super::boundary;
use super::collision::Colliders;
use super::coupling::{BodyCoupling, BodyPose, MovingSolids};
use super::fields::{At, GradientCache, Pairs};
use super::forces::{self, Flow, FrameFields, FrameProperty, Unit};
use super::kernel::{CubicSpline, KernelTable};
use super::neighbours::{z_order, Csr, UniformGrid};
use super::particles::{Boundary, Fluid};
use super::pressure::{
    divergence::DivergenceSolver, DensityError, PressureReport, PressureSolver, SolverConfig,
    SolverKind, Tolerances,
};
use super::reduce;
use super::step_control::{time_step, CflSettings, IterationBound, TimeStepControl};
use super::{diagnostics, forces::Turbulence};
use glam::Vec3A;
use rayon::prelude::*;
use std::time::Instant;

/// Physical and numerical settings of a run (the scene's `[simulation]`, in solver units).
#[derive(Clone, Debug)]
pub struct SimConfig {
    pub solver: SolverKind,
    pub particle_radius: f32,
    /// Kernel support h (4 r).
    pub support: f32,
    pub rest_density: f32,
    pub gravity: Vec3A,
    /// Kinematic viscosity ν of the explicit Laplacian viscosity, m²/s (0: off).
    pub viscosity: f32,
    /// XSPH smoothing coefficient c (0: off).
    pub xsph: f32,
    /// The turbulence model and its parameters.
    pub turbulence: Turbulence,
    /// λ_cfl in Δt = λ_cfl · 2r / v_max.
    pub cfl: f32,
    pub dt_min: f32,
    pub dt_max: f32,
    /// Whether the density solve's iterations bound Δt too (crate::sph::step_control).
    pub time_step: TimeStepControl,
    pub tolerances: Tolerances,
    /// Re-sort fluid particles along a z-order curve every this many steps (0: never).
    pub sort_interval: u32,
    /// The container; a fluid particle more than one diameter outside it ends the run.
    pub domain_min: Vec3A,
    pub domain_max: Vec3A,
    pub wcsph_speed_of_sound: f32,
    pub wcsph_gamma: f32,
    /// Where HYSPH's density correction takes its kernel gradients.
    pub hysph_projection: crate::sph::pressure::hysph::Projection,
    /// Relaxation zones at the tank sides (crate::sph::forces::relaxation); none by default.
    pub zones: Vec<forces::relaxation::Zone>,
    /// The guidance towards a target sea (crate::sph::forces::guide); none by default.
    pub guide: Option<forces::guide::Spec>,
}

/// Figures of one time step, as stats.csv records them.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepStats {
    pub step: u64,
    /// Time at the end of the step, s.
    pub time: f64,
    pub dt: f64,
    /// The density error (mean and largest max(ρ_i/ρ_0 − 1, 0)) of the actual densities at the start of
    /// the step: what the previous step's solve left (for step 1, the initial state). The one measure of
    /// density error every figure uses; `pressure.estimate` is the solver's own.
    pub density_error: DensityError,
    pub pressure: PressureReport,
    pub divergence: PressureReport,
    pub max_speed: f64,
    /// Neighbour pairs (fluid–fluid and fluid–boundary, each particle's list counted).
    pub neighbours: usize,
    /// Fluid–fluid neighbour pairs alone.
    pub fluid_neighbours: usize,
    /// Fluid particles whose centres had entered a solid, moved back out after the step.
    pub pushed_out: usize,
    /// The largest distance one of them was moved, m (0 if none).
    pub pushed_out_depth: f64,
    pub ms_neighbours: f64,
    pub ms_density_alpha: f64,
    pub ms_divergence: f64,
    pub ms_forces: f64,
    pub ms_pressure: f64,
    /// Energies and mean |ω| at the end of the step.
    pub energy: diagnostics::Energies,
}

/// A run that blew up: which step, when and which particle (its index in the scene).
#[derive(Debug, thiserror::Error)]
#[error("simulation stopped at step {step}, t = {time:.6} s: fluid particle {particle} {what}")]
pub struct SimError {
    pub step: u64,
    pub time: f64,
    pub particle: u32,
    pub what: String,
}

/// The static side of a run and the per-step neighbour lists: kernel, particle volume, boundary particles,
/// grids. Kept apart from the particle state so neighbour sums can read it while solvers write the fluid.
pub struct Space {
    pub kernel: CubicSpline,
    pub table: KernelTable,
    /// Fluid particle volume V = m / ρ_0.
    pub volume: f32,
    pub rest_density: f32,
    /// 1/m_0, the difference curl's lattice calibration ([`boundary::lattice_first_moment`]).
    pub curl_scale: f32,
    pub boundary: Boundary,
    grid: UniformGrid,
    boundary_grid: UniformGrid,
    fluid_lists: Csr,
    boundary_lists: Csr,
    /// Rigid bodies' share of the boundary particles, if the scene has bodies.
    bodies: Option<BodyCoupling>,
}

impl Space {
    /// The neighbour sums over the current lists, with the gradient cache if given.
    pub fn pairs<'a>(&'a self, cache: Option<&'a GradientCache>) -> Pairs<'a> {
        Pairs {
            kernel: &self.kernel,
            table: &self.table,
            volume: self.volume,
            rest_density: self.rest_density,
            fluid: &self.fluid_lists,
            boundary_lists: &self.boundary_lists,
            boundary: &self.boundary,
            boundary_x: &self.boundary.x,
            cache,
            bodies: self.bodies.as_ref(),
        }
    }

    /// Fluid–fluid and fluid–boundary lists at positions `x`.
    fn search(&mut self, x: &[Vec3A]) {
        let support = self.kernel.support();
        self.grid.build(x);
        self.grid
            .neighbours(x, support, true, &mut self.fluid_lists);
        self.boundary_grid
            .neighbours(x, support, false, &mut self.boundary_lists);
    }
}

pub struct Simulation {
    pub config: SimConfig,
    pub space: Space,
    pub fluid: Fluid,
    pub time: f64,
    pub steps: u64,
    dt_prev: f32,
    iteration_bound: IterationBound,
    solver: Box<dyn PressureSolver>,
    divergence: DivergenceSolver,
    cache: GradientCache,
    /// (Dρ_i/Dt)/ρ_0 at the start of the step, from the density pass, for the divergence-free solve.
    rate: Vec<f32>,
    /// g_i of the divergence-free solve's warm-start κ^v, from the density pass.
    warm_g: Vec<Vec3A>,
    acc: Vec<Vec3A>,
    /// The non-pressure force units of the run, in registry order (crate::sph::forces).
    forces: Vec<Unit>,
    solids: Option<Box<dyn MovingSolids>>,
    /// Index of the first body particle in `space.boundary` (the static walls come before).
    first_body_particle: usize,
    /// The solids fluid centres are kept out of after every step.
    colliders: Colliders,
}

/// The fields of [`Simulation::current_density_and_vorticity`] (slot order).
pub struct CurrentFields {
    /// ρ_i.
    pub density: Vec<f32>,
    /// ∇×v_i, the difference curl of Eq. 29 over fluid and boundary neighbours.
    pub curl: Vec<Vec3A>,
    /// The same curl over fluid neighbours only (frames.csv's `enstrophy_fluid`).
    pub fluid_curl: Vec<Vec3A>,
}

impl Simulation {
    /// A simulation of fluid particles at `x` with velocities `v` beside static boundary particles with
    /// their volumes V_b (from the lattice cells of walls, [`boundary::volumes`], or Akinci's sums on
    /// sampled meshes, [`boundary::akinci_volumes`]).
    pub fn new(config: SimConfig, x: Vec<Vec3A>, v: Vec<Vec3A>, boundary: Boundary) -> Self {
        assert_eq!(boundary.x.len(), boundary.volume.len());
        let kernel = CubicSpline::new(config.support);
        let volume = fluid_volume(&config);
        let mut boundary_grid = UniformGrid::new(config.support);
        boundary_grid.build(&boundary.x);
        boundary_grid.mark_reach();

        let solver = config.solver.build(&SolverConfig {
            tolerances: config.tolerances,
            support: config.support,
            wcsph_speed_of_sound: config.wcsph_speed_of_sound,
            wcsph_gamma: config.wcsph_gamma,
            hysph_projection: config.hysph_projection,
        });
        let n = x.len();
        Self {
            space: Space {
                table: KernelTable::new(&kernel),
                kernel,
                volume,
                curl_scale: 1.0
                    / boundary::lattice_first_moment(&kernel, 2.0 * config.particle_radius, volume),
                rest_density: config.rest_density,
                boundary,
                grid: UniformGrid::new(config.support),
                boundary_grid,
                fluid_lists: Csr::default(),
                boundary_lists: Csr::default(),
                bodies: None,
            },
            fluid: Fluid::new(x, v),
            time: 0.0,
            steps: 0,
            dt_prev: config.dt_max,
            iteration_bound: IterationBound::default(),
            solver,
            divergence: DivergenceSolver::default(),
            cache: GradientCache::default(),
            rate: Vec::new(),
            warm_g: Vec::new(),
            acc: vec![Vec3A::ZERO; n],
            forces: forces::units(&forces::ForceConfig {
                viscosity: config.viscosity,
                xsph: config.xsph,
                turbulence: config.turbulence,
                support: config.support,
                particles: n,
                zones: &config.zones,
                guide: config.guide.as_ref(),
            }),
            solids: None,
            first_body_particle: 0,
            colliders: Colliders::default(),
            config,
        }
    }

    /// Adds moving solids (rigid bodies): their boundary particles join the static ones (after them) and
    /// move with them.
    pub fn add_bodies(&mut self, solids: impl MovingSolids + 'static) {
        if solids.is_empty() {
            return;
        }
        let b = &mut self.space.boundary;
        self.first_body_particle = b.x.len();
        let mut body_of = vec![BodyCoupling::STATIC; b.x.len()];
        for k in 0..solids.len() {
            let samples = solids.samples(k);
            b.x.extend_from_slice(samples.x);
            b.volume.extend_from_slice(samples.volume);
            body_of.extend(std::iter::repeat_n(k as u32, samples.x.len()));
        }
        b.velocity = vec![Vec3A::ZERO; b.x.len()];
        self.space.bodies = Some(BodyCoupling {
            body_of,
            ..Default::default()
        });
        self.solids = Some(Box::new(solids));
        self.place_bodies();
    }

    /// Sets the solids whose insides fluid centres are kept out of ([`super::collision`]).
    pub fn set_colliders(&mut self, colliders: Colliders) {
        self.colliders = colliders;
    }

    /// Moves the fluid out of every solid at the bodies' current poses; dynamic bodies take the reaction.
    /// Returns how many particles it moved and the largest distance it moved one, m.
    fn collide(&mut self) -> (usize, f64) {
        let frames = self.solids.as_ref().map(|r| r.frames()).unwrap_or_default();
        let done = self
            .colliders
            .resolve(&frames, &mut self.fluid.x, &mut self.fluid.v);
        let mass = self.particle_mass();
        if let Some(solids) = &mut self.solids {
            solids.take_contacts(&done.contacts, mass);
        }
        (done.moved, done.deepest as f64)
    }

    /// Moves the body particles to their bodies' current poses and re-bins the boundary.
    fn place_bodies(&mut self) {
        let Some(solids) = &self.solids else { return };
        let b = &mut self.space.boundary;
        let k = self.first_body_particle;
        solids.place(&mut b.x[k..], &mut b.velocity[k..]);
        self.space.boundary_grid.build(&b.x);
        self.space.boundary_grid.mark_reach();
        if let Some(c) = &mut self.space.bodies {
            c.centre = solids.centres();
        }
    }

    /// Every rigid body's pose and velocities now (empty without bodies).
    pub fn body_poses(&self) -> Vec<BodyPose> {
        self.solids.as_ref().map(|r| r.poses()).unwrap_or_default()
    }

    /// Mass of one fluid particle, kg.
    pub fn particle_mass(&self) -> f32 {
        self.space.volume * self.config.rest_density
    }

    pub fn solver_name(&self) -> &'static str {
        self.solver.name()
    }

    /// Neighbour search at the current positions (re-sorting along the z-order curve when due).
    fn search_neighbours(&mut self) {
        if self.config.sort_interval > 0
            && self.steps.is_multiple_of(self.config.sort_interval as u64)
        {
            self.space.grid.build(&self.fluid.x);
            let perm = z_order(&self.space.grid, &self.fluid.x);
            self.fluid.permute(&perm);
            for u in &mut self.forces {
                u.force.permute(&perm);
            }
        }
        self.space.search(&self.fluid.x);
    }

    /// ρ_i at the current positions (slot order), e.g. for a frame written between steps.
    pub fn current_density(&mut self) -> Vec<f32> {
        self.place_bodies();
        self.space.search(&self.fluid.x);
        let mut density = vec![0.0; self.fluid.len()];
        self.space.pairs(None).density(&self.fluid.x, &mut density);
        density
    }

    /// ρ_i and the vorticity ∇×v (difference curl, Eq. 29) at the current positions (slot order), for a
    /// frame and its diagnostics, with the curl's fluid–fluid part.
    pub fn current_density_and_vorticity(&mut self) -> CurrentFields {
        let density = self.current_density();
        let mut curl = vec![Vec3A::ZERO; self.fluid.len()];
        let mut scratch = Vec::new();
        self.space.pairs(None).difference_curl(
            At::Fresh(&self.fluid.x),
            self.space.curl_scale,
            &density,
            &self.fluid.v,
            &mut scratch,
            &mut curl,
        );
        let fluid_curl = scratch.iter().map(|c| c.1).collect();
        CurrentFields {
            density,
            curl,
            fluid_curl,
        }
    }

    /// The micro-rotation ω_i of the run's force units (slot order), if one carries it (micropolar).
    pub fn omega(&self) -> Option<&[Vec3A]> {
        self.forces.iter().find_map(|u| u.force.angular_velocity())
    }

    /// The extra frame properties of the run's force units, with values in scene order, in registry
    /// order; a name an earlier unit gave is not repeated. `curl` is ∇×v at the frame's positions (slot
    /// order, [`Self::current_density_and_vorticity`]).
    pub fn frame_properties(&self, curl: &[Vec3A]) -> Vec<FrameProperty> {
        let frame = FrameFields { curl };
        let mut out: Vec<FrameProperty> = Vec::new();
        let mut unit = Vec::new();
        for u in &self.forces {
            u.force.frame_properties(&frame, &mut unit);
            for p in unit.drain(..) {
                if out.iter().all(|q| q.name != p.name) {
                    out.push(FrameProperty {
                        name: p.name,
                        values: self.fluid.in_scene_order(&p.values),
                    });
                }
            }
        }
        out
    }

    /// Linear, rotational and potential energy and mean |ω| now.
    pub fn energies(&self) -> diagnostics::Energies {
        diagnostics::Energies::of(
            &self.fluid,
            self.omega(),
            self.particle_mass(),
            self.config.turbulence.micropolar.microinertia,
            self.config.gravity,
        )
    }

    /// Advances by one time step of at most `max_dt` seconds (the caller's distance to the next frame):
    /// the phases below in order, each timed for stats.csv.
    pub fn step(&mut self, max_dt: f64) -> Result<StepStats, SimError> {
        let mut st = StepStats {
            step: self.steps + 1,
            ..Default::default()
        };
        let t0 = Instant::now();
        (st.neighbours, st.fluid_neighbours) = self.neighbour_phase();
        let t1 = Instant::now();
        let start = self.density_phase();
        st.density_error =
            DensityError::of_densities(&self.fluid.density, self.config.rest_density);
        let t2 = Instant::now();
        if let Some(start) = start {
            st.divergence = self.divergence_phase(start);
        }
        let t3 = Instant::now();
        let dt = self.force_phase(max_dt);
        let t4 = Instant::now();
        st.pressure = self.pressure_phase(dt)?;
        (st.pushed_out, st.pushed_out_depth) = self.collide();
        let t5 = Instant::now();

        self.dt_prev = dt;
        if self.config.time_step == TimeStepControl::CflIterations {
            self.iteration_bound.update(
                st.pressure.iterations,
                self.config.tolerances.min_iterations,
                dt,
                self.config.dt_max,
            );
        }
        st.time = self.time;
        st.dt = dt as f64;
        let v = &self.fluid.v;
        st.max_speed = reduce::max(v.len(), |i| v[i].length() as f64);
        let ms = |a: Instant, b: Instant| (b - a).as_secs_f64() * 1e3;
        st.ms_neighbours = ms(t0, t1);
        st.ms_density_alpha = ms(t1, t2);
        st.ms_divergence = ms(t2, t3);
        st.ms_forces = ms(t3, t4);
        st.ms_pressure = ms(t4, t5);
        st.energy = self.energies();
        Ok(st)
    }

    /// Bodies to their poses, fluid–fluid and fluid–boundary lists (re-sorted when due); returns the pair
    /// counts, all and fluid–fluid.
    fn neighbour_phase(&mut self) -> (usize, usize) {
        self.place_bodies();
        self.search_neighbours();
        if let Some(c) = &mut self.space.bodies {
            c.begin_step(&self.space.boundary_lists);
        }
        let fluid = self.space.fluid_lists.pairs();
        (fluid + self.space.boundary_lists.pairs(), fluid)
    }

    /// ρ_i and α_i (Eq. 6, Eq. 12) and the gradient cache in one pass. The divergence-free solve's first
    /// step comes with it: its warm start (g_i of the warm κ^v, applied right after) or, without one, its
    /// first density rate. Returns how the divergence-free solve starts, if the solver uses one.
    fn density_phase(&mut self) -> Option<DivergenceStart> {
        let fluid = &mut self.fluid;
        if !self.solver.uses_divergence_solver() {
            self.space.pairs(None).density_and_alpha(
                &fluid.x,
                &mut fluid.density,
                Some(&mut fluid.alpha),
                &mut self.cache,
            );
            return None;
        }
        if self.config.tolerances.warm_start {
            self.warm_g.resize(fluid.len(), Vec3A::ZERO);
            let kappa = self
                .divergence
                .warm_stiffness(&self.space.pairs(None), fluid);
            self.space.pairs(None).density_alpha_and_symmetric_gradient(
                &fluid.x,
                &mut fluid.density,
                &mut fluid.alpha,
                kappa,
                &mut self.warm_g,
                &mut self.cache,
            );
            Some(DivergenceStart::Warm)
        } else {
            self.rate.resize(fluid.len(), 0.0);
            self.space.pairs(None).density_alpha_and_rate(
                &fluid.x,
                &mut fluid.density,
                &mut fluid.alpha,
                &fluid.v,
                &mut self.rate,
                &mut self.cache,
            );
            Some(DivergenceStart::Rate)
        }
    }

    /// DFSPH's divergence-free solve (Bender & Koschier 2017) on the velocities, from `start`.
    fn divergence_phase(&mut self, start: DivergenceStart) -> PressureReport {
        let pairs = self.space.pairs(Some(&self.cache));
        let warmed = start == DivergenceStart::Warm;
        if warmed {
            self.divergence
                .apply_warm(&pairs, &mut self.fluid, &self.warm_g, self.dt_prev);
        }
        self.divergence.solve(
            &pairs,
            &mut self.fluid,
            (!warmed).then_some(&self.rate[..]),
            warmed,
            self.dt_prev,
            &self.config.tolerances,
        )
    }

    /// The force units' phases (crate::sph::forces::Force) around a = g + Σ units, the time step Δt, and
    /// v* = v + Δt a. Returns Δt.
    fn force_phase(&mut self, max_dt: f64) -> f32 {
        let fluid = &mut self.fluid;
        let flow = Flow {
            pairs: self.space.pairs(Some(&self.cache)),
            at: At::Cached(&fluid.x),
            x: &fluid.x,
            density: &fluid.density,
            curl_scale: self.space.curl_scale,
            time: self.time,
        };
        for u in &mut self.forces {
            u.force.filter_velocity(&flow, &mut fluid.v);
        }
        forces::gravity(self.config.gravity, &mut self.acc);
        for u in &mut self.forces {
            u.force.accelerate(&flow, &fluid.v, &mut self.acc);
        }
        let body_speed = reduce::max(self.space.boundary.velocity.len(), |b| {
            self.space.boundary.velocity[b].length() as f64
        }) as f32;
        // The solver's own bound (WCSPH's acoustic one), the pressure-iteration bound, which never goes
        // below dt_min, and the force units' bounds.
        let limit = self
            .forces
            .iter()
            .filter_map(|u| u.force.max_time_step())
            .fold(
                self.solver
                    .max_time_step()
                    .unwrap_or(f32::INFINITY)
                    .min(self.iteration_bound.dt.max(self.config.dt_min)),
                f32::min,
            );
        let c = &self.config;
        let settings = CflSettings {
            cfl: c.cfl,
            particle_radius: c.particle_radius,
            dt_min: c.dt_min,
            dt_max: c.dt_max,
        };
        let dt = time_step(
            &settings,
            limit,
            &fluid.v,
            &self.acc,
            body_speed,
            self.dt_prev,
            max_dt,
        );
        // With the Δt the acceleration now gets: the water's viscous friction on the bodies, ω's update.
        for u in &mut self.forces {
            u.force.commit(&flow, &mut fluid.v, dt);
        }
        fluid
            .v
            .par_iter_mut()
            .zip(&self.acc)
            .for_each(|(v, a)| *v += dt * *a);
        dt
    }

    /// The pressure solve over `dt` (updates x and v), the moving solids' step under the fluid's wrenches,
    /// the clock, and the blow-up check, which comes before non-penetration: a particle thrown out of the
    /// domain is a blow-up, not a contact.
    fn pressure_phase(&mut self, dt: f32) -> Result<PressureReport, SimError> {
        let report = self.solver.solve(
            &self.space.pairs(None),
            &mut self.cache,
            &mut self.fluid,
            dt,
            self.dt_prev,
        );
        if let (Some(solids), Some(c)) = (&mut self.solids, &self.space.bodies) {
            solids.step(&c.wrenches(), dt, self.time);
        }
        self.steps += 1;
        self.time += dt as f64;
        self.check()?;
        Ok(report)
    }

    /// Stops the run on a non-finite state or a particle more than one diameter outside the container.
    fn check(&self) -> Result<(), SimError> {
        let margin = Vec3A::splat(2.0 * self.config.particle_radius);
        let (lo, hi) = (
            self.config.domain_min - margin,
            self.config.domain_max + margin,
        );
        let bad = (0..self.fluid.len()).find(|&i| {
            let (x, v) = (self.fluid.x[i], self.fluid.v[i]);
            !x.is_finite() || !v.is_finite() || x.cmplt(lo).any() || x.cmpgt(hi).any()
        });
        match bad {
            None => Ok(()),
            Some(i) => {
                let (x, v) = (self.fluid.x[i], self.fluid.v[i]);
                let what = if !x.is_finite() || !v.is_finite() {
                    format!("has a non-finite state (x = {x}, v = {v})")
                } else {
                    format!("left the container (x = {x}, container {lo} .. {hi} with one diameter margin)")
                };
                Err(SimError {
                    step: self.steps,
                    time: self.time,
                    particle: self.fluid.id[i],
                    what,
                })
            }
        }
    }
}

/// How the divergence-free solve starts, as the density pass prepared it.
#[derive(Clone, Copy, PartialEq, Eq)]
enum DivergenceStart {
    /// From last step's κ^v, whose g_i the density pass summed.
    Warm,
    /// From the density rate the density pass summed.
    Rate,
}

/// The fluid particle volume V = m/ρ_0 of a run: the one that puts the rest lattice at ρ_0.
pub fn fluid_volume(config: &SimConfig) -> f32 {
    boundary::lattice_volume(
        &CubicSpline::new(config.support),
        2.0 * config.particle_radius,
    )
}
