//! The density passes: ρ_i (Eq. 6), the DFSPH factor α_i (Eq. 12) and, in the same pass over the pairs,
//! the gradient cache, the divergence-free solve's first density rate or its warm start's symmetric
//! gradient. The fluid pairs go four at a time through SSE lanes on x86_64, bit for bit the scalar loop.

use super::{GradientCache, Pairs};
use crate::sph::neighbours::Csr;
use glam::Vec3A;
use rayon::prelude::*;

/// α_i is left at 0 where its denominator is below this (isolated particles; SPlisHSPlasH uses 1e-5 too).
const ALPHA_EPS: f32 = 1e-5;

impl Pairs<'_> {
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
                sb += self.boundary.volume[b] * self.kernel.w((xi - self.boundary_x[b]).length());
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
        match alpha {
            Some(alpha) => self.density_pass::<true, false, false>(
                x,
                density,
                PassExtras {
                    alpha,
                    ..Default::default()
                },
                cache,
            ),
            None => {
                self.density_pass::<false, false, false>(x, density, PassExtras::default(), cache)
            }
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
        let extras = PassExtras {
            alpha,
            u,
            rate,
            ..Default::default()
        };
        self.density_pass::<true, true, false>(x, density, extras, cache);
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
        let extras = PassExtras {
            alpha,
            s,
            sym,
            ..Default::default()
        };
        self.density_pass::<true, false, true>(x, density, extras, cache);
    }

    /// The density pass: ρ_i and the gradient cache, with `ALPHA` also α_i, with `RATE` also
    /// (Dρ_i/Dt)/ρ_0 of `u`, and with `SYM` also g_i(s) ([`PassExtras`]). The rate's and the
    /// gradient's sums use the same factors and order as [`Self::gradient_sum`].
    fn density_pass<const ALPHA: bool, const RATE: bool, const SYM: bool>(
        &self,
        x: &[Vec3A],
        density: &mut [f32],
        extras: PassExtras,
        cache: &mut GradientCache,
    ) {
        let PassExtras {
            alpha,
            u,
            rate,
            s,
            sym,
        } = extras;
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
                    } = self.fluid_density_sums::<ALPHA, RATE, SYM>(
                        Particle {
                            x: xi,
                            u: ui,
                            s: si,
                        },
                        list,
                        Fields { x, u, s },
                        ffi,
                    );
                    let mut sb = 0.0;
                    let mut divb = 0.0f32;
                    let mut symb = Vec3A::ZERO;
                    let fbi = &mut fb[ob as usize..ob as usize + self.boundary_lists.of(i).len()];
                    for (&b, f) in self.boundary_lists.of(i).iter().zip(fbi) {
                        let b = b as usize;
                        let xib = xi - self.boundary_x[b];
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
    #[inline(always)]
    fn fluid_density_sums<const ALPHA: bool, const RATE: bool, const SYM: bool>(
        &self,
        particle: Particle,
        list: &[u32],
        fields: Fields,
        factors: &mut [f32],
    ) -> FluidSums {
        let mut sums = FluidSums::default();
        #[cfg(target_arch = "x86_64")]
        let done = self
            .fluid_density_lanes::<ALPHA, RATE, SYM>(particle, list, fields, factors, &mut sums);
        let Particle {
            x: xi,
            u: ui,
            s: si,
        } = particle;
        let Fields { x, u, s } = fields;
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
    #[inline(always)]
    fn fluid_density_lanes<const ALPHA: bool, const RATE: bool, const SYM: bool>(
        &self,
        Particle {
            x: xi,
            u: ui,
            s: si,
        }: Particle,
        list: &[u32],
        Fields { x, u, s }: Fields,
        factors: &mut [f32],
        sums: &mut FluidSums,
    ) -> usize {
        use crate::sph::kernel::transpose4 as transpose;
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
}

/// What one density pass reads and writes besides ρ and the cache ([`Pairs::density_pass`]), each used
/// only with its flag (else empty): α_i (`ALPHA`), the rate (Dρ_i/Dt)/ρ_0 of the velocity field `u`
/// (`RATE`) and the symmetric gradient g_i(s) into `sym` (`SYM`).
#[derive(Default)]
struct PassExtras<'p> {
    alpha: &'p mut [f32],
    u: &'p [Vec3A],
    rate: &'p mut [f32],
    s: &'p [f32],
    sym: &'p mut [Vec3A],
}

/// One particle's values in the density pass: its position, velocity (`RATE`) and s (`SYM`).
#[derive(Clone, Copy)]
struct Particle {
    x: Vec3A,
    u: Vec3A,
    s: f32,
}

/// The per-particle fields the density pass reads at the neighbours: positions, u (`RATE`), s (`SYM`).
#[derive(Clone, Copy)]
struct Fields<'f> {
    x: &'f [Vec3A],
    u: &'f [Vec3A],
    s: &'f [f32],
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
    use crate::sph::kernel::{CubicSpline, KernelTable};
    use crate::sph::particles::Boundary;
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
        let pairs = Pairs::of_lists(&kernel, &table, 1.3e-4, &fluid, &boundary_lists, &boundary);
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
                        Particle {
                            x: xi,
                            u: ui,
                            s: si,
                        },
                        &list,
                        Fields {
                            x: &x,
                            u: &u,
                            s: &st,
                        },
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
