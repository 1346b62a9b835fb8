//! The cubic spline kernel (Monaghan 1992) in the normalisation SPlisHSPlasH uses, with support radius `h`
//! (DESIGN.md: h = 4r). `W` is Eq. 5/6's smoothing kernel, `grad_w` its gradient ∇_i W_ij.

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
}
