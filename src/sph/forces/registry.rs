//! The registry of force units: one table of name → constructor, in the order the step applies the
//! units, which also defines the scene's turbulence names ([`TurbulenceKind`]) (docs/architecture.md).

use super::force::Force;
use super::{guide, micropolar, relaxation, viscosity, vorticity_confinement, xsph};

/// What the units' constructors read of the run: the non-pressure part of crate::sph::SimConfig and
/// the number of fluid particles.
#[derive(Clone, Copy, Debug)]
pub struct ForceConfig<'a> {
    /// Kinematic viscosity ν, m²/s.
    pub viscosity: f32,
    /// XSPH coefficient c.
    pub xsph: f32,
    pub turbulence: Turbulence,
    /// Kernel support h.
    pub support: f32,
    pub particles: usize,
    /// The relaxation zones (crate::sph::forces::relaxation).
    pub zones: &'a [relaxation::Zone],
    /// The guidance (crate::sph::forces::guide), if any.
    pub guide: Option<&'a guide::Spec>,
}

/// A unit's constructor from the run's config: the unit, or `None` where the run leaves it off (a zero
/// coefficient).
pub type Build = fn(&ForceConfig) -> Option<Box<dyn Force>>;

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

/// The units of a run of `config`, in registry order.
pub fn units(config: &ForceConfig) -> Vec<Unit> {
    REGISTRY
        .iter()
        .filter(|r| r.turbulence.is_none_or(|k| k == config.turbulence.kind))
        .filter_map(|r| {
            (r.build)(config).map(|force| Unit {
                name: r.name,
                force,
            })
        })
        .collect()
}

/// Defines [`TurbulenceKind`] (the scene's names) and [`REGISTRY`] from one table: the units every run
/// asks for, then the turbulence models, each `Variant => "name" => constructor`, then the units every run
/// asks for that act on the velocities the others leave (`last`).
macro_rules! registry {
    (
        always: [$($always:literal => $always_build:expr),* $(,)?],
        turbulence: [$($(#[$meta:meta])* $kind:ident => $name:literal => $build:expr),* $(,)?],
        last: [$($last:literal => $last_build:expr),* $(,)?] $(,)?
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
            $(Registration { name: $last, turbulence: None, build: $last_build },)*
        ];
    };
}

registry! {
    always: [
        "xsph" => |c| xsph::build(c.xsph),
        "viscosity" => |c| viscosity::build(c.viscosity),
    ],
    turbulence: [
        /// Plain SPH: no model.
        #[default]
        None => "none" => |_| None,
        /// Vorticity confinement (Macklin and Müller 2013), the paper's VCSPH.
        VorticityConfinement => "vorticity_confinement"
            => |c| vorticity_confinement::build(c.turbulence.confinement),
        /// The micropolar model (Section 3, Bender et al. 2017/2019), the paper's MPSPH.
        Micropolar => "micropolar"
            => |c| micropolar::build(&c.turbulence.micropolar, c.viscosity, c.support, c.particles),
    ],
    last: [
        // After the turbulence models: the blends towards the targets have the last word on the
        // velocities, the bands' after the guidance's.
        "guide" => |c| guide::build(c.guide, c.particles),
        "relaxation_zone" => |c| relaxation::build(c.zones),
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
