//! Anisotropic kernels after Yu & Turk 2013, "Reconstructing surfaces of particle-based fluids using
//! anisotropic kernels": each particle's kernel is stretched along the principal axes of its neighbourhood,
//! so that particles on a flat surface become discs that merge into a flat face and particles of a thin
//! sheet become discs that keep the sheet whole, while lone (spray) particles stay round.
//!
//! For particle i, over the neighbours j within the radius R with weights w_ij = 1 − (|x_ij|/R)³ (Eq. 11):
//! - the weighted mean x_i^w = Σ w_ij x_j / Σ w_ij (Eq. 10) and covariance
//!   C_i = Σ w_ij (x_j − x_i^w)(x_j − x_i^w)ᵀ / Σ w_ij (Eq. 13), with eigenvalues σ₁ ≥ σ₂ ≥ σ₃;
//! - with at least N_ε neighbours, Σ̃ = k_s diag(σ₁, max(σ₂, σ₁/k_r), max(σ₃, σ₁/k_r)), else Σ̃ = k_n I
//!   (Eq. 15), and the kernel's support is the ellipsoid of semi-axes h Σ̃_kk along the eigenvectors
//!   (G = h⁻¹ R Σ̃⁻¹ Rᵀ, Eq. 16);
//! - k_s: where the paper fixes it so that ‖k_s C‖ ≈ 1, we take the k_s that keeps det Σ̃ = 1, so every
//!   stretched kernel has the isotropic kernel's volume and peak. With the paper's scaling (k_s = 1/(0.15 R²),
//!   the per-axis weighted variance of a filled ball), the top layer of a still pool becomes discs
//!   0.31 h thick, at our support h = 4r thinner than the layer spacing 2r: the field dips below the iso
//!   value between the top layer and the next, and the mesh splits (100 components and a height spread of
//!   0.46 r on the still pool, against 1 and 0.07 r volume-preserving);
//! - the kernel is centred at the Laplacian-smoothed x̄_i = (1 − λ) x_i + λ x_i^w (Eq. 6).
//!
//! Sums run over neighbours in [`Grid`] order, and the eigen-decomposition (nalgebra's symmetric QR) is a
//! pure function of its input: the same particles give the same kernels on any thread count.

use super::grid::Grid;
use super::kernels::Kernels;
use glam::{Mat3A, Vec3A};
use rayon::prelude::*;

/// The constants of Yu & Turk's kernels.
#[derive(Clone, Copy, Debug)]
pub struct Anisotropy {
    /// R, the neighbourhood of the covariance, m.
    pub radius: f32,
    /// k_r, the largest ratio of a kernel's longest to its shortest axis.
    pub max_ratio: f32,
    /// N_ε: fewer neighbours than this and the kernel is the round one of k_n.
    pub min_neighbours: u32,
    /// k_n, the support of a sparse particle's round kernel as a fraction of h.
    pub sparse_scale: f32,
    /// λ of the centre smoothing, 0 (centres at the particles) to 1 (at the weighted means).
    pub centre_smoothing: f32,
}

/// The anisotropic kernels (base support `h`, particle volume `volume`) of particles at `x`.
pub fn kernels(x: &[Vec3A], h: f32, volume: f32, a: &Anisotropy) -> Kernels {
    let grid = Grid::new(x, a.radius);
    let inv_r = 1.0 / a.radius;
    let each: Vec<(Vec3A, Mat3A, Vec3A)> = x
        .par_iter()
        .map(|&p| {
            let (mut sw, mut count) = (0.0f64, 0u32);
            let mut first = nalgebra::Vector3::<f64>::zeros();
            let mut second = nalgebra::Matrix3::<f64>::zeros();
            grid.for_each_within(x, p, a.radius, |_, d, d2| {
                let q = d2.sqrt() * inv_r;
                let w = (1.0 - q * q * q) as f64;
                let d = nalgebra::Vector3::new(d.x as f64, d.y as f64, d.z as f64);
                sw += w;
                first += w * d;
                second += w * d * d.transpose();
                count += (d2 > 0.0) as u32;
            });
            let mean = first / sw;
            let centre =
                p + a.centre_smoothing * Vec3A::new(mean.x as f32, mean.y as f32, mean.z as f32);
            if count < a.min_neighbours {
                return (centre, Mat3A::IDENTITY, Vec3A::splat(a.sparse_scale * h));
            }
            let covariance = second / sw - mean * mean.transpose();
            let eig = nalgebra::SymmetricEigen::new(covariance);
            let mut order = [0usize, 1, 2];
            order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
            let s1 = eig.eigenvalues[order[0]];
            if s1.is_nan() || s1 <= 0.0 {
                // All neighbours in one point: nothing to orient by.
                return (centre, Mat3A::IDENTITY, Vec3A::splat(a.sparse_scale * h));
            }
            let axis = |k: usize| {
                let v = eig.eigenvectors.column(order[k]);
                Vec3A::new(v.x as f32, v.y as f32, v.z as f32).normalize()
            };
            // A right-handed, orthonormal frame (the third axis from the first two).
            let (e1, e2) = (axis(0), axis(1));
            let e2 = (e2 - e1 * e1.dot(e2)).normalize();
            let axes = Mat3A::from_cols(e1, e2, e1.cross(e2));
            let stretch = |k: usize| eig.eigenvalues[order[k]].max(s1 / a.max_ratio as f64) as f32;
            let sigma = Vec3A::new(stretch(0), stretch(1), stretch(2));
            // Volume-preserving: the semi-axes h σ_k / (σ₁σ₂σ₃)^⅓, so det G is the isotropic kernel's.
            let radii = sigma / (sigma.x * sigma.y * sigma.z).cbrt();
            (centre, axes, radii * h)
        })
        .collect();
    let mut k = Kernels::default();
    for (centre, axes, radii) in each {
        k.push(centre, axes, radii, volume);
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(r: f32) -> Anisotropy {
        Anisotropy {
            radius: 8.0 * r,
            max_ratio: 4.0,
            min_neighbours: 25,
            sparse_scale: 0.5,
            centre_smoothing: 0.0,
        }
    }

    /// A lone particle keeps a round kernel of k_n h; a particle on the flat top of a lattice block gets a
    /// disc (short axis vertical, at most k_r times shorter than the long ones); one in the middle of a
    /// plane sheet a flatter disc; one deep inside about the isotropic kernel.
    #[test]
    fn kernels_follow_the_neighbourhood() {
        let r = 0.01f32;
        let d = 2.0 * r;
        let h = 4.0 * r;
        let mut block = Vec::new();
        for k in 0..16 {
            for j in 0..16 {
                for i in 0..16 {
                    block.push(Vec3A::new(i as f32, j as f32, k as f32) * d);
                }
            }
        }
        let lone = block.len();
        block.push(Vec3A::new(10.0, 10.0, 10.0));
        let k = kernels(&block, h, d * d * d, &settings(r));
        let radii_of = |j: usize| {
            // The form's eigenvalues are 1/a_k²: read the semi-axes back along x, y, z.
            let f = k.forms[j];
            Vec3A::new(f[0], f[1], f[2]).recip().powf(0.5)
        };
        let lone_r = radii_of(lone);
        assert!((lone_r - Vec3A::splat(0.5 * h)).abs().max_element() < 1e-6 * h);
        let centre = 16 * 16 * 8 + 16 * 8 + 8;
        let deep = radii_of(centre);
        eprintln!("deep radii {:?} h", deep / h);
        assert!((deep / h - 1.0).abs().max_element() < 0.1, "{deep:?}");
        let top = 16 * 16 * 8 + 16 * 15 + 8;
        let t = radii_of(top) / h;
        eprintln!("top radii {t:?} h");
        assert!(t.y < 0.5 * t.x && t.y < 0.5 * t.z, "{t:?}");
        assert!(t.y >= t.x.max(t.z) / 4.0 * 0.999, "{t:?}");
        // A sheet: one layer.
        let sheet: Vec<Vec3A> = block.iter().filter(|p| p.y == 0.0).copied().collect();
        let ks = kernels(&sheet, h, d * d * d, &settings(r));
        let f = ks.forms[16 * 8 + 8];
        let s = Vec3A::new(f[0], f[1], f[2]).recip().powf(0.5) / h;
        eprintln!("sheet radii {s:?} h");
        assert!((s.y - s.x / 4.0).abs() < 1e-3 && s.x > 1.0, "{s:?}");
    }
}
