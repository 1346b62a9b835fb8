//! Non-pressure accelerations (Algorithm 1's F^non-pre / m, Algorithm 2's F^trans / m): gravity, explicit
//! viscosity, XSPH smoothing and the two turbulence models, one file each (DESIGN.md).

pub mod micropolar;
pub mod viscosity;
pub mod vorticity_confinement;
pub mod xsph;

use glam::Vec3A;

/// a_i = g for every particle.
pub fn gravity(g: Vec3A, acc: &mut [Vec3A]) {
    acc.iter_mut().for_each(|a| *a = g);
}

/// The turbulence model a scene names (`simulation.turbulence`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TurbulenceKind {
    /// Plain SPH: no model.
    #[default]
    None,
    /// Vorticity confinement (Macklin and Müller 2013), the paper's VCSPH.
    VorticityConfinement,
    /// The micropolar model (Section 3, Bender et al. 2017/2019), the paper's MPSPH.
    Micropolar,
}

impl TurbulenceKind {
    pub fn name(self) -> &'static str {
        match self {
            TurbulenceKind::None => "none",
            TurbulenceKind::VorticityConfinement => "vorticity_confinement",
            TurbulenceKind::Micropolar => "micropolar",
        }
    }

    /// Parses a scene or command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        [Self::None, Self::VorticityConfinement, Self::Micropolar]
            .into_iter()
            .find(|k| k.name() == s)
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
