//! Vorticity confinement (Macklin and Müller 2013, the paper's VCSPH): with the vorticity w_i = (∇×v)_i
//! (the difference curl of Eq. 29) and η_i = ∇|w|_i (the difference gradient over fluid neighbours), the
//! acceleration a_i = ε (N_i × w_i), N_i = η_i / |η_i|, pushes fluid around the vortex centres and so puts
//! back rotation that numerical damping took out. It adds energy; ε (m/s) sets how much.

use crate::sph::fields::{At, CurlPair, Pairs};
use glam::Vec3A;

/// |η| below this (1/(m·s)) leaves N at zero: no direction to confine towards.
const ETA_EPS: f32 = 1e-6;

/// Work arrays kept between steps.
#[derive(Default)]
pub struct Scratch {
    pub curls: Vec<CurlPair>,
    pub vorticity: Vec<Vec3A>,
    pub magnitude: Vec<f32>,
    pub eta: Vec<Vec3A>,
}

/// Adds ε (N × w) to `acc`; nothing with ε = 0.
#[allow(clippy::too_many_arguments)]
pub fn add(
    pairs: &Pairs,
    at: At,
    curl_scale: f32,
    density: &[f32],
    v: &[Vec3A],
    epsilon: f32,
    s: &mut Scratch,
    acc: &mut [Vec3A],
) {
    if epsilon == 0.0 {
        return;
    }
    let n = v.len();
    s.vorticity.resize(n, Vec3A::ZERO);
    pairs.difference_curl(at, curl_scale, density, v, &mut s.curls, &mut s.vorticity);
    s.magnitude.clear();
    s.magnitude.extend(s.vorticity.iter().map(|w| w.length()));
    s.eta.resize(n, Vec3A::ZERO);
    pairs.difference_gradient(at, &s.magnitude, &mut s.eta);
    for ((a, eta), w) in acc.iter_mut().zip(&s.eta).zip(&s.vorticity) {
        let len = eta.length();
        if len > ETA_EPS {
            *a += epsilon * (*eta / len).cross(*w);
        }
    }
}
