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
    /// curls, as written; gains energy) or "conservative" (momentum-conserving pair form, a viscosity).
    pub micropolar_form: crate::sph::forces::micropolar::Form,
    /// Micropolar ν_t, kinematic transfer coefficient (Eqs. 25–28).
    pub transfer_coefficient: f64,
    /// Micropolar Θ, isotropic microinertia.
    pub microinertia: f64,
    /// Micropolar ζ, kinematic rotational viscosity.
    pub rotational_viscosity: f64,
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
            rest_density: 1000.0,
            gravity: [0.0, -9.81, 0.0],
            viscosity: 0.0,
            xsph: 0.0,
            turbulence: crate::sph::forces::TurbulenceKind::None,
            micropolar_form: crate::sph::forces::micropolar::Form::Adjoint,
            transfer_coefficient: 0.5,
            microinertia: 2.0,
            rotational_viscosity: 0.0,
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
            speed_of_sound: 40.0,
            tait_gamma: 7.0,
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
}

impl Default for PreviewSettings {
    fn default() -> Self {
        Self {
            width: 960,
            height: 540,
            speed_max: 0.0,
            colormap: crate::preview::Colormap::Ocean,
        }
    }
}
