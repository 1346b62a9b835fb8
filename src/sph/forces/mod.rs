//! Non-pressure accelerations (Algorithm 1's F^non-pre / m). Only gravity so far; viscosity, vorticity
//! confinement and the micropolar model each get their own file here (DESIGN.md).

use glam::Vec3A;

/// a_i = g for every particle.
pub fn gravity(g: Vec3A, acc: &mut [Vec3A]) {
    acc.iter_mut().for_each(|a| *a = g);
}
