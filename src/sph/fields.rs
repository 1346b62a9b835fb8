//! The SPH sums every solver shares, written once over the CSR neighbour lists. Volumes V = m/ρ_0 are used
//! instead of masses (as SPlisHSPlasH does), so the same code serves fluid neighbours (V_j) and boundary
//! neighbours (V_b = ψ_b/ρ_0, Akinci et al. 2012). Each function writes only its own particle's entry and
//! sums neighbours in list order: deterministic on any thread count.

use super::kernel::{CubicSpline, KernelTable};
use super::neighbours::Csr;
use super::particles::Boundary;
use glam::{DVec3, Vec3A};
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
    /// Gradient factors at the positions of [`At::Cached`], once computed.
    pub cache: Option<&'a GradientCache>,
    /// Rigid bodies whose boundary particles take the fluid's reaction, if any.
    pub bodies: Option<&'a BodyCoupling>,
}

/// The impulse and angular impulse (about the body's centre of mass) the fluid gave one rigid body.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub impulse: DVec3,
    pub angular: DVec3,
}

/// Rigid bodies in the neighbour sums: which boundary particles belong to which body, the fluid particles
/// next to any of them, and the impulses the pressure solves gave each body this step (Akinci et al. 2012's
/// two-way coupling: every boundary term a solver applies to a fluid particle acts back on the boundary
/// particle, so momentum is exchanged exactly).
#[derive(Debug, Default)]
pub struct BodyCoupling {
    /// Per boundary particle, its body, or [`BodyCoupling::STATIC`].
    pub body_of: Vec<u32>,
    /// Per body, its centre of mass at the start of the step.
    pub centre: Vec<Vec3A>,
    /// Fluid particles with at least one body particle in their boundary list, ascending.
    pub near: Vec<u32>,
    /// Per body, the wrench summed over this step's corrections.
    pub wrench: std::sync::Mutex<Vec<Wrench>>,
}

impl BodyCoupling {
    pub const STATIC: u32 = u32::MAX;

    /// Clears the step's wrenches and finds the fluid particles next to a body in `lists`.
    pub fn begin_step(&mut self, lists: &Csr) {
        let body_of = &self.body_of;
        self.near = (0..lists.len() as u32)
            .into_par_iter()
            .filter(|&i| {
                lists
                    .of(i as usize)
                    .iter()
                    .any(|&b| body_of[b as usize] != Self::STATIC)
            })
            .collect();
        let mut w = self.wrench.lock().expect("wrench lock");
        w.clear();
        w.resize(self.centre.len(), Wrench::default());
    }

    /// The wrenches summed since [`Self::begin_step`].
    pub fn wrenches(&self) -> Vec<Wrench> {
        self.wrench.lock().expect("wrench lock").clone()
    }
}

/// α_i is left at 0 where its denominator is below this (isolated particles; SPlisHSPlasH uses 1e-5 too).
const ALPHA_EPS: f32 = 1e-5;

impl<'a> Pairs<'a> {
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
    /// This is Eq. 12's α_i with volumes for masses and the sign made positive (docs/solvers.md). Fills
    /// `cache` with the gradient factors at `x`; without `alpha`, only ρ_i and the cache.
    pub fn density_and_alpha(
        &self,
        x: &[Vec3A],
        density: &mut [f32],
        alpha: Option<&mut [f32]>,
        cache: &mut GradientCache,
    ) {
        let none = (&[][..], &mut [][..]);
        match alpha {
            Some(a) => {
                self.density_pass::<true, false, false>(x, density, a, &[], &mut [], none, cache)
            }
            None => self.density_pass::<false, false, false>(
                x,
                density,
                &mut [],
                &[],
                &mut [],
                none,
                cache,
            ),
        }
    }

    /// [`Self::density_and_alpha`] plus the density rate (Dρ_i/Dt)/ρ_0 of the velocity field `u` at `x`
    /// (Eq. 11, as [`Self::density_rate`] computes it, bit for bit), in the same pass over the pairs: the
    /// divergence-free solve's first residual costs no pass of its own.
    pub fn density_alpha_and_rate(
        &self,
        x: &[Vec3A],
        density: &mut [f32],
        alpha: &mut [f32],
        u: &[Vec3A],
        rate: &mut [f32],
        cache: &mut GradientCache,
    ) {
        let none = (&[][..], &mut [][..]);
        self.density_pass::<true, true, false>(x, density, alpha, u, rate, none, cache);
    }

    /// [`Self::density_and_alpha`] plus the symmetric gradient sum g_i(s) of `s` at `x`, as
    /// [`Self::symmetric_gradient`] computes it (bit for bit), into `sym`, in the same pass over the pairs:
    /// the divergence-free solve's warm start costs no pass of its own.
    pub fn density_alpha_and_symmetric_gradient(
        &self,
        x: &[Vec3A],
        density: &mut [f32],
        alpha: &mut [f32],
        s: &[f32],
        sym: &mut [Vec3A],
        cache: &mut GradientCache,
    ) {
        self.density_pass::<true, false, true>(x, density, alpha, &[], &mut [], (s, sym), cache);
    }

    /// The density pass: ρ_i and the gradient cache, with `ALPHA` also α_i, with `RATE` also
    /// (Dρ_i/Dt)/ρ_0 of `u`, and with `SYM` also g_i(s) of `sym.0` into `sym.1`. The rate's and the
    /// gradient's sums use the same factors and order as [`Self::gradient_sum`].
    #[allow(clippy::too_many_arguments)]
    fn density_pass<const ALPHA: bool, const RATE: bool, const SYM: bool>(
        &self,
        x: &[Vec3A],
        density: &mut [f32],
        alpha: &mut [f32],
        u: &[Vec3A],
        rate: &mut [f32],
        (s, sym): (&[f32], &mut [Vec3A]),
        cache: &mut GradientCache,
    ) {
        cache.fluid.resize(self.fluid.pairs(), 0.0);
        cache.boundary.resize(self.boundary_lists.pairs(), 0.0);
        let blocks = Blocks::new(density.len());
        let ff = blocks.split(&mut cache.fluid, self.fluid);
        let fb = blocks.split(&mut cache.boundary, self.boundary_lists);
        let rho = blocks.split_even(density);
        let al = blocks.split_optional::<ALPHA, _>(alpha);
        let ra = blocks.split_optional::<RATE, _>(rate);
        let sy = blocks.split_optional::<SYM, _>(sym);
        ff.into_par_iter()
            .zip(fb)
            .zip(rho)
            .zip(al)
            .zip(ra)
            .zip(sy)
            .enumerate()
            .for_each(|(blk, (((((ff, fb), rho), al), ra), sy))| {
                let first = blk * BLOCK;
                for (k, r) in rho.iter_mut().enumerate() {
                    let i = first + k;
                    let xi = x[i];
                    let ui = if RATE { u[i] } else { Vec3A::ZERO };
                    let si = if SYM { s[i] } else { 0.0 };
                    let (o, ob) = (
                        self.fluid.offsets[i] - self.fluid.offsets[first],
                        self.boundary_lists.offsets[i] - self.boundary_lists.offsets[first],
                    );
                    let list = self.fluid.of(i);
                    let ffi = &mut ff[o as usize..o as usize + list.len()];
                    let FluidSums {
                        w: sw,
                        grad: mut grad_sum,
                        grad_sq,
                        div,
                        sym: sym_sum,
                    } = self.fluid_density_sums::<ALPHA, RATE, SYM>(xi, ui, si, list, x, u, s, ffi);
                    let mut sb = 0.0;
                    let mut divb = 0.0f32;
                    let mut symb = Vec3A::ZERO;
                    let fbi = &mut fb[ob as usize..ob as usize + self.boundary_lists.of(i).len()];
                    for (&b, f) in self.boundary_lists.of(i).iter().zip(fbi) {
                        let b = b as usize;
                        let xib = xi - self.boundary.x[b];
                        let vb = self.boundary.volume[b];
                        let (w, fac) = self.table.w_and_factor(xib.length_squared());
                        sb += vb * w;
                        *f = fac;
                        if ALPHA {
                            grad_sum += (vb * fac) * xib;
                        }
                        if RATE {
                            divb += vb * self.boundary.relative(ui, b).dot(fac * xib);
                        }
                        if SYM {
                            symb += vb * (fac * xib);
                        }
                    }
                    *r = self.rest_density * (self.volume * (self.kernel.w_zero() + sw) + sb);
                    if ALPHA {
                        let denom = grad_sum.length_squared() + grad_sq;
                        al[k] = if denom > ALPHA_EPS { 1.0 / denom } else { 0.0 };
                    }
                    if RATE {
                        ra[k] = self.volume * div + divb;
                    }
                    if SYM {
                        sy[k] = self.volume * sym_sum + si * symb;
                    }
                }
            });
    }

    /// The fluid-pair sums of the density pass for the particle at `xi` with velocity `ui` over its
    /// neighbours `list`, added in list order: Σ_j W_ij, with `ALPHA` Σ_j V∇W_ij and Σ_j |V∇W_ij|², with
    /// `RATE` Σ_j (u_i − u_j)·∇W_ij (Eq. 11's fluid part, as [`Self::density_rate`] sums it); each pair's
    /// gradient factor F_ij goes to `factors`; with `SYM` Σ_j (s_i + s_j) ∇W_ij (as
    /// [`Self::symmetric_gradient`] sums it). On x86_64 the pair terms are evaluated four at a time in
    /// SSE lanes ([`Self::fluid_density_lanes`]), bit for bit the scalar ones below, which take the pairs
    /// left over.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn fluid_density_sums<const ALPHA: bool, const RATE: bool, const SYM: bool>(
        &self,
        xi: Vec3A,
        ui: Vec3A,
        si: f32,
        list: &[u32],
        x: &[Vec3A],
        u: &[Vec3A],
        s: &[f32],
        factors: &mut [f32],
    ) -> FluidSums {
        let mut sums = FluidSums::default();
        #[cfg(target_arch = "x86_64")]
        let done = self.fluid_density_lanes::<ALPHA, RATE, SYM>(
            (xi, ui, si),
            list,
            (x, u, s),
            factors,
            &mut sums,
        );
        #[cfg(not(target_arch = "x86_64"))]
        let done = 0;
        for (&j, f) in list[done..].iter().zip(&mut factors[done..]) {
            let xij = xi - x[j as usize];
            let (w, fac) = self.table.w_and_factor(xij.length_squared());
            sums.w += w;
            *f = fac;
            if ALPHA {
                let g = (self.volume * fac) * xij;
                sums.grad += g;
                sums.grad_sq += g.length_squared();
            }
            if RATE {
                sums.div += (ui - u[j as usize]).dot(fac * xij);
            }
            if SYM {
                sums.sym += (si + s[j as usize]) * (fac * xij);
            }
        }
        sums
    }

    /// The pairs of [`Self::fluid_density_sums`] four at a time, as far as whole fours go (returns how
    /// many pairs it took): coordinates in columns (x₀ x₁ x₂ x₃), … so each lane does one pair's
    /// arithmetic, the same operations in the same order as the scalar loop (|x|² as (x² + y²) + z²,
    /// as glam sums it; the kernel through [`KernelTable::w_and_factor_x4`]), and the four terms are
    /// added to `sums` one by one in list order.
    #[cfg(target_arch = "x86_64")]
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn fluid_density_lanes<const ALPHA: bool, const RATE: bool, const SYM: bool>(
        &self,
        (xi, ui, si): (Vec3A, Vec3A, f32),
        list: &[u32],
        (x, u, s): (&[Vec3A], &[Vec3A], &[f32]),
        factors: &mut [f32],
        sums: &mut FluidSums,
    ) -> usize {
        use super::kernel::transpose4 as transpose;
        use std::arch::x86_64::*;
        /// The four lanes of `v`, lane 0 first.
        fn lanes(v: __m128) -> [f32; 4] {
            let mut l = [0.0f32; 4];
            // SAFETY: SSE is part of the x86_64 baseline; `l` holds the four floats stored.
            unsafe { _mm_storeu_ps(l.as_mut_ptr(), v) };
            l
        }
        let done = list.len() / 4 * 4;
        // SAFETY: SSE is part of the x86_64 baseline; the only store through a pointer writes four
        // factors into a chunk of exactly four.
        unsafe {
            let (xx, xy, xz) = (_mm_set1_ps(xi.x), _mm_set1_ps(xi.y), _mm_set1_ps(xi.z));
            let (ux, uy, uz) = (_mm_set1_ps(ui.x), _mm_set1_ps(ui.y), _mm_set1_ps(ui.z));
            let volume = _mm_set1_ps(self.volume);
            for (js, f_out) in list[..done]
                .chunks_exact(4)
                .zip(factors[..done].chunks_exact_mut(4))
            {
                let [a, b, c, d] = [0, 1, 2, 3].map(|k| __m128::from(x[js[k] as usize]));
                let [px, py, pz, _] = transpose(a, b, c, d);
                let (dx, dy, dz) = (_mm_sub_ps(xx, px), _mm_sub_ps(xy, py), _mm_sub_ps(xz, pz));
                let r2 = _mm_add_ps(
                    _mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)),
                    _mm_mul_ps(dz, dz),
                );
                let (w, f) = self.table.w_and_factor_x4(r2);
                _mm_storeu_ps(f_out.as_mut_ptr(), f);
                let w = lanes(w);
                let (mut g, mut g_sq) = ([Vec3A::ZERO; 4], [0.0f32; 4]);
                if ALPHA {
                    let vf = _mm_mul_ps(volume, f);
                    let (gx, gy, gz) = (_mm_mul_ps(vf, dx), _mm_mul_ps(vf, dy), _mm_mul_ps(vf, dz));
                    g = transpose(gx, gy, gz, _mm_setzero_ps()).map(Vec3A::from);
                    g_sq = lanes(_mm_add_ps(
                        _mm_add_ps(_mm_mul_ps(gx, gx), _mm_mul_ps(gy, gy)),
                        _mm_mul_ps(gz, gz),
                    ));
                }
                let mut div = [0.0f32; 4];
                if RATE {
                    let [a, b, c, d] = [0, 1, 2, 3].map(|k| __m128::from(u[js[k] as usize]));
                    let [qx, qy, qz, _] = transpose(a, b, c, d);
                    let (vx, vy, vz) = (_mm_sub_ps(ux, qx), _mm_sub_ps(uy, qy), _mm_sub_ps(uz, qz));
                    div = lanes(_mm_add_ps(
                        _mm_add_ps(
                            _mm_mul_ps(vx, _mm_mul_ps(f, dx)),
                            _mm_mul_ps(vy, _mm_mul_ps(f, dy)),
                        ),
                        _mm_mul_ps(vz, _mm_mul_ps(f, dz)),
                    ));
                }
                let mut sym = [Vec3A::ZERO; 4];
                if SYM {
                    let sj = [0, 1, 2, 3].map(|k| s[js[k] as usize]);
                    let sij = _mm_add_ps(_mm_set1_ps(si), _mm_loadu_ps(sj.as_ptr()));
                    let (tx, ty, tz) = (
                        _mm_mul_ps(sij, _mm_mul_ps(f, dx)),
                        _mm_mul_ps(sij, _mm_mul_ps(f, dy)),
                        _mm_mul_ps(sij, _mm_mul_ps(f, dz)),
                    );
                    sym = transpose(tx, ty, tz, _mm_setzero_ps()).map(Vec3A::from);
                }
                for k in 0..4 {
                    sums.w += w[k];
                    if ALPHA {
                        sums.grad += g[k];
                        sums.grad_sq += g_sq[k];
                    }
                    if RATE {
                        sums.div += div[k];
                    }
                    if SYM {
                        sums.sym += sym[k];
                    }
                }
            }
        }
        done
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
                let xib = xi - self.boundary.x[b];
                accb =
                    accb + boundary(i, b, xib, self.grad(cache.map(|c| c.boundary[ob + k]), xib));
            }
            *out = finish(i, acc, accb);
        });
    }

    /// (Dρ_i/Dt) / ρ_0 = Σ_j V_j (u_i − u_j)·∇W_ij + Σ_b V_b (u_i − v_b)·∇W_ib  (Eq. 11 with moving
    /// boundaries), for a velocity field `u`.
    pub fn density_rate(&self, at: At, u: &[Vec3A], out: &mut [f32]) {
        let vb = &self.boundary.volume;
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| (u[i] - u[j]).dot(g),
            |i, b, _, g| vb[b] * self.boundary.relative(u[i], b).dot(g),
            |_, s, sb| self.volume * s + sb,
        );
    }

    /// Σ_j V_j (v_ij·x_ij)/(|x_ij|² + 0.01h²) ∇W_ij + Σ_b V_b (v_i·x_ib)/(|x_ib|² + 0.01h²) ∇W_ib, the sum of
    /// the explicit viscosity Laplacian (forces::viscosity).
    pub fn velocity_laplacian_sum(&self, at: At, v: &[Vec3A], out: &mut [Vec3A]) {
        let eps = 0.01 * self.kernel.support() * self.kernel.support();
        let vb = &self.boundary.volume;
        self.gradient_sum(
            at,
            out,
            |i, j, x, g| ((v[i] - v[j]).dot(x) / (x.length_squared() + eps)) * g,
            |i, b, x, g| {
                (vb[b] * self.boundary.relative(v[i], b).dot(x) / (x.length_squared() + eps)) * g
            },
            |_, acc, accb| self.volume * acc + accb,
        );
    }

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
                        let xib = x[i] - self.boundary.x[b];
                        let g = self.grad(cache.map(|c| c.boundary[ob + k]), xib);
                        let f = term(i, b, xib, g).as_dvec3() * c;
                        let arm = (self.boundary.x[b] - bodies.centre[body as usize]).as_dvec3();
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

    /// The difference curls (Eq. 29) of two vector fields `a` and `b` in one pass:
    /// (∇×A)_i = (ρ_0/ρ_i) [Σ_j V_j (A_i − A_j) × ∇W_ij + Σ_b V_b A_i × ∇W_ib], i.e. Eq. 29's
    /// (1/ρ_i) Σ_j m_j (A_i − A_j) × ∇W_ij with boundary particles as neighbours whose A is zero (static
    /// walls: v_b = 0 and ω_b = 0, as Bender et al. 2019 treat Akinci boundaries). `density` is ρ_i;
    /// `scale` multiplies the result (1/m_0 of [`crate::sph::boundary::lattice_first_moment`]).
    pub fn difference_curls(
        &self,
        at: At,
        scale: f32,
        density: &[f32],
        a: &[Vec3A],
        b: &[Vec3A],
        out: &mut [CurlPair],
    ) {
        let vb = &self.boundary.volume;
        let rho0 = self.rest_density;
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| CurlPair((a[i] - a[j]).cross(g), (b[i] - b[j]).cross(g)),
            |i, bd, _, g| {
                let g = vb[bd] * g;
                CurlPair(a[i].cross(g), b[i].cross(g))
            },
            |i, s, sb| {
                let f = scale * rho0 / density[i];
                CurlPair(
                    f * (self.volume * s.0 + sb.0),
                    f * (self.volume * s.1 + sb.1),
                )
            },
        );
    }

    /// The difference curl (Eq. 29) of one field, as [`Self::difference_curls`] computes its first field,
    /// bit for bit. `scratch` is reused.
    pub fn difference_curl(
        &self,
        at: At,
        scale: f32,
        density: &[f32],
        a: &[Vec3A],
        scratch: &mut Vec<CurlPair>,
        out: &mut [Vec3A],
    ) {
        scratch.resize(a.len(), CurlPair::default());
        let vb = &self.boundary.volume;
        let rho0 = self.rest_density;
        self.gradient_sum(
            at,
            scratch,
            |i, j, _, g| CurlPair((a[i] - a[j]).cross(g), Vec3A::ZERO),
            |i, bd, _, g| CurlPair(a[i].cross(vb[bd] * g), Vec3A::ZERO),
            |i, s, sb| {
                let f = scale * rho0 / density[i];
                CurlPair(f * (self.volume * s.0 + sb.0), Vec3A::ZERO)
            },
        );
        for (o, c) in out.iter_mut().zip(scratch.iter()) {
            *o = c.0;
        }
    }

    /// The pair sums of the conservative micropolar form (docs/turbulence.md), for velocities `v` and
    /// angular velocities `w`, with g = ∇W_ij = F x_ij, P⊥ = I − x̂x̂ᵀ and boundary particles as neighbours
    /// of zero v and ω:
    /// - `.0`, linear: Σ_j V_j [2F P⊥(v_i − v_j) − (ω_i + ω_j) × g] (a tangential friction and the
    ///   symmetric curl of ω);
    /// - `.1`, angular: Σ_j V_j [(v_i − v_j) × g + F (|x|² ω_i − x (x·ω_i))] (Eq. 29's difference curl of v
    ///   and the pair form of −2ω).
    ///
    /// For each fluid pair the forces are equal and opposite and their moment x_ij × f_ij cancels the two
    /// torques, so linear and angular momentum (Σ m x × v + Σ m Θ ω) are conserved exactly, and the pair's
    /// energy change is ≤ 0. Both sums are multiplied by `scale`.
    pub fn micropolar_pair_sums(
        &self,
        at: At,
        scale: f32,
        v: &[Vec3A],
        w: &[Vec3A],
        out: &mut [CurlPair],
    ) {
        let vb = &self.boundary.volume;
        let pair = |vij: Vec3A, wi: Vec3A, wsum: Vec3A, x: Vec3A, g: Vec3A| {
            let r2 = x.length_squared();
            let f = if r2 > 0.0 { g.dot(x) / r2 } else { 0.0 };
            let tangential = vij - (vij.dot(x) / r2.max(f32::MIN_POSITIVE)) * x;
            CurlPair(
                (2.0 * f) * tangential - wsum.cross(g),
                vij.cross(g) + f * (r2 * wi - wi.dot(x) * x),
            )
        };
        self.gradient_sum(
            at,
            out,
            |i, j, x, g| pair(v[i] - v[j], w[i], w[i] + w[j], x, g),
            |i, b, x, g| {
                let c = pair(v[i], w[i], w[i], x, g);
                CurlPair(vb[b] * c.0, vb[b] * c.1)
            },
            |_, s, sb| {
                CurlPair(
                    scale * (self.volume * s.0 + sb.0),
                    scale * (self.volume * s.1 + sb.1),
                )
            },
        );
    }

    /// ∇s_i = Σ_j V_j (s_j − s_i) ∇W_ij over fluid neighbours only (the difference gradient; boundary
    /// particles carry no s). Vorticity confinement's η = ∇|ω| (Macklin and Müller 2013).
    pub fn difference_gradient(&self, at: At, s: &[f32], out: &mut [Vec3A]) {
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| (s[j] - s[i]) * g,
            |_, _, _, _| Vec3A::ZERO,
            |_, acc, _| self.volume * acc,
        );
    }

    /// Σ_j V_j (u_j − u_i) W_ij over fluid neighbours: the XSPH velocity smoothing sum (Schechter and
    /// Bridson 2012's form, boundary particles left out).
    pub fn xsph_sum(&self, at: At, u: &[Vec3A], out: &mut [Vec3A]) {
        self.gradient_sum(
            at,
            out,
            |i, j, x, _| self.kernel.w(x.length()) * (u[j] - u[i]),
            |_, _, _, _| Vec3A::ZERO,
            |_, acc, _| self.volume * acc,
        );
    }

    /// ∇W for x_ij from a cached factor, or computed.
    #[inline(always)]
    fn grad(&self, factor: Option<f32>, xij: Vec3A) -> Vec3A {
        match factor {
            Some(f) => f * xij,
            None => self.kernel.grad_w(xij),
        }
    }

    /// g_i = Σ_j V_j (s_i + s_j) ∇W_ij + Σ_b V_b s_i ∇W_ib: the symmetric pressure-gradient sum of Eq. 13
    /// (s = κ), Eq. 20 (s = λ) and the WCSPH force (s = p/ρ²). Pairwise antisymmetric, so Σ_i g_i over the
    /// fluid is zero up to boundary terms: momentum is conserved.
    pub fn symmetric_gradient(&self, at: At, s: &[f32], out: &mut [Vec3A]) {
        let vb = &self.boundary.volume;
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| (s[i] + s[j]) * g,
            |_, b, _, g| vb[b] * g,
            |i, acc, accb| self.volume * acc + s[i] * accb,
        );
    }
}

/// Two curls of one pass ([`Pairs::difference_curls`]): (∇×A, ∇×B).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CurlPair(pub Vec3A, pub Vec3A);

impl std::ops::Add for CurlPair {
    type Output = CurlPair;
    #[inline(always)]
    fn add(self, o: CurlPair) -> CurlPair {
        CurlPair(self.0 + o.0, self.1 + o.1)
    }
}

/// The fluid-pair sums of one particle in the density pass ([`Pairs::fluid_density_sums`]).
#[derive(Clone, Copy, Default)]
struct FluidSums {
    /// Σ_j W_ij.
    w: f32,
    /// Σ_j V ∇W_ij.
    grad: Vec3A,
    /// Σ_j |V ∇W_ij|².
    grad_sq: f32,
    /// Σ_j (u_i − u_j)·∇W_ij.
    div: f32,
    /// Σ_j (s_i + s_j) ∇W_ij.
    sym: Vec3A,
}

/// Particles per parallel block of the density pass.
const BLOCK: usize = 256;

/// Consecutive blocks of [`BLOCK`] particles, for handing each task its own slices of per-particle and
/// per-pair arrays.
struct Blocks {
    n: usize,
}

impl Blocks {
    fn new(n: usize) -> Self {
        Self { n }
    }

    fn count(&self) -> usize {
        self.n.div_ceil(BLOCK)
    }

    /// A per-particle array cut into blocks.
    fn split_even<'v, T>(&self, values: &'v mut [T]) -> Vec<&'v mut [T]> {
        values.chunks_mut(BLOCK).collect()
    }

    /// A per-particle array cut into blocks when `USED`, else an empty slice per block.
    fn split_optional<'v, const USED: bool, T>(&self, values: &'v mut [T]) -> Vec<&'v mut [T]> {
        if USED {
            self.split_even(values)
        } else {
            (0..self.count()).map(|_| &mut [][..]).collect()
        }
    }

    /// A per-pair array cut into the pair ranges of each block, following the CSR offsets of `lists`.
    fn split<'v, T>(&self, mut values: &'v mut [T], lists: &Csr) -> Vec<&'v mut [T]> {
        let mut out = Vec::with_capacity(self.count());
        for b in 0..self.count() {
            let (lo, hi) = (
                lists.offsets[b * BLOCK],
                lists.offsets[((b + 1) * BLOCK).min(self.n)],
            );
            let (head, tail) = values.split_at_mut((hi - lo) as usize);
            out.push(head);
            values = tail;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The density pass's fluid sums (four pairs at a time where the list allows) are bit for bit those of
    /// a plain loop over the pairs in list order, for every list length modulo 4 and each kind of pass.
    #[test]
    fn fluid_sums_equal_the_plain_loop_bit_for_bit() {
        let h = 0.1;
        let kernel = CubicSpline::new(h);
        let table = KernelTable::new(&kernel);
        let (fluid, boundary_lists, boundary) =
            (Csr::default(), Csr::default(), Boundary::default());
        let pairs = Pairs {
            kernel: &kernel,
            table: &table,
            volume: 1.3e-4,
            rest_density: 1000.0,
            fluid: &fluid,
            boundary_lists: &boundary_lists,
            boundary: &boundary,
            cache: None,
            bodies: None,
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut v3 = |s: f32| {
            Vec3A::new(
                rng.gen_range(-s..s),
                rng.gen_range(-s..s),
                rng.gen_range(-s..s),
            )
        };
        let x: Vec<Vec3A> = (0..40).map(|_| v3(0.08)).collect();
        let u: Vec<Vec3A> = (0..40).map(|_| v3(2.0)).collect();
        let st: Vec<f32> = (0..40).map(|k| 0.3 + 0.07 * k as f32).collect();
        let (xi, ui, si) = (v3(0.02), v3(2.0), 1.7f32);
        let bits = |s: &FluidSums, f: &[f32]| {
            let g = s.grad.to_array().map(f32::to_bits);
            let sums = [s.w, s.grad_sq, s.div].map(f32::to_bits);
            let sym = s.sym.to_array().map(f32::to_bits);
            (
                sums,
                g,
                sym,
                f.iter().map(|f| f.to_bits()).collect::<Vec<_>>(),
            )
        };
        for len in 0..=13 {
            let list: Vec<u32> = (0..len).map(|k| (7 * k + 3) % 40).collect();
            let mut plain = FluidSums::default();
            let mut expected = vec![0.0f32; len as usize];
            for (&j, f) in list.iter().zip(&mut expected) {
                let xij = xi - x[j as usize];
                let (w, fac) = table.w_and_factor(xij.length_squared());
                plain.w += w;
                *f = fac;
                let g = (pairs.volume * fac) * xij;
                plain.grad += g;
                plain.grad_sq += g.length_squared();
                plain.div += (ui - u[j as usize]).dot(fac * xij);
                // As Pairs::symmetric_gradient sums it: (s_i + s_j) times the cached gradient.
                plain.sym += (si + st[j as usize]) * (fac * xij);
            }
            let mut factors = vec![0.0f32; len as usize];
            // One pass kind (ALPHA, RATE, SYM) over this list.
            macro_rules! sums {
                ($alpha:literal, $rate:literal, $sym:literal) => {
                    pairs.fluid_density_sums::<$alpha, $rate, $sym>(
                        xi,
                        ui,
                        si,
                        &list,
                        &x,
                        &u,
                        &st,
                        &mut factors,
                    )
                };
            }
            let all = sums!(true, true, true);
            assert_eq!(bits(&all, &factors), bits(&plain, &expected), "{len} pairs");
            let w_only = sums!(false, false, false);
            assert_eq!(
                w_only.w.to_bits(),
                plain.w.to_bits(),
                "{len} pairs, density only"
            );
            let alpha = sums!(true, false, false);
            assert_eq!(
                (
                    alpha.grad.to_array().map(f32::to_bits),
                    alpha.grad_sq.to_bits()
                ),
                (
                    plain.grad.to_array().map(f32::to_bits),
                    plain.grad_sq.to_bits()
                )
            );
            let sym = sums!(false, false, true);
            assert_eq!(
                sym.sym.to_array().map(f32::to_bits),
                plain.sym.to_array().map(f32::to_bits),
                "{len} pairs, symmetric gradient"
            );
            let rate = sums!(false, true, false);
            assert_eq!(rate.div.to_bits(), plain.div.to_bits(), "{len} pairs, rate");
        }
    }
}
