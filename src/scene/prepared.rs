//! [`Prepared`]: the particles of a scene at t = 0, and their conversion to and from the import stage's
//! files ([`crate::io::particles`], which knows nothing of scenes).

use crate::io::particles;
use crate::sph::particles::Boundary;
use glam::Vec3A;

/// The particles of a scene at t = 0, in scene order: what the import stage writes.
#[derive(Clone, Debug, PartialEq)]
pub struct Prepared {
    pub fluid_x: Vec<Vec3A>,
    pub fluid_v: Vec<Vec3A>,
    /// Static boundary particles with their volumes V_b: the container, the box obstacles, then each mesh
    /// boundary.
    pub boundary: Boundary,
}

impl Prepared {
    /// The particles as the import stage's files hold them.
    pub fn files(&self) -> particles::View<'_> {
        particles::View {
            fluid_x: &self.fluid_x,
            fluid_v: &self.fluid_v,
            boundary_x: &self.boundary.x,
            boundary_volume: &self.boundary.volume,
        }
    }
}

impl From<particles::Particles> for Prepared {
    fn from(p: particles::Particles) -> Self {
        Self {
            fluid_x: p.fluid_x,
            fluid_v: p.fluid_v,
            boundary: Boundary {
                x: p.boundary_x,
                volume: p.boundary_volume,
                velocity: Vec::new(),
            },
        }
    }
}
