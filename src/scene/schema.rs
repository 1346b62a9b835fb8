//! The scene file's schema (TOML via serde). Every field has a default except the container; unknown keys
//! are rejected. docs/scene-format.md documents each field.

use crate::sph::pressure::SolverKind;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name of the cache folder `OUT/<name>/`; default: the scene file's stem.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    #[serde(default)]
    pub simulation: SimulationSettings,
    /// The import stage's settle: the particles relaxed to rest before t = 0 ([`SettleSettings`]).
    #[serde(default)]
    pub settle: SettleSettings,
    /// The closed tank: boundary particles on all six faces.
    pub container: BoxSpec,
    /// Water blocks, filled with particles on a lattice of spacing 2r.
    #[serde(default)]
    pub fluid: Vec<FluidBlock>,
    /// Static boxes inside the container (baffles, obstacles), sampled with boundary particles.
    #[serde(default)]
    pub obstacle: Vec<BoxSpec>,
    /// Rigid bodies, dynamic (two-way coupled with the water) or kinematic (scripted).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rigid_bodies: Vec<RigidBodySpec>,
    /// Static boundaries from triangle meshes (OBJ), Poisson-disk sampled on their surface.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boundaries: Vec<MeshBoundary>,
    /// Static hemispheres standing on their flat side (dome up), sampled with boundary particles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hemisphere: Vec<HemisphereSpec>,
    /// Sloping sea beds: planes rising from the floor, sampled with boundary particles like the floor.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub beach: Vec<BeachSpec>,
    /// Wave-making paddles (pistons or flaps): kinematic bodies driven by wave-maker theory.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub wave_maker: Vec<WaveMakerSpec>,
    /// Bands at tank sides where the water is blended towards a target wave (or still water).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub relaxation_zone: Vec<RelaxationZoneSpec>,
    /// The near field guided towards a target sea everywhere but near the solids; none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub guide: Option<GuideSpec>,
    /// The spectral far-field ocean (the `ocean` stage) around the tank; none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ocean: Option<OceanSettings>,
    /// Spray, foam and bubbles (the `whitewater` stage); the stage runs for scenes that have the section.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub whitewater: Option<crate::whitewater::Settings>,
    /// Surface reconstruction (the `surface` stage).
    #[serde(default)]
    pub surface: crate::surface::Parameters,
    /// VDB export (the `vdb` stage).
    #[serde(default)]
    pub export: ExportSettings,
    /// Preview pictures (the `preview` stage).
    #[serde(default)]
    pub preview: PreviewSettings,
    /// The camera of the preview pictures and the Blender scene; default: framing the container from the
    /// front, above (filled in when the scene is loaded, so the resolved scene shows it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<crate::preview::Camera>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationSettings {
    /// Pressure solver: "hysph", "dfsph" or "wcsph".
    pub solver: SolverKind,
    /// Particle radius r, m; spacing 2r.
    pub particle_radius: f64,
    /// Kernel support h in multiples of r.
    pub support_factor: f64,
    /// Spacing of the boundary samples of walls, floors, box obstacles, beaches, hemispheres and box bodies,
    /// as a fraction of the fluid spacing 2r: 1 (default) puts them on the fluid lattice; 0.5 samples them
    /// finer than, and off, the fluid's lattice, so its first layer cannot lock into the hollows between
    /// wall particles (docs/solvers.md, "Boundaries").
    pub wall_spacing: f64,
    /// ρ_0, kg/m³.
    pub rest_density: f64,
    /// m/s².
    pub gravity: [f64; 3],
    /// Kinematic viscosity ν (explicit Laplacian form), m²/s; 0 = inviscid sea water, as in the paper.
    pub viscosity: f64,
    /// XSPH velocity smoothing coefficient c (dimensionless; 0 = off).
    pub xsph: f64,
    /// Turbulence model: "none", "vorticity_confinement" or "micropolar".
    pub turbulence: crate::sph::forces::TurbulenceKind,
    /// Micropolar discretisation: "adjoint" (default; energy-neutral exchange), "paper" (Eq. 29 for both
    /// curls, as written; gains energy), "smoothed" (the paper's terms with SPlisHSPlasH's smoothing of ω)
    /// or "conservative" (momentum-conserving pair form, a viscosity).
    pub micropolar_form: crate::sph::forces::micropolar::Form,
    /// Micropolar ν_t, kinematic transfer coefficient (Eqs. 25–28).
    pub transfer_coefficient: f64,
    /// Micropolar Θ, isotropic microinertia.
    pub microinertia: f64,
    /// Micropolar ζ, kinematic rotational viscosity.
    pub rotational_viscosity: f64,
    /// The smoothed micropolar form's τ_ω, s: the time in which its XSPH smoothing relaxes ω to its
    /// neighbours'.
    pub omega_smoothing_time: f64,
    /// Vorticity confinement ε, m/s.
    pub confinement: f64,
    /// Simulated seconds.
    pub end_time: f64,
    /// Frames per second of the output.
    pub fps: f64,
    /// Write a full-state checkpoint every this many frames, for resuming a killed run (0: never).
    pub checkpoint_every: u32,
    /// λ_cfl in Δt = λ_cfl · 2r / v_max (0.2 = SPlisHSPlasH's 0.4 · 0.5).
    pub cfl: f64,
    pub dt_min: f64,
    pub dt_max: f64,
    /// "cfl_iterations": the CFL step, also bounded while the density solve takes many iterations (deep
    /// still water; crate::sph::step_control); "cfl": the CFL step alone, as SPlisHSPlasH's default.
    pub time_step: crate::sph::step_control::TimeStepControl,
    /// η_ρ: average density error tolerance, percent.
    pub density_tolerance_pct: f64,
    /// η_div: divergence error tolerance, percent.
    pub divergence_tolerance_pct: f64,
    pub min_iterations: u32,
    pub max_iterations: u32,
    pub divergence_min_iterations: u32,
    pub divergence_max_iterations: u32,
    pub warm_start: bool,
    /// Steps between z-order re-sorts of the fluid particles (0: never), for cache locality of the
    /// neighbour sums. Default 4 (at 59K every 2 steps cost 1.4 ms a step more; every 4 and every 16
    /// cost the same).
    pub sort_interval: u32,
    /// HYSPH only: where the density correction takes its kernel gradients: "start" (default: at the step's
    /// start, as SHAKE; it damps waves far less) or "paper" (at the predicted positions, as the paper and
    /// position-based fluids; docs/solvers.md, "HYSPH's projection").
    pub hysph_projection: crate::sph::pressure::hysph::Projection,
    /// WCSPH only: numerical speed of sound c, m/s.
    pub speed_of_sound: f64,
    /// WCSPH only: Tait exponent γ.
    pub tait_gamma: f64,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            solver: SolverKind::Hysph,
            particle_radius: 0.025,
            support_factor: 4.0,
            wall_spacing: 1.0,
            rest_density: 1000.0,
            gravity: [0.0, -9.81, 0.0],
            viscosity: 0.0,
            xsph: 0.0,
            turbulence: crate::sph::forces::TurbulenceKind::None,
            micropolar_form: crate::sph::forces::micropolar::Form::Adjoint,
            transfer_coefficient: 0.5,
            microinertia: 2.0,
            rotational_viscosity: 0.0,
            omega_smoothing_time: 0.002,
            confinement: 0.5,
            end_time: 2.0,
            fps: 30.0,
            checkpoint_every: 10,
            cfl: 0.2,
            dt_min: 1e-5,
            dt_max: 5e-3,
            time_step: crate::sph::step_control::TimeStepControl::CflIterations,
            density_tolerance_pct: 0.01,
            divergence_tolerance_pct: 0.1,
            min_iterations: 2,
            max_iterations: 100,
            divergence_min_iterations: 1,
            divergence_max_iterations: 100,
            warm_start: true,
            sort_interval: 4,
            hysph_projection: crate::sph::pressure::hysph::Projection::Start,
            speed_of_sound: 40.0,
            tait_gamma: 7.0,
        }
    }
}

/// `[settle]`: the import stage lets the lattice start come to rest under gravity before t = 0, with the
/// scene's own solver and kinetic damping (docs/validation.md, "The settled start").
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SettleSettings {
    /// Settle the particles in the import stage (default true).
    pub enabled: bool,
    /// Done when the water's centre of mass sinks slower than this over the last 0.1 s, m/s.
    pub tolerance: f64,
    /// Simulated seconds the settle may take before it stops with an error.
    pub time_limit: f64,
}

impl Default for SettleSettings {
    fn default() -> Self {
        Self {
            enabled: true,
            tolerance: 1e-4,
            time_limit: 5.0,
        }
    }
}

/// An axis-aligned box from `min` to `max`, m.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// A solid hemisphere of `radius` (m) whose flat base is centred at `center` and whose dome points up (+y).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HemisphereSpec {
    pub center: [f64; 3],
    pub radius: f64,
}

/// A water block: the box from `min` to `max`, or the inside of a closed mesh (`mesh` with its placement).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FluidBlock {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<[f64; 3]>,
    /// A closed OBJ mesh whose inside is filled, instead of min and max; relative to the scene file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translate: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scale: Option<Scale>,
    /// Initial velocity, m/s.
    #[serde(default)]
    pub velocity: [f64; 3],
}

/// A `[[rigid_bodies]]` entry: a box or a closed mesh that floats, sinks or is scripted.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RigidBodySpec {
    /// Name in `bodies_NNNN.json` and the exports; default `body<index>`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The body's box at t = 0 before `rotate`, m; or `mesh`.
    #[serde(rename = "box", default, skip_serializing_if = "Option::is_none")]
    pub cuboid: Option<BoxSpec>,
    /// A closed OBJ mesh instead of a box (relative to the scene file's folder), placed by `translate`,
    /// `rotate` and `scale` as `[[boundaries]]` meshes are; its frame's origin is the body frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<String>,
    #[serde(default)]
    pub translate: [f64; 3],
    #[serde(default)]
    pub scale: Scale,
    /// Rotation at t = 0, degrees about x, then y, then z (about the box centre, or the mesh's origin).
    #[serde(default)]
    pub rotate: [f64; 3],
    /// Dynamic bodies: density, kg/m³, or `mass`, kg (one of the two).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Dynamic bodies: the centre of mass in the body frame (m), e.g. lowered by ballast; default: that of
    /// the uniform body. The inertia stays the uniform body's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre_of_mass: Option<[f64; 3]>,
    /// A kinematic body moves with `velocity` and `angular_velocity` from `start` to `end` and rests
    /// otherwise, pushing the water and taking no force back; a dynamic one starts with them.
    #[serde(default)]
    pub kinematic: bool,
    /// m/s.
    #[serde(default)]
    pub velocity: [f64; 3],
    /// rad/s, about the centre of mass.
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// Kinematic bodies: when the scripted motion starts and ends, s.
    #[serde(default)]
    pub start: f64,
    #[serde(default = "forever")]
    pub end: f64,
    /// Coulomb friction of contacts with other bodies, the container and obstacles.
    #[serde(default = "default_friction")]
    pub friction: f64,
}

fn forever() -> f64 {
    1e9
}

fn default_friction() -> f64 {
    0.5
}

impl FluidBlock {
    /// The block's box, if it is one.
    pub fn as_box(&self) -> Option<BoxSpec> {
        Some(BoxSpec {
            min: self.min?,
            max: self.max?,
        })
    }

    /// The block's mesh and placement, if it is a mesh.
    pub fn as_mesh(&self) -> Option<MeshBoundary> {
        Some(MeshBoundary {
            mesh: self.mesh.clone()?,
            translate: self.translate.unwrap_or_default(),
            rotate: self.rotate.unwrap_or_default(),
            scale: self.scale.unwrap_or_default(),
        })
    }
}

/// A `[[boundaries]]` entry: a triangle mesh placed in the scene, x ↦ R(scale ⊙ x) + translate.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshBoundary {
    /// OBJ file, relative to the scene file's folder (or absolute).
    pub mesh: String,
    /// m.
    #[serde(default)]
    pub translate: [f64; 3],
    /// Degrees about the fixed x, then y, then z axis.
    #[serde(default)]
    pub rotate: [f64; 3],
    #[serde(default)]
    pub scale: Scale,
}

/// A mesh's scale: one factor, or one per axis.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged, expecting = "a number or three numbers [x, y, z]")]
pub enum Scale {
    Uniform(f64),
    Axes([f64; 3]),
}

impl Default for Scale {
    fn default() -> Self {
        Scale::Uniform(1.0)
    }
}

impl Scale {
    pub fn axes(&self) -> [f64; 3] {
        match *self {
            Scale::Uniform(s) => [s; 3],
            Scale::Axes(a) => a,
        }
    }
}

/// The `[export]` section, which configures the `vdb` stage: per-frame OpenVDB volumes
/// (`vdb/fluid_NNNN.vdb`).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ExportSettings {
    /// Voxel edge, × particle radius.
    pub voxel_size: f64,
    /// Narrow band of the `surface` level set, voxels on each side.
    pub half_width: f64,
    /// Fog voxels whose water fraction φ is below this are left out.
    pub min_density: f64,
    /// "blosc" (every grid), "zip" (OpenVDB zips only the vector grid) or "none".
    pub compression: VdbCompression,
}

impl Default for ExportSettings {
    fn default() -> Self {
        Self {
            voxel_size: 1.0,
            half_width: 3.0,
            min_density: 0.01,
            compression: VdbCompression::Blosc,
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum VdbCompression {
    Blosc,
    Zip,
    None,
}

/// The `[preview]` section: particle pictures coloured by speed, a contact sheet and plots of stats.csv.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PreviewSettings {
    /// Picture size in pixels.
    pub width: u32,
    pub height: u32,
    /// Speed at the top of the colour bar, m/s; 0 = the free-fall speed from the container's top,
    /// √(2 |g| height), the same for every frame so colours compare.
    pub speed_max: f64,
    /// "ocean" (blue to white) or "viridis".
    pub colormap: crate::preview::Colormap,
    /// What colours the particles: "speed" (default) or a float property of the frames ("density",
    /// "guide_weight" with a `[guide]`, "vorticity" with a turbulence model, "omega_x" … with micropolar).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub color_by: Option<String>,
    /// The values at the colour bar's ends for a `color_by` property; default [0, 1] for "guide_weight",
    /// required for the others.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
}

impl Default for PreviewSettings {
    fn default() -> Self {
        Self {
            width: 960,
            height: 540,
            speed_max: 0.0,
            colormap: crate::preview::Colormap::Ocean,
            color_by: None,
            range: None,
        }
    }
}

impl PreviewSettings {
    /// The property `color_by` names, or `None` for speed.
    pub fn property(&self) -> Option<&str> {
        self.color_by.as_deref().filter(|&p| p != "speed")
    }
}

/// A tank side, named by the outward axis direction: the wall a relaxation zone leans on, the way a
/// paddle's waves travel, the way a beach rises.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
pub enum Side {
    #[serde(rename = "-x")]
    MinusX,
    #[serde(rename = "+x")]
    PlusX,
    #[serde(rename = "-z")]
    MinusZ,
    #[serde(rename = "+z")]
    PlusZ,
}

impl Side {
    /// The horizontal axis (0 = x, 2 = z) and the sign (±1) of the side's outward direction.
    pub fn axis_sign(self) -> (usize, f64) {
        match self {
            Side::MinusX => (0, -1.0),
            Side::PlusX => (0, 1.0),
            Side::MinusZ => (2, -1.0),
            Side::PlusZ => (2, 1.0),
        }
    }
}

/// The water a wave maker makes or a relaxation zone blends towards: linear (Airy) waves over the still
/// level. `type` selects the variant.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum WaveSpec {
    /// Still water at the level: a numerical beach (absorbs whatever comes in).
    Still,
    /// One regular wave of height H (m, crest to trough) and period T (s).
    Regular {
        height: f64,
        period: f64,
        /// Phase at t = start, degrees.
        #[serde(default)]
        phase: f64,
    },
    /// A long-crested irregular sea from a JONSWAP spectrum: Hs (m), Tp (s), γ, as `components` waves
    /// with random phases from `seed`.
    Jonswap {
        hs: f64,
        tp: f64,
        #[serde(default = "default_gamma")]
        gamma: f64,
        #[serde(default)]
        seed: u64,
        #[serde(default = "default_components")]
        components: u32,
    },
    /// The `[ocean]` section's spectral sea, evaluated at each particle.
    Ocean,
}

fn default_gamma() -> f64 {
    3.3
}

fn default_components() -> u32 {
    200
}

/// Paddle type of a wave maker.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PaddleKind {
    /// Translates along its axis: uniform stroke over the depth (shallow and intermediate water).
    Piston,
    /// Rotates about a hinge at the floor: stroke growing linearly with height (deep water).
    Flap,
}

/// A `[[wave_maker]]`: a paddle box moved by first-order wave-maker theory (Biesel) so that it makes
/// `wave` travelling towards `direction`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WaveMakerSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub kind: PaddleKind,
    /// The paddle at rest, m.
    #[serde(rename = "box")]
    pub cuboid: BoxSpec,
    /// The way the made waves travel.
    pub direction: Side,
    /// The still water level y, m; the depth is level − container floor.
    pub level: f64,
    /// The wave to make ("regular" or "jonswap").
    pub wave: WaveSpec,
    /// When the paddle starts, s (the water settles before).
    #[serde(default)]
    pub start: f64,
    /// Ramp-up time over which the stroke grows from 0 (a half cosine), s.
    #[serde(default = "default_ramp")]
    pub ramp: f64,
    /// Add Madsen's (1971) second-order correction for regular waves (suppresses the free second harmonic).
    #[serde(default)]
    pub second_order: bool,
}

fn default_ramp() -> f64 {
    2.0
}

/// A `[[relaxation_zone]]`: the band `box` at the tank side `wall`, where velocities are blended towards
/// `target`, the weight rising from 0 at the inner edge to 1 at the wall (Jacobsen et al. 2012).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RelaxationZoneSpec {
    #[serde(rename = "box")]
    pub cuboid: BoxSpec,
    pub wall: Side,
    /// The still water level y, m (the ocean's level for an "ocean" target).
    pub level: f64,
    /// What the zone blends towards: "still" (a numerical beach), "regular", "jonswap" or "ocean".
    pub target: WaveSpec,
    /// The direction regular and JONSWAP targets travel towards, degrees in the x–z plane from +x
    /// towards +z; default: away from the wall.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub direction: Option<f64>,
    /// Ramp-up time of the target's waves from still water, s.
    #[serde(default = "default_ramp")]
    pub ramp: f64,
    /// When the target's waves start, s.
    #[serde(default)]
    pub start: f64,
}

/// The `[guide]` section: every fluid particle's velocity relaxes towards `target` at the rate w/τ, the
/// weight w rising from 0 within `free_distance` of the `solids` to 1 over `blend_distance`
/// (crate::sph::forces::guide; docs/waves.md, "Guidance").
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GuideSpec {
    /// What the water is guided towards: "ocean" (the `[ocean]`'s strongest waves), "regular",
    /// "jonswap" or "still", as a relaxation zone's target. Required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<WaveSpec>,
    /// τ, s: the relaxation time (not per step).
    #[serde(default = "default_guide_tau")]
    pub tau: f64,
    /// Within this distance of a guided solid the water is free (w = 0), m.
    #[serde(default)]
    pub free_distance: f64,
    /// The distance over which w rises from 0 to 1, m; default 10 r.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blend_distance: Option<f64>,
    /// Leave the top layer of this depth below the free surface free, m; default: guided up to the
    /// surface.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub free_depth: Option<f64>,
    /// The solids the water is free near: section names ("obstacle", "hemisphere", "boundaries",
    /// "beach", "rigid_bodies", "wave_maker") for all of a section, one item ("hemisphere[0]") or a
    /// body's name; default all of them. The container's walls and floor are never solids here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solids: Option<Vec<String>>,
    /// The still water level y, m; default the `[ocean]`'s level (required for other targets).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level: Option<f64>,
    /// The direction regular and JONSWAP targets travel towards, degrees in the x–z plane from +x
    /// towards +z.
    #[serde(default)]
    pub direction: f64,
    /// Ramp-up time of the target's waves from still water, s.
    #[serde(default = "default_ramp")]
    pub ramp: f64,
    /// When the target's waves start, s.
    #[serde(default)]
    pub start: f64,
}

fn default_guide_tau() -> f64 {
    0.25
}

/// A `[[beach]]`: a plane rising at `slope` (rise over run) from the floor at `toe` (the coordinate along
/// the rising axis) towards `rising`, across the whole tank, up to `top` (y, m; default the container's
/// top). Sampled with boundary particle layers, like the floor.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BeachSpec {
    pub toe: f64,
    pub slope: f64,
    pub rising: Side,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top: Option<f64>,
}

/// What the `ocean` stage writes.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum OceanOutput {
    #[default]
    Exr,
    Ply,
    Both,
}

impl OceanOutput {
    /// Whether the stage writes the displacement maps.
    pub fn exr(self) -> bool {
        self != OceanOutput::Ply
    }

    /// Whether the stage writes the far-field mesh.
    pub fn ply(self) -> bool {
        self != OceanOutput::Exr
    }
}

/// The spectrum of the `[ocean]`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumKind {
    Jonswap,
    PiersonMoskowitz,
    Phillips,
}

/// The `[ocean]` section: the spectrum as a sum of Tessendorf tiles (cascades), written by the `ocean`
/// stage as displacement maps per cascade and frame, or as a mesh over `extent` around the tank with a
/// hole over it.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OceanSettings {
    pub spectrum: SpectrumKind,
    /// JONSWAP and Pierson–Moskowitz: significant wave height Hs (m), peak period Tp (s).
    pub hs: f64,
    pub tp: f64,
    /// JONSWAP: peak enhancement γ.
    pub gamma: f64,
    /// Phillips: wind speed U (m/s) and Tessendorf's amplitude A.
    pub wind_speed: f64,
    pub amplitude: f64,
    /// The direction the waves travel towards, degrees in the x–z plane from +x towards +z.
    pub direction: f64,
    /// The spreading exponent s of D(θ) ∝ cos^2s(θ − θ0) (0: the half plane around θ0).
    pub spreading: f64,
    /// The still water level y, m.
    pub level: f64,
    /// Water depth d, m (0: infinite).
    pub depth: f64,
    /// The largest cascade's side L_0, m (0: 40 peak wavelengths at the depth).
    pub tile_size: f64,
    /// Grid points per side N of every cascade (a power of two, 16–4096).
    pub resolution: u32,
    /// How many tiles of incommensurate sides sum to the sea, each holding an equal share of its
    /// variance (1: one tile, which repeats with its side).
    pub cascades: u32,
    /// What the `ocean` stage writes per frame: "exr" (each cascade's displacement as an OpenEXR map, for
    /// render-time displacement), "ply" (a mesh over `extent`) or "both".
    pub output: OceanOutput,
    /// λ on the horizontal displacement (0: none).
    pub choppiness: f64,
    pub seed: u64,
    /// The side of the square the far-field mesh covers, centred on the tank, m (0: one tile).
    pub extent: f64,
    /// Jacobian below which a vertex is foam.
    pub foam_threshold: f64,
    /// How many of the tile's strongest waves drive "ocean" relaxation targets.
    pub components: u32,
}

impl Default for OceanSettings {
    fn default() -> Self {
        Self {
            spectrum: SpectrumKind::Jonswap,
            hs: 0.1,
            tp: 1.2,
            gamma: 3.3,
            wind_speed: 5.0,
            amplitude: 1e-3,
            direction: 0.0,
            spreading: 10.0,
            level: 0.0,
            depth: 0.0,
            tile_size: 0.0,
            resolution: 128,
            cascades: 8,
            output: OceanOutput::Exr,
            choppiness: 1.0,
            seed: 0,
            extent: 0.0,
            foam_threshold: 0.3,
            components: 256,
        }
    }
}
