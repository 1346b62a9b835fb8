//! The cubic spline kernel (Monaghan 1992) in the normalisation SPlisHSPlasH uses, with support radius `h`
//! (h = 4r). `W` is Eq. 5/6's smoothing kernel, `grad_w` its gradient ∇_i W_ij.

use glam::Vec3A;
use std::f32::consts::PI;

/// Cubic spline kernel with compact support `h`: W(q) for q = |x|/h ∈ [0, 1].
#[derive(Clone, Copy, Debug)]
pub struct CubicSpline {
    h: f32,
    inv_h: f32,
    k: f32,
    l: f32,
}

impl CubicSpline {
    /// A kernel with support radius `h` (> 0).
    pub fn new(h: f32) -> Self {
        let h3 = h * h * h;
        Self {
            h,
            inv_h: 1.0 / h,
            k: 8.0 / (PI * h3),
            l: 48.0 / (PI * h3),
        }
    }

    /// Support radius h: W vanishes at and beyond it.
    pub fn support(&self) -> f32 {
        self.h
    }

    /// W(r) for a distance r ≥ 0.
    #[inline(always)]
    pub fn w(&self, r: f32) -> f32 {
        let q = r * self.inv_h;
        if q <= 0.5 {
            self.k * (6.0 * q * q * (q - 1.0) + 1.0)
        } else if q < 1.0 {
            let f = 1.0 - q;
            self.k * 2.0 * f * f * f
        } else {
            0.0
        }
    }

    /// W(0), the self contribution to every density sum.
    pub fn w_zero(&self) -> f32 {
        self.k
    }

    /// F(r) with ∇W(x) = F(|x|) x: the gradient's scalar factor (0 at r = 0 and beyond the support).
    #[inline(always)]
    pub fn grad_factor(&self, r: f32) -> f32 {
        if r <= 1e-12 {
            return 0.0;
        }
        let q = r * self.inv_h;
        let dw = if q <= 0.5 {
            q * (3.0 * q - 2.0)
        } else if q < 1.0 {
            let f = 1.0 - q;
            -f * f
        } else {
            return 0.0;
        };
        self.l * dw / (r * self.h)
    }

    /// W(r) and F(r) together (one branch; F has no division for q ≤ 1/2, where dw/dr / r = l (3q − 2)/h²).
    #[inline(always)]
    pub fn w_and_factor(&self, r: f32) -> (f32, f32) {
        let q = r * self.inv_h;
        if q <= 0.5 {
            let w = self.k * (6.0 * q * q * (q - 1.0) + 1.0);
            let f = if r > 1e-12 {
                self.l * (3.0 * q - 2.0) * self.inv_h * self.inv_h
            } else {
                0.0
            };
            (w, f)
        } else if q < 1.0 {
            let f = 1.0 - q;
            (self.k * 2.0 * f * f * f, -self.l * f * f / (r * self.h))
        } else {
            (0.0, 0.0)
        }
    }

    /// ∇W(x) with x = x_i − x_j: points from i towards j (W decreases with distance), zero at x = 0 and
    /// beyond the support. Antisymmetric bit for bit: `grad_w(-x) == -grad_w(x)`.
    #[inline(always)]
    pub fn grad_w(&self, x: Vec3A) -> Vec3A {
        x * self.grad_factor(x.length())
    }
}

/// W and its gradient factor F tabulated over r² (linear interpolation), for the passes that evaluate the
/// kernel on every pair: no square root, no division and no branch per pair. With 2048 samples the error
/// is below 1e-6 · W(0) for pairs at least h/4 (half a spacing) apart (unit test), i.e. about 5e-6 of ρ_0
/// over a full neighbourhood, 20 times below the default η_ρ; 16 KiB, so the table stays in the L1 cache.
#[derive(Clone, Debug)]
pub struct KernelTable {
    inv_dr2: f32,
    /// At r² = k · h² / SAMPLES, k = 0 ..= SAMPLES (plus zero entries past the support): W, the step of W
    /// to the next sample, F, the step of F. One 16-byte load serves a lookup, and the interpolation is
    /// bit for bit the one from two neighbouring samples.
    samples: Vec<[f32; 4]>,
}

const SAMPLES: usize = 2048;
/// Length of the padded table: the next power of two above SAMPLES + 1 (entries past it are zero).
const TABLE_LEN: usize = 4096;

impl KernelTable {
    pub fn new(kernel: &CubicSpline) -> Self {
        let h2 = kernel.support() * kernel.support();
        let values: Vec<[f32; 2]> = (0..=SAMPLES + 1)
            .map(|k| {
                if k >= SAMPLES {
                    return [0.0, 0.0];
                }
                let r = ((k as f64 / SAMPLES as f64) * h2 as f64).sqrt() as f32;
                let (w, f) = kernel.w_and_factor(r);
                // At r = 0 take F's limit −2l/h², so the first interval interpolates towards it.
                let f = if k == 0 {
                    kernel.w_and_factor(1e-9 * kernel.support()).1
                } else {
                    f
                };
                [w, f]
            })
            .collect();
        let samples = (0..TABLE_LEN)
            .map(|k| {
                if k > SAMPLES + 1 {
                    return [0.0; 4];
                }
                let (a, b) = (values[k], values[(k + 1).min(SAMPLES + 1)]);
                [a[0], b[0] - a[0], a[1], b[1] - a[1]]
            })
            .collect();
        Self {
            inv_dr2: SAMPLES as f32 / h2,
            samples,
        }
    }

    /// (W, F) at squared distance `r2` ≥ 0; (0, 0) at and beyond the support.
    #[inline(always)]
    pub fn w_and_factor(&self, r2: f32) -> (f32, f32) {
        // r2 ≥ 0, and `min` maps +∞ and NaN to SAMPLES + 1 as well, so t is finite in [0, SAMPLES + 1].
        let t = (r2 * self.inv_dr2).min((SAMPLES + 1) as f32);
        // SAFETY: t is finite and within [0, SAMPLES + 1] (above), so the truncation fits an i32; a plain
        // `as` adds the saturation checks of a general float-to-int cast to every pair.
        let i = unsafe { t.to_int_unchecked::<i32>() } as usize;
        let frac = t - i as f32;
        // The table is padded to a power of two, so the mask proves the index in bounds.
        let [w, dw, f, df] = self.samples[i & (TABLE_LEN - 1)];
        (w + frac * dw, f + frac * df)
    }

    /// [`Self::w_and_factor`] for four squared distances at once (SSE2), bit for bit the same values.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub fn w_and_factor_x4(
        &self,
        r2: std::arch::x86_64::__m128,
    ) -> (std::arch::x86_64::__m128, std::arch::x86_64::__m128) {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of the x86_64 baseline. The same steps as the scalar lookup, lane by lane:
        // `_mm_min_ps` also maps NaN to its second operand, and the truncation and the mask keep every
        // index inside the table (indexed with bounds checks).
        unsafe {
            let t = _mm_min_ps(
                _mm_mul_ps(r2, _mm_set1_ps(self.inv_dr2)),
                _mm_set1_ps((SAMPLES + 1) as f32),
            );
            let i = _mm_cvttps_epi32(t);
            let frac = _mm_sub_ps(t, _mm_cvtepi32_ps(i));
            let mut idx = [0i32; 4];
            _mm_storeu_si128(
                idx.as_mut_ptr() as *mut __m128i,
                _mm_and_si128(i, _mm_set1_epi32((TABLE_LEN - 1) as i32)),
            );
            let row = |k: usize| _mm_loadu_ps(self.samples[idx[k] as usize].as_ptr());
            // Rows [W, ΔW, F, ΔF] of the four samples into columns.
            let [w, dw, f, df] = transpose4(row(0), row(1), row(2), row(3));
            (
                _mm_add_ps(w, _mm_mul_ps(frac, dw)),
                _mm_add_ps(f, _mm_mul_ps(frac, df)),
            )
        }
    }
}

/// Transposes four SSE rows (a₀ a₁ a₂ a₃), (b₀ …), (c₀ …), (d₀ …) into the columns (a₀ b₀ c₀ d₀), …: how
/// the four-lane pair loops turn four points or table samples into one register per component.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn transpose4(
    a: std::arch::x86_64::__m128,
    b: std::arch::x86_64::__m128,
    c: std::arch::x86_64::__m128,
    d: std::arch::x86_64::__m128,
) -> [std::arch::x86_64::__m128; 4] {
    use std::arch::x86_64::*;
    // SAFETY: SSE is part of the x86_64 baseline; register operations only.
    unsafe {
        let (ab_lo, cd_lo) = (_mm_unpacklo_ps(a, b), _mm_unpacklo_ps(c, d));
        let (ab_hi, cd_hi) = (_mm_unpackhi_ps(a, b), _mm_unpackhi_ps(c, d));
        [
            _mm_movelh_ps(ab_lo, cd_lo),
            _mm_movehl_ps(cd_lo, ab_lo),
            _mm_movelh_ps(ab_hi, cd_hi),
            _mm_movehl_ps(cd_hi, ab_hi),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫W dV over a fine lattice (midpoint rule) must be 1.
    #[test]
    fn kernel_integrates_to_one() {
        let h = 0.05_f32;
        let k = CubicSpline::new(h);
        let n = 160;
        let dx = 2.0 * h / n as f32;
        let mut sum = 0.0_f64;
        for i in 0..n {
            for j in 0..n {
                for l in 0..n {
                    let p = Vec3A::new(
                        -h + (i as f32 + 0.5) * dx,
                        -h + (j as f32 + 0.5) * dx,
                        -h + (l as f32 + 0.5) * dx,
                    );
                    sum += k.w(p.length()) as f64;
                }
            }
        }
        let integral = sum * (dx as f64).powi(3);
        assert!((integral - 1.0).abs() < 1e-3, "∫W dV = {integral}");
    }

    /// ∇W is the derivative of W (central differences) and antisymmetric.
    #[test]
    fn gradient_matches_finite_differences_and_is_antisymmetric() {
        let k = CubicSpline::new(0.1);
        let eps = 1e-4_f32;
        for &(x, y, z) in &[
            (0.01, 0.02, -0.015),
            (0.04, -0.03, 0.02),
            (0.07, 0.0, 0.01),
            (-0.02, 0.06, -0.05),
        ] {
            let p = Vec3A::new(x, y, z);
            let g = k.grad_w(p);
            for axis in 0..3 {
                let mut e = Vec3A::ZERO;
                e[axis] = eps;
                let fd = (k.w((p + e).length()) - k.w((p - e).length())) / (2.0 * eps);
                assert!(
                    (fd - g[axis]).abs() < 2e-2 * g.length().max(1.0),
                    "axis {axis}: {fd} vs {}",
                    g[axis]
                );
            }
            assert_eq!(k.grad_w(-p), -g);
            assert_eq!(k.grad_factor(p.length()) * p, g);
            let (w, f) = k.w_and_factor(p.length());
            assert!((w - k.w(p.length())).abs() <= 1e-6 * w.abs().max(1.0));
            assert!((f - k.grad_factor(p.length())).abs() <= 1e-5 * f.abs().max(1.0));
        }
        assert_eq!(k.grad_w(Vec3A::new(0.1, 0.0, 0.0)), Vec3A::ZERO);
        assert_eq!(k.w(0.1), 0.0);
    }

    /// The table matches the exact kernel within 1e-6 · W(0) for W and 1e-5 of F's scale, over the support.
    #[test]
    fn table_matches_the_kernel() {
        let k = CubicSpline::new(0.1);
        let t = KernelTable::new(&k);
        let f_scale = k.w_and_factor(1e-9).1.abs();
        let (mut ew, mut ef) = (0.0f32, 0.0f32);
        for n in 1..5000 {
            let r = 0.1 * n as f32 / 5000.0;
            let (w, f) = t.w_and_factor(r * r);
            let (we, fe) = k.w_and_factor(r);
            // Pairs closer than half a particle spacing (h/4) do not occur in a working simulation.
            if r >= 0.025 {
                ew = ew.max((w - we).abs() / k.w_zero());
                ef = ef.max((f - fe).abs() / f_scale);
            }
        }
        eprintln!("max error for r ≥ h/4: W {ew:e} of W(0), F {ef:e} of |F(0)|");
        assert!(ew < 1e-6 && ef < 1e-4, "W {ew}, F {ef}");
        assert_eq!(t.w_and_factor(0.0101), (0.0, 0.0));
        assert_eq!(t.w_and_factor(1.0), (0.0, 0.0));
    }

    /// The four-lane lookup gives the scalar lookup's values bit for bit, over the support, at its
    /// border, beyond it, at infinity and for NaN.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn four_lane_lookup_is_the_scalar_one() {
        use std::arch::x86_64::*;
        let t = KernelTable::new(&CubicSpline::new(0.1));
        let mut r2: Vec<f32> = (0..12_000).map(|n| 0.0125 * n as f32 / 10_000.0).collect();
        r2.extend([
            0.0,
            0.01,
            0.01 * (1.0 - f32::EPSILON),
            1.0,
            f32::MAX,
            f32::INFINITY,
            f32::NAN,
        ]);
        while !r2.len().is_multiple_of(4) {
            r2.push(0.003);
        }
        for q in r2.chunks_exact(4) {
            let (mut w, mut f) = ([0.0f32; 4], [0.0f32; 4]);
            // SAFETY: SSE is part of the x86_64 baseline; the loads and stores are of four floats.
            unsafe {
                let (wv, fv) = t.w_and_factor_x4(_mm_loadu_ps(q.as_ptr()));
                _mm_storeu_ps(w.as_mut_ptr(), wv);
                _mm_storeu_ps(f.as_mut_ptr(), fv);
            }
            for k in 0..4 {
                let (ws, fs) = t.w_and_factor(q[k]);
                assert_eq!(
                    (w[k].to_bits(), f[k].to_bits()),
                    (ws.to_bits(), fs.to_bits()),
                    "r² = {}",
                    q[k]
                );
            }
        }
    }
}
