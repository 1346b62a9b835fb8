//! The fluid's reaction on rigid bodies (Akinci et al. 2012's two-way coupling): the wrench every boundary
//! term a solver applies to a fluid particle gives back to the body particle it came from, summed into
//! the step's [`BodyCoupling`].

use super::{At, Pairs};
use crate::sph::coupling::{BodyCoupling, Wrench};
use glam::Vec3A;
use rayon::prelude::*;

impl Pairs<'_> {
    /// The reaction of the boundary term of [`Self::symmetric_gradient`] on rigid bodies: a solver that
    /// changed fluid velocities by Δv_i = −`scale` g_i(s) gave body k the impulse
    /// `scale` Σ_i m_i s_i Σ_{b∈k} V_b ∇W_ib, applied at x_b (Newton's third law, pair by pair).
    pub fn record_reaction(&self, at: At, s: &[f32], scale: f32) {
        let vb = &self.boundary.volume;
        self.record_boundary_reaction(at, scale, |i, b, _, g| (s[i] * vb[b]) * g);
    }

    /// The reaction of the boundary term of [`Self::velocity_laplacian_sum`] (the water's viscous friction
    /// on a body, Akinci et al. 2012): fluid velocities changed by Δv_i = −`scale` L_i(v) give body k the
    /// impulse `scale` Σ_i m_i Σ_{b∈k} (boundary term of L_i).
    pub fn record_viscous_reaction(&self, at: At, v: &[Vec3A], scale: f32) {
        let eps = 0.01 * self.kernel.support() * self.kernel.support();
        let vb = &self.boundary.volume;
        self.record_boundary_reaction(at, scale, |i, b, x, g| {
            (vb[b] * self.boundary.relative(v[i], b).dot(x) / (x.length_squared() + eps)) * g
        });
    }

    /// Adds `scale` Σ_i m_i term(i, b, x_ib, ∇W_ib) over the body particles b next to each fluid particle
    /// to the step's wrenches (the impulse at x_b and its moment about the body's centre of mass). Summed
    /// in fixed chunks of `near` and the chunks in order, so deterministic.
    fn record_boundary_reaction(
        &self,
        at: At,
        scale: f32,
        term: impl Fn(usize, usize, Vec3A, Vec3A) -> Vec3A + Sync,
    ) {
        let Some(bodies) = self.bodies else { return };
        let (x, cache) = self.resolve(at);
        let c = (self.rest_density * self.volume) as f64 * scale as f64;
        let nb = bodies.centre.len();
        let chunks: Vec<Vec<Wrench>> = bodies
            .near
            .par_chunks(256)
            .map(|chunk| {
                let mut w = vec![Wrench::default(); nb];
                for &i in chunk {
                    let i = i as usize;
                    let ob = self.boundary_lists.offsets[i] as usize;
                    for (k, &b) in self.boundary_lists.of(i).iter().enumerate() {
                        let b = b as usize;
                        let body = bodies.body_of[b];
                        if body == BodyCoupling::STATIC {
                            continue;
                        }
                        let xib = x[i] - self.boundary_x[b];
                        let g = self.grad(cache.map(|c| c.boundary[ob + k]), xib);
                        let f = term(i, b, xib, g).as_dvec3() * c;
                        let arm = (self.boundary_x[b] - bodies.centre[body as usize]).as_dvec3();
                        let wb = &mut w[body as usize];
                        wb.impulse += f;
                        wb.angular += arm.cross(f);
                    }
                }
                w
            })
            .collect();
        let mut total = bodies.wrench.lock().expect("wrench lock");
        for chunk in chunks {
            for (t, w) in total.iter_mut().zip(chunk) {
                t.impulse += w.impulse;
                t.angular += w.angular;
            }
        }
    }
}
