//! The particles' kernels, shared by the colour field φ(x) = Σ_j V_j W_j(x) and everything interpolated
//! with it (vertex velocities, the VDB grids): particle j's cubic spline P(q) = 2(1 − q)₊³ − 8(½ − q)₊³
//! (the SPH core's kernel, q = 1 at the edge of the support) around a centre c_j, with
//! q = ‖G_j (x − c_j)‖ for a symmetric matrix G_j: W_j(x) = (8/π) det(G_j) P(q) (Yu & Turk 2013, Eq. 9),
//! which integrates to 1 for any G_j. Isotropic kernels have G = I/h (support h); the anisotropic ones of
//! [`super::anisotropy`] stretch G along the principal axes of each particle's neighbourhood.
//!
//! Stored per particle: the quadratic form A = GᵀG (so q² = dᵀ A d), the factor k = V (8/π) det G and the
//! half-widths of the support's bounding box, from which the grids find the points a kernel reaches.

use glam::{Mat3A, Vec3A};

/// One kernel per particle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Kernels {
    /// c_j, m.
    pub centres: Vec<Vec3A>,
    /// A_j = G_jᵀ G_j as (xx, yy, zz, xy, xz, yz), 1/m².
    pub forms: Vec<[f32; 6]>,
    /// k_j = V_j (8/π) det G_j, so that V_j W_j(x) = k_j P(q).
    pub scales: Vec<f32>,
    /// Half-widths of the box around c_j that holds the support, m.
    pub extents: Vec<Vec3A>,
}

impl Kernels {
    /// Spheres of support `h` at `x`, each of volume `volume`.
    pub fn isotropic(x: &[Vec3A], h: f32, volume: f32) -> Self {
        let a = 1.0 / (h * h);
        let n = x.len();
        Self {
            centres: x.to_vec(),
            forms: vec![[a, a, a, 0.0, 0.0, 0.0]; n],
            scales: vec![volume * 8.0 / (std::f32::consts::PI * h * h * h); n],
            extents: vec![Vec3A::splat(h); n],
        }
    }

    /// Appends the ellipsoid centred at `centre` whose support has semi-axes `radii` (m) along the
    /// orthonormal columns of `axes`, for a particle of volume `volume`.
    pub fn push(&mut self, centre: Vec3A, axes: Mat3A, radii: Vec3A, volume: f32) {
        // A = R diag(1/a_k²) Rᵀ, and the box half-width along axis m is √(Σ_k R_mk² a_k²).
        let inv2 = (radii * radii).recip();
        let mut a = [0.0f32; 6];
        let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
        for (slot, &(m, n)) in pairs.iter().enumerate() {
            a[slot] = (0..3)
                .map(|k| axes.col(k)[m] * axes.col(k)[n] * inv2[k])
                .sum();
        }
        let extent = Vec3A::from_array(std::array::from_fn(|m| {
            (0..3)
                .map(|k| (axes.col(k)[m] * radii[k]).powi(2))
                .sum::<f32>()
                .sqrt()
        }));
        self.centres.push(centre);
        self.forms.push(a);
        self.scales
            .push(volume * 8.0 / (std::f32::consts::PI * radii.x * radii.y * radii.z));
        self.extents.push(extent);
    }

    pub fn len(&self) -> usize {
        self.centres.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// The largest half-width of any support, m (0 for none).
    pub fn reach(&self) -> f32 {
        self.extents
            .iter()
            .fold(0.0f32, |m, e| m.max(e.max_element()))
    }

    /// q² = dᵀ A_j d for the offset d = x − c_j.
    #[inline(always)]
    pub fn q2(&self, j: usize, d: Vec3A) -> f32 {
        let a = &self.forms[j];
        a[0] * d.x * d.x
            + a[1] * d.y * d.y
            + a[2] * d.z * d.z
            + 2.0 * (a[3] * d.x * d.y + a[4] * d.x * d.z + a[5] * d.y * d.z)
    }

    /// V_j W_j(x) at the offset d = x − c_j.
    #[inline]
    pub fn weight(&self, j: usize, d: Vec3A) -> f32 {
        self.scales[j] * spline(self.q2(j, d).max(0.0).sqrt())
    }

    /// A_j d, the direction of ∇q (∇q = A d / q).
    #[inline(always)]
    pub fn form_times(&self, j: usize, d: Vec3A) -> Vec3A {
        let a = &self.forms[j];
        Vec3A::new(
            a[0] * d.x + a[3] * d.y + a[4] * d.z,
            a[3] * d.x + a[1] * d.y + a[5] * d.z,
            a[4] * d.x + a[5] * d.y + a[2] * d.z,
        )
    }
}

/// P(q) = 2(1 − q)₊³ − 8(½ − q)₊³, branch-free so loops over it vectorise; P(0) = 1.
#[inline(always)]
pub fn spline(q: f32) -> f32 {
    let (a, b) = (positive(1.0 - q), positive(0.5 - q));
    2.0 * a * a * a - 8.0 * b * b * b
}

/// P(q) and P'(q) = −6(1 − q)₊² + 24(½ − q)₊².
#[inline(always)]
pub fn spline_and_derivative(q: f32) -> (f32, f32) {
    let (a, b) = (positive(1.0 - q), positive(0.5 - q));
    (
        2.0 * a * a * a - 8.0 * b * b * b,
        24.0 * b * b - 6.0 * a * a,
    )
}

/// max(x, 0) without f32::max's NaN rule, so the loop vectorises (x is never NaN here).
#[inline(always)]
fn positive(x: f32) -> f32 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kernel integrates to its particle's volume, stretched or not, and an ellipsoid's support box
    /// holds its support.
    #[test]
    fn kernels_integrate_to_the_volume() {
        let mut k = Kernels::isotropic(&[Vec3A::ZERO], 0.04, 8e-6);
        let (c, s) = (0.6f32.cos(), 0.6f32.sin());
        let axes = Mat3A::from_cols(
            Vec3A::new(c, s, 0.0),
            Vec3A::new(-s, c, 0.0),
            Vec3A::new(0.0, 0.0, 1.0),
        );
        k.push(Vec3A::ZERO, axes, Vec3A::new(0.06, 0.015, 0.03), 8e-6);
        for j in 0..2 {
            let e = k.extents[j];
            let n = 80;
            let mut sum = 0.0f64;
            let mut outside = 0.0f64;
            let step = 2.2 * e / n as f32;
            for kz in 0..n {
                for ky in 0..n {
                    for kx in 0..n {
                        let d =
                            (Vec3A::new(kx as f32, ky as f32, kz as f32) + 0.5) * step - 1.1 * e;
                        let w = k.weight(j, d) as f64;
                        sum += w;
                        if (d.abs() - e).max_element() > 0.0 {
                            outside += w;
                        }
                    }
                }
            }
            let integral = sum * (step.x * step.y * step.z) as f64;
            assert!(
                (integral / 8e-6 - 1.0).abs() < 0.01,
                "kernel {j}: {integral}"
            );
            assert_eq!(outside, 0.0, "kernel {j} reaches outside its box");
        }
    }
}
