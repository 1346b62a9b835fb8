//! The SPH sums every solver shares, written once over the CSR neighbour lists. Volumes V = m/ρ_0 are used
//! instead of masses (as SPlisHSPlasH does), so the same code serves fluid neighbours (V_j) and boundary
//! neighbours (V_b = ψ_b/ρ_0, Akinci et al. 2012). Each function writes only its own particle's entry and
//! sums neighbours in list order: deterministic on any thread count.
//!
//! This module holds what every sum shares ([`Pairs`], [`At`], the [`GradientCache`] and the one
//! neighbour loop of the gradient sums); the sums themselves are grouped by job: [`density`] (the density
//! and α passes), [`operators`] (curls, gradients, the Laplacian, the XSPH sum) and [`reaction`] (the
//! fluid's reaction on rigid bodies).

pub mod density;
pub mod operators;
pub mod reaction;

pub use operators::CurlPair;

use super::coupling::BodyCoupling;
use super::kernel::{CubicSpline, KernelTable};
use super::neighbours::Csr;
use super::particles::Boundary;
use glam::Vec3A;
use rayon::prelude::*;

/// ∇W_ij = (x_i − x_j) F_ij at fixed positions: the scalar factor F of every fluid and boundary pair,
/// computed by the density pass (4 bytes a pair), so the sums that follow at the same positions (the
/// divergence-free and DFSPH iterations, HYSPH's Δx after its density) need no square root or division.
#[derive(Clone, Debug, Default)]
pub struct GradientCache {
    pub fluid: Vec<f32>,
    pub boundary: Vec<f32>,
}

/// Which positions a sum is evaluated at.
#[derive(Clone, Copy)]
pub enum At<'x> {
    /// The positions the cache was built at.
    Cached(&'x [Vec3A]),
    /// Other positions: gradients are computed afresh.
    Fresh(&'x [Vec3A]),
}

/// Everything a neighbour sum needs besides the per-particle fields.
#[derive(Clone, Copy)]
pub struct Pairs<'a> {
    pub kernel: &'a CubicSpline,
    /// The same kernel tabulated, for the density passes.
    pub table: &'a KernelTable,
    /// Fluid particle volume V = m / ρ_0.
    pub volume: f32,
    pub rest_density: f32,
    pub fluid: &'a Csr,
    pub boundary_lists: &'a Csr,
    pub boundary: &'a Boundary,
    /// The boundary particles' positions the sums use: `boundary.x`, or (HYSPH's constraint at the end of
    /// the step) those of the moving ones predicted to the end of the step.
    pub boundary_x: &'a [Vec3A],
    /// Gradient factors at the positions of [`At::Cached`], once computed.
    pub cache: Option<&'a GradientCache>,
    /// Rigid bodies whose boundary particles take the fluid's reaction, if any.
    pub bodies: Option<&'a BodyCoupling>,
}

impl<'a> Pairs<'a> {
    /// Sums over the given lists, for unit tests: water (ρ_0 = 1000), the boundary at its own positions,
    /// no gradient cache, no bodies.
    #[cfg(test)]
    pub fn of_lists(
        kernel: &'a CubicSpline,
        table: &'a KernelTable,
        volume: f32,
        fluid: &'a Csr,
        boundary_lists: &'a Csr,
        boundary: &'a Boundary,
    ) -> Self {
        Self {
            kernel,
            table,
            volume,
            rest_density: 1000.0,
            fluid,
            boundary_lists,
            boundary,
            boundary_x: &boundary.x,
            cache: None,
            bodies: None,
        }
    }

    /// Number of fluid plus boundary neighbours of i.
    pub fn neighbour_count(&self, i: usize) -> usize {
        self.fluid.of(i).len() + self.boundary_lists.of(i).len()
    }

    /// The positions and, where they are the start-of-step ones, the cached gradient factors.
    fn resolve<'x>(&self, at: At<'x>) -> (&'x [Vec3A], Option<&'a GradientCache>) {
        match at {
            At::Cached(x) => (x, self.cache),
            At::Fresh(x) => (x, None),
        }
    }

    /// The one neighbour loop of every gradient sum: out_i = finish(i, Σ_j fluid(i, j, x_ij, ∇W_ij),
    /// Σ_b boundary(i, b, x_ib, ∇W_ib)), summed in list order, with cached gradients where `at` allows.
    #[inline(always)]
    fn gradient_sum<T>(
        &self,
        at: At,
        out: &mut [T],
        fluid: impl Fn(usize, usize, Vec3A, Vec3A) -> T + Sync,
        boundary: impl Fn(usize, usize, Vec3A, Vec3A) -> T + Sync,
        finish: impl Fn(usize, T, T) -> T + Sync,
    ) where
        T: Copy + Default + Send + std::ops::Add<Output = T>,
    {
        let (x, cache) = self.resolve(at);
        out.par_iter_mut().enumerate().for_each(|(i, out)| {
            let xi = x[i];
            let (o, ob) = (
                self.fluid.offsets[i] as usize,
                self.boundary_lists.offsets[i] as usize,
            );
            let mut acc = T::default();
            for (k, &j) in self.fluid.of(i).iter().enumerate() {
                let j = j as usize;
                let xij = xi - x[j];
                acc = acc + fluid(i, j, xij, self.grad(cache.map(|c| c.fluid[o + k]), xij));
            }
            let mut accb = T::default();
            for (k, &b) in self.boundary_lists.of(i).iter().enumerate() {
                let b = b as usize;
                let xib = xi - self.boundary_x[b];
                accb =
                    accb + boundary(i, b, xib, self.grad(cache.map(|c| c.boundary[ob + k]), xib));
            }
            *out = finish(i, acc, accb);
        });
    }
    /// ∇W for x_ij from a cached factor, or computed.
    #[inline(always)]
    fn grad(&self, factor: Option<f32>, xij: Vec3A) -> Vec3A {
        match factor {
            Some(f) => f * xij,
            None => self.kernel.grad_w(xij),
        }
    }
}
