//! Non-pressure forces (Algorithm 1's F^non-pre / m, Algorithm 2's F^trans / m) as units behind one
//! interface, [`Force`], one file each: XSPH smoothing, explicit viscosity and the two turbulence
//! models. Gravity starts every step's acceleration. The [`REGISTRY`] lists the units in the order the
//! step applies them and builds a run's units from its config (docs/architecture.md).
//!
//! The step calls each phase on every unit, in registry order, before the pressure solve:
//! 1. [`Force::filter_velocity`] on the velocity the divergence-free solve left (XSPH);
//! 2. a = g, then [`Force::accelerate`] adds each unit's acceleration;
//! 3. [`Force::max_time_step`] bounds Δt besides CFL;
//! 4. [`Force::commit`] with the step's Δt, on the velocities before v += Δt a (the viscous reaction
//!    on rigid bodies, ω += Δt Dω/Dt).
//!
//! A unit's per-particle state follows the z-order re-sort ([`Force::permute`]), goes into the unit's
//! own checkpoint section ([`Force::save`], [`Force::load`], named after its registry line) and may add
//! named properties to the frames ([`Force::frame_properties`]).

pub mod micropolar;
pub mod viscosity;
pub mod vorticity_confinement;
pub mod xsph;

use crate::sph::fields::{At, Pairs};
use crate::sph::SimConfig;
use glam::Vec3A;

/// a_i = g for every particle.
pub fn gravity(g: Vec3A, acc: &mut [Vec3A]) {
    acc.iter_mut().for_each(|a| *a = g);
}

/// What a unit reads of the step: the neighbour sums and the fields at the start-of-step positions.
#[derive(Clone, Copy)]
pub struct Flow<'a> {
    pub pairs: Pairs<'a>,
    /// The start-of-step positions, with the gradient cache where `pairs` has one.
    pub at: At<'a>,
    pub x: &'a [Vec3A],
    /// ρ_i at the start of the step.
    pub density: &'a [f32],
    /// 1/m_0, the difference curl's lattice calibration (crate::sph::boundary::lattice_first_moment).
    pub curl_scale: f32,
    /// Time at the start of the step, s.
    pub time: f64,
}

/// What a frame offers the units for their properties (slot order).
pub struct FrameFields<'a> {
    /// The vorticity ∇×v_i (difference curl, Eq. 29) at the frame's positions.
    pub curl: &'a [Vec3A],
}

/// A named per-particle float property of a frame.
pub struct FrameProperty {
    pub name: &'static str,
    pub values: Vec<f32>,
}

/// The `vorticity` frame property, |∇×v|_i, which both turbulence models write.
pub fn vorticity_property(frame: &FrameFields) -> FrameProperty {
    FrameProperty {
        name: "vorticity",
        values: frame.curl.iter().map(|c| c.length()).collect(),
    }
}

/// One non-pressure force model. Every phase has a default that does nothing, so a unit implements only
/// what it takes part in (module doc for the order).
pub trait Force: Send {
    /// Filters the velocities `v` in place (XSPH smoothing).
    fn filter_velocity(&mut self, _flow: &Flow, _v: &mut [Vec3A]) {}

    /// Adds the unit's acceleration at velocities `v` to `acc`.
    fn accelerate(&mut self, _flow: &Flow, _v: &[Vec3A], _acc: &mut [Vec3A]) {}

    /// An upper bound on Δt besides CFL (the conservative micropolar form's explicit friction).
    fn max_time_step(&self) -> Option<f32> {
        None
    }

    /// Commits the step of length `dt`. `v` are the velocities before v += Δt a, which a unit may also
    /// change (a relaxation zone blending them towards a target).
    fn commit(&mut self, _flow: &Flow, _v: &mut [Vec3A], _dt: f32) {}

    /// Reorders the per-particle state by `perm` (`perm[new] = old`), as the fluid's re-sort does.
    fn permute(&mut self, _perm: &[u32]) {}

    /// The micro-rotation ω_i the unit carries (slot order), for the energies and angular momentum.
    fn angular_velocity(&self) -> Option<&[Vec3A]> {
        None
    }

    /// Appends the unit's frame properties, in slot order, in the order they are written.
    fn frame_properties(&self, _frame: &FrameFields, _out: &mut Vec<FrameProperty>) {}

    /// The unit's checkpoint section (`None`: no state to keep).
    fn save(&self) -> Option<Vec<u8>> {
        None
    }

    /// Continues from the section [`Self::save`] wrote; an error says what does not fit.
    fn load(&mut self, _bytes: &[u8]) -> Result<(), String> {
        Ok(())
    }
}

/// A unit's constructor from the run's config and its number of fluid particles: the unit, or `None`
/// where the run leaves it off (a zero coefficient).
pub type Build = fn(&SimConfig, usize) -> Option<Box<dyn Force>>;

/// One line of the [`REGISTRY`].
pub struct Registration {
    pub name: &'static str,
    /// The `simulation.turbulence` value that selects the unit; `None` for a unit every run asks for.
    pub turbulence: Option<TurbulenceKind>,
    pub build: Build,
}

/// A run's unit with its registry name (which names its checkpoint section).
pub struct Unit {
    pub name: &'static str,
    pub force: Box<dyn Force>,
}

/// Plain SPH's constructor: no unit.
fn off(_: &SimConfig, _: usize) -> Option<Box<dyn Force>> {
    None
}

/// The units of a run of `config` with `particles` fluid particles, in registry order.
pub fn units(config: &SimConfig, particles: usize) -> Vec<Unit> {
    REGISTRY
        .iter()
        .filter(|r| r.turbulence.is_none_or(|k| k == config.turbulence.kind))
        .filter_map(|r| {
            (r.build)(config, particles).map(|force| Unit {
                name: r.name,
                force,
            })
        })
        .collect()
}

/// Defines [`TurbulenceKind`] (the scene's names) and [`REGISTRY`] from one table: the units every run
/// asks for, then the turbulence models, each `Variant => "name" => constructor`.
macro_rules! registry {
    (
        always: [$($always:literal => $always_build:expr),* $(,)?],
        turbulence: [$($(#[$meta:meta])* $kind:ident => $name:literal => $build:expr),* $(,)?] $(,)?
    ) => {
        /// The turbulence model a scene names (`simulation.turbulence`).
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
        pub enum TurbulenceKind {
            $($(#[$meta])* #[serde(rename = $name)] $kind,)*
        }

        impl TurbulenceKind {
            pub fn name(self) -> &'static str {
                match self {
                    $(TurbulenceKind::$kind => $name,)*
                }
            }
        }

        /// Every non-pressure force unit, in the order the step applies them (module doc). Adding a model
        /// is its file and one line here.
        pub const REGISTRY: &[Registration] = &[
            $(Registration { name: $always, turbulence: None, build: $always_build },)*
            $(Registration { name: $name, turbulence: Some(TurbulenceKind::$kind), build: $build },)*
        ];
    };
}

registry! {
    always: [
        "xsph" => xsph::build,
        "viscosity" => viscosity::build,
    ],
    turbulence: [
        /// Plain SPH: no model.
        #[default]
        None => "none" => off,
        /// Vorticity confinement (Macklin and Müller 2013), the paper's VCSPH.
        VorticityConfinement => "vorticity_confinement" => vorticity_confinement::build,
        /// The micropolar model (Section 3, Bender et al. 2017/2019), the paper's MPSPH.
        Micropolar => "micropolar" => micropolar::build,
    ],
}

impl TurbulenceKind {
    /// Parses a scene or command-line name (the registry's turbulence names).
    pub fn parse(s: &str) -> Option<Self> {
        REGISTRY
            .iter()
            .find(|r| r.name == s)
            .and_then(|r| r.turbulence)
    }
}

/// The turbulence settings of a run, in solver units.
#[derive(Clone, Copy, Debug)]
pub struct Turbulence {
    pub kind: TurbulenceKind,
    pub micropolar: micropolar::Parameters,
    /// ε of vorticity confinement.
    pub confinement: f32,
}

impl Default for Turbulence {
    fn default() -> Self {
        Self {
            kind: TurbulenceKind::None,
            micropolar: micropolar::Parameters::default(),
            confinement: 0.5,
        }
    }
}

/// Per-particle vectors as a checkpoint section: three little-endian f32 a vector.
pub fn vectors_to_bytes(v: &[Vec3A]) -> Vec<u8> {
    v.iter()
        .flat_map(|p| p.to_array())
        .flat_map(f32::to_le_bytes)
        .collect()
}

/// Reads [`vectors_to_bytes`]' section of `n` vectors.
pub fn vectors_from_bytes(bytes: &[u8], n: usize) -> Result<Vec<Vec3A>, String> {
    if bytes.len() != 12 * n {
        return Err(format!(
            "{} bytes, expected {} for {n} particles",
            bytes.len(),
            12 * n
        ));
    }
    let f = |c: &[u8]| f32::from_le_bytes(c.try_into().expect("four bytes"));
    Ok(bytes
        .chunks_exact(12)
        .map(|c| Vec3A::new(f(&c[..4]), f(&c[4..8]), f(&c[8..])))
        .collect())
}
