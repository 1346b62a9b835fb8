//! The SPH sums every solver shares, written once over the CSR neighbour lists. Volumes V = m/ρ_0 are used
//! instead of masses (as SPlisHSPlasH does), so the same code serves fluid neighbours (V_j) and boundary
//! neighbours (V_b = ψ_b/ρ_0, Akinci et al. 2012). Each function writes only its own particle's entry and
//! sums neighbours in list order: deterministic on any thread count.

use super::kernel::CubicSpline;
use super::neighbours::Csr;
use super::particles::Boundary;
use glam::Vec3A;
use rayon::prelude::*;

/// Everything a neighbour sum needs besides the per-particle fields.
#[derive(Clone, Copy)]
pub struct Pairs<'a> {
    pub kernel: &'a CubicSpline,
    /// Fluid particle volume V = m / ρ_0.
    pub volume: f32,
    pub rest_density: f32,
    pub fluid: &'a Csr,
    pub boundary_lists: &'a Csr,
    pub boundary: &'a Boundary,
}

/// α_i is left at 0 where its denominator is below this (isolated particles; SPlisHSPlasH uses 1e-5 too).
const ALPHA_EPS: f32 = 1e-5;

impl Pairs<'_> {
    /// Number of fluid plus boundary neighbours of i.
    pub fn neighbour_count(&self, i: usize) -> usize {
        self.fluid.of(i).len() + self.boundary_lists.of(i).len()
    }

    /// ρ_i = ρ_0 (V W_0 + Σ_j V W_ij + Σ_b V_b W_ib)  (Eq. 6, with boundary particles) at positions `x`.
    pub fn density(&self, x: &[Vec3A], density: &mut [f32]) {
        density.par_iter_mut().enumerate().for_each(|(i, rho)| {
            let xi = x[i];
            let mut s = 0.0;
            for &j in self.fluid.of(i) {
                s += self.kernel.w((xi - x[j as usize]).length());
            }
            let mut sb = 0.0;
            for &b in self.boundary_lists.of(i) {
                let b = b as usize;
                sb += self.boundary.volume[b] * self.kernel.w((xi - self.boundary.x[b]).length());
            }
            *rho = self.rest_density * (self.volume * (self.kernel.w_zero() + s) + sb);
        });
    }

    /// ρ_i (Eq. 6) and the factor α_i = 1 / (|Σ_j V_j ∇W_ij + Σ_b V_b ∇W_ib|² + Σ_j |V_j ∇W_ij|²) in one pass.
    /// This is Eq. 12's α_i with volumes for masses and the sign made positive (docs/solvers.md).
    pub fn density_and_alpha(&self, x: &[Vec3A], density: &mut [f32], alpha: &mut [f32]) {
        density.par_iter_mut().zip(alpha.par_iter_mut()).enumerate().for_each(|(i, (rho, a))| {
            let xi = x[i];
            let (mut s, mut sb) = (0.0, 0.0);
            let mut grad_sum = Vec3A::ZERO;
            let mut grad_sq = 0.0;
            for &j in self.fluid.of(i) {
                let xij = xi - x[j as usize];
                s += self.kernel.w(xij.length());
                let g = self.volume * self.kernel.grad_w(xij);
                grad_sum += g;
                grad_sq += g.length_squared();
            }
            for &b in self.boundary_lists.of(i) {
                let b = b as usize;
                let xib = xi - self.boundary.x[b];
                let vb = self.boundary.volume[b];
                sb += vb * self.kernel.w(xib.length());
                grad_sum += vb * self.kernel.grad_w(xib);
            }
            *rho = self.rest_density * (self.volume * (self.kernel.w_zero() + s) + sb);
            let denom = grad_sum.length_squared() + grad_sq;
            *a = if denom > ALPHA_EPS { 1.0 / denom } else { 0.0 };
        });
    }

    /// (Dρ_i/Dt) / ρ_0 = Σ_j V_j (u_i − u_j)·∇W_ij + Σ_b V_b u_i·∇W_ib  (Eq. 11; static boundaries), for a
    /// velocity field `u` at positions `x`.
    pub fn density_rate(&self, x: &[Vec3A], u: &[Vec3A], out: &mut [f32]) {
        out.par_iter_mut().enumerate().for_each(|(i, d)| {
            let (xi, ui) = (x[i], u[i]);
            let mut s = 0.0;
            for &j in self.fluid.of(i) {
                let j = j as usize;
                s += (ui - u[j]).dot(self.kernel.grad_w(xi - x[j]));
            }
            let mut sb = 0.0;
            for &b in self.boundary_lists.of(i) {
                let b = b as usize;
                sb += self.boundary.volume[b] * ui.dot(self.kernel.grad_w(xi - self.boundary.x[b]));
            }
            *d = self.volume * s + sb;
        });
    }

    /// g_i = Σ_j V_j (s_i + s_j) ∇W_ij + Σ_b V_b s_i ∇W_ib: the symmetric pressure-gradient sum of Eq. 13
    /// (s = κ), Eq. 20 (s = λ) and the WCSPH force (s = p/ρ²). Pairwise antisymmetric, so Σ_i g_i over the
    /// fluid is zero up to boundary terms: momentum is conserved.
    pub fn symmetric_gradient(&self, x: &[Vec3A], s: &[f32], out: &mut [Vec3A]) {
        out.par_iter_mut().enumerate().for_each(|(i, g)| {
            let (xi, si) = (x[i], s[i]);
            let mut acc = Vec3A::ZERO;
            for &j in self.fluid.of(i) {
                let j = j as usize;
                acc += (si + s[j]) * self.kernel.grad_w(xi - x[j]);
            }
            let mut accb = Vec3A::ZERO;
            for &b in self.boundary_lists.of(i) {
                let b = b as usize;
                accb += self.boundary.volume[b] * self.kernel.grad_w(xi - self.boundary.x[b]);
            }
            *g = self.volume * acc + si * accb;
        });
    }
}
