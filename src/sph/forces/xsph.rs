//! XSPH velocity smoothing (Monaghan 1989; Schechter and Bridson 2012's form): v_i ← v_i + c Σ_j V_j
//! (v_j − v_i) W_ij over fluid neighbours. An artificial viscosity for the rare scene that wants it; off
//! (c = 0) by default, as sea water in the paper. A velocity filter: applied to the velocity left by the
//! divergence-free solve, before the accelerations.

use super::force::{Flow, Force};
use glam::Vec3A;

/// The smoothing with coefficient c (dimensionless, typically 0.01–0.1).
pub struct Xsph {
    c: f32,
    scratch: Vec<Vec3A>,
}

/// The unit for coefficient `c` (`simulation.xsph`); none for c = 0.
pub fn build(c: f32) -> Option<Box<dyn Force>> {
    (c != 0.0).then(|| {
        Box::new(Xsph {
            c,
            scratch: Vec::new(),
        }) as Box<dyn Force>
    })
}

impl Force for Xsph {
    fn filter_velocity(&mut self, flow: &Flow, v: &mut [Vec3A]) {
        self.scratch.resize(v.len(), Vec3A::ZERO);
        flow.pairs.xsph_sum(flow.at, v, &mut self.scratch);
        for (v, s) in v.iter_mut().zip(self.scratch.iter()) {
            *v += self.c * *s;
        }
    }
}
