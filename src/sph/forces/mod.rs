//! Non-pressure accelerations (Algorithm 1's F^non-pre / m): gravity and explicit viscosity so far;
//! vorticity confinement and the micropolar model each get their own file here (DESIGN.md).

pub mod viscosity;

use glam::Vec3A;

/// a_i = g for every particle.
pub fn gravity(g: Vec3A, acc: &mut [Vec3A]) {
    acc.iter_mut().for_each(|a| *a = g);
}
