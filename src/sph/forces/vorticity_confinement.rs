//! Vorticity confinement (Macklin and Müller 2013, the paper's VCSPH): with the vorticity w_i = (∇×v)_i
//! (the difference curl of Eq. 29) and η_i = ∇|w|_i (the difference gradient over fluid neighbours), the
//! acceleration a_i = ε (N_i × w_i), N_i = η_i / |η_i|, pushes fluid around the vortex centres and so puts
//! back rotation that numerical damping took out. It adds energy; ε (m/s) sets how much.

use super::force::{vorticity_property, Flow, Force, FrameFields, FrameProperty};
use crate::sph::fields::CurlPair;
use glam::Vec3A;

/// |η| below this (1/(m·s)) leaves N at zero: no direction to confine towards.
const ETA_EPS: f32 = 1e-6;

/// The model with strength ε and its work arrays, kept between steps.
pub struct VorticityConfinement {
    epsilon: f32,
    curls: Vec<CurlPair>,
    vorticity: Vec<Vec3A>,
    magnitude: Vec<f32>,
    eta: Vec<Vec3A>,
}

/// The unit with strength `epsilon` (`simulation.turbulence = "vorticity_confinement"`).
pub fn build(epsilon: f32) -> Option<Box<dyn Force>> {
    Some(Box::new(VorticityConfinement {
        epsilon,
        curls: Vec::new(),
        vorticity: Vec::new(),
        magnitude: Vec::new(),
        eta: Vec::new(),
    }))
}

impl Force for VorticityConfinement {
    /// Adds ε (N × w) to `acc`; nothing with ε = 0.
    fn accelerate(&mut self, flow: &Flow, v: &[Vec3A], acc: &mut [Vec3A]) {
        if self.epsilon == 0.0 {
            return;
        }
        let n = v.len();
        self.vorticity.resize(n, Vec3A::ZERO);
        flow.pairs.difference_curl(
            flow.at,
            flow.curl_scale,
            flow.density,
            v,
            &mut self.curls,
            &mut self.vorticity,
        );
        self.magnitude.clear();
        self.magnitude
            .extend(self.vorticity.iter().map(|w| w.length()));
        self.eta.resize(n, Vec3A::ZERO);
        flow.pairs
            .difference_gradient(flow.at, &self.magnitude, &mut self.eta);
        for ((a, eta), w) in acc.iter_mut().zip(&self.eta).zip(&self.vorticity) {
            let len = eta.length();
            if len > ETA_EPS {
                *a += self.epsilon * (*eta / len).cross(*w);
            }
        }
    }

    /// `vorticity`, |∇×v|.
    fn frame_properties(&self, frame: &FrameFields, out: &mut Vec<FrameProperty>) {
        out.push(vorticity_property(frame));
    }
}
