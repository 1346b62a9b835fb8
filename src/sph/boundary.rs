//! Particle volumes: the fluid particle volume V from the rest lattice, and the per-particle boundary volumes
//! V_b = ψ_b/ρ_0 of the boundary particles (Akinci et al. 2012's ψ, with V_b as below).
//!
//! Walls are sampled on the fluid lattice with ⌈h/2r⌉ layers (scene::sampling), so a wall's boundary
//! particles sit exactly where the lattice points missing from a wall-side particle's support would be.
//! Giving each the volume of the lattice cell it stands for (V_b = V · cell / (2r)³) makes a fluid lattice at
//! rest density next to flat walls, edges and corners alike. Akinci's normalisation ψ_b = ρ_0/Σ_k W_bk, meant
//! for irregularly sampled surfaces, leaves water 0.2–1 % under- or over-dense at the edges and corners of a
//! one-layer box and let falling water through it in our tests (docs/solvers.md).
//!
//! Mesh boundaries are sampled irregularly (Poisson-disk, `geometry::sampling`), with no lattice cell to
//! stand for: there each particle gets Akinci's V_b = 1/Σ_k W_bk ([`akinci_volumes`]).

use super::kernel::CubicSpline;
use glam::Vec3A;

/// Σ W over lattice points (i, j, k)·spacing with j in `layers`, as seen from the origin.
fn lattice_sum(kernel: &CubicSpline, spacing: f32, layers: std::ops::RangeInclusive<i32>) -> f64 {
    let reach = (kernel.support() / spacing).ceil() as i32 + 1;
    let mut sum = 0.0f64;
    for i in -reach..=reach {
        for j in layers.clone() {
            for k in -reach..=reach {
                let p = Vec3A::new(i as f32, j as f32, k as f32) * spacing;
                sum += kernel.w(p.length()) as f64;
            }
        }
    }
    sum
}

/// The volume that puts a particle inside a perfect lattice of spacing 2r at exactly ρ_0:
/// V = 1 / Σ_lattice W (≈ (2r)³ for the cubic spline with h = 4r).
pub fn lattice_volume(kernel: &CubicSpline, spacing: f32) -> f32 {
    let reach = (kernel.support() / spacing).ceil() as i32 + 1;
    (1.0 / lattice_sum(kernel, spacing, -reach..=reach)) as f32
}

/// The first moment m_0 = −⅓ V Σ_lattice F(r) r² of ∇W = F(r) x over the rest lattice of spacing `spacing`
/// with particle volume `volume`: 1 for the continuous kernel, about 1.02 for the cubic spline on the
/// lattice at h = 4r. Dividing a difference curl by it makes the curl of a linear field exact inside a fluid
/// at rest (the curl's lattice calibration, as V is the density's).
pub fn lattice_first_moment(kernel: &CubicSpline, spacing: f32, volume: f32) -> f32 {
    let reach = (kernel.support() / spacing).ceil() as i32 + 1;
    let mut sum = 0.0f64;
    for i in -reach..=reach {
        for j in -reach..=reach {
            for k in -reach..=reach {
                let p = Vec3A::new(i as f32, j as f32, k as f32) * spacing;
                let r = p.length();
                sum += (kernel.grad_factor(r) * r * r) as f64;
            }
        }
    }
    (-sum * volume as f64 / 3.0) as f32
}

/// V_b for boundary particles standing for lattice cells of the given volumes (m³), with fluid volume `v`
/// at lattice spacing `spacing`.
pub fn volumes(v: f32, spacing: f32, cell: &[f32]) -> Vec<f32> {
    let scale = v / (spacing * spacing * spacing);
    cell.iter().map(|c| c * scale).collect()
}

/// Akinci et al. 2012's volumes of one irregularly sampled boundary: V_b = 1 / Σ_k W_bk over the samples
/// k of the same boundary within the support, b itself included (ψ_b = ρ_0 V_b). Sums run over each
/// particle's neighbours in list order: the same on any thread count.
pub fn akinci_volumes(kernel: &CubicSpline, x: &[Vec3A]) -> Vec<f32> {
    use super::neighbours::{Csr, UniformGrid};
    use rayon::prelude::*;
    let mut grid = UniformGrid::new(kernel.support());
    grid.build(x);
    let mut lists = Csr::default();
    grid.neighbours(x, kernel.support(), true, &mut lists);
    (0..x.len())
        .into_par_iter()
        .map(|b| {
            let s: f32 = lists
                .of(b)
                .iter()
                .map(|&k| kernel.w((x[b] - x[k as usize]).length()))
                .sum();
            1.0 / (kernel.w_zero() + s)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On a flat layer of spacing d, Akinci's volume is the layer's: V_b = 1/Σ_layer W, larger than the
    /// fluid's V = 1/Σ_lattice W, and the same for every particle away from the layer's rim.
    #[test]
    fn akinci_volume_of_a_flat_layer() {
        let d = 0.05f32;
        let kernel = CubicSpline::new(2.0 * d);
        let x: Vec<Vec3A> = (0..20)
            .flat_map(|i| (0..20).map(move |k| Vec3A::new(i as f32 * d, 0.0, k as f32 * d)))
            .collect();
        let vb = akinci_volumes(&kernel, &x);
        let inner = vb[10 * 20 + 10];
        let expected = 1.0 / lattice_sum(&kernel, d, 0..=0) as f32;
        assert!(
            (inner / expected - 1.0).abs() < 1e-5,
            "{inner} vs {expected}"
        );
        assert!(inner > lattice_volume(&kernel, d));
        assert!(
            vb[0] > inner,
            "a corner has fewer neighbours, so more volume"
        );
    }
}
