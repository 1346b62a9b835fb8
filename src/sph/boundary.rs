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

/// How walls sampled on lattices are laid out at wall spacing s (a fraction of the fluid spacing d = 2r):
/// the first layer `offset` from the plane where the fluid lattice's own wall layer would be (towards the
/// fluid), then `layers` layers s apart into the solid, each sample standing for its cell s³.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallLayout {
    pub spacing: f32,
    pub offset: f32,
    pub layers: i64,
}

impl WallLayout {
    /// The layout for fluid spacing `spacing` and wall spacing `wall` (m). At wall = spacing it is the fluid
    /// lattice continued (offset 0, ⌈h/d⌉ layers). Finer walls have no hollows the fluid lattice fits into
    /// (a wall on the fluid's own lattice holds its first layer in them), and their offset is chosen so
    /// that a fluid lattice particle one spacing from a flat wall is at ρ_0 ([`wall_offset`]). The layers
    /// reach a kernel support below a particle that came within d/2 of the lattice wall plane.
    pub fn new(kernel: &CubicSpline, spacing: f32, wall: f32) -> Self {
        let (d, s, h) = (spacing as f64, wall as f64, kernel.support() as f64);
        let offset = if (s - d).abs() <= 1e-6 * d {
            0.0
        } else {
            wall_offset(kernel, spacing, wall)
        };
        let layers = ((offset as f64 + h - 0.5 * d) / s - 1e-6)
            .ceil()
            .max((h / d - 1e-6).ceil()) as i64;
        Self {
            spacing: wall,
            offset,
            layers,
        }
    }
}

/// Σ_k W over an infinite square grid of spacing `s` in a plane at distance `y` from the particle.
fn plane_sum(kernel: &CubicSpline, y: f64, s: f64) -> f64 {
    let reach = (kernel.support() as f64 / s).ceil() as i32 + 1;
    let mut sum = 0.0;
    for i in -reach..=reach {
        for k in -reach..=reach {
            let (a, b) = (i as f64 * s, k as f64 * s);
            sum += kernel.w((a * a + b * b + y * y).sqrt() as f32) as f64;
        }
    }
    sum
}

/// The first layer's offset o of a wall at spacing s (towards the fluid from the lattice wall plane) that
/// puts a fluid lattice particle one spacing d from the plane at ρ_0 over a flat wall:
/// V Σ_{j≥0} Σ_plane(jd) W + V s³/d³ Σ_l Σ_plane(d − o + ls) W = 1, with V = [`lattice_volume`]; bisection
/// (the wall's share grows as it comes closer). ≈ 0.185 d at s = d/2 for the cubic spline at h = 4r.
pub fn wall_offset(kernel: &CubicSpline, spacing: f32, wall: f32) -> f32 {
    let (d, s, h) = (spacing as f64, wall as f64, kernel.support() as f64);
    let v = lattice_volume(kernel, spacing) as f64;
    let fluid: f64 = (0..)
        .map(|j| j as f64 * d)
        .take_while(|&y| y < h)
        .map(|y| plane_sum(kernel, y, d))
        .sum();
    let density = |o: f64| {
        let wall: f64 = (0..)
            .map(|l| d - o + l as f64 * s)
            .take_while(|&y| y < h)
            .map(|y| plane_sum(kernel, y, s))
            .sum();
        v * fluid + v * (s / d).powi(3) * wall
    };
    let (mut lo, mut hi) = (-0.5 * d, 0.5 * d);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        match density(mid) > 1.0 {
            true => hi = mid,
            false => lo = mid,
        }
    }
    (0.5 * (lo + hi)) as f32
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
    /// The lattice wall is the fluid lattice continued; a wall at half spacing sits ≈ 0.185 d towards the
    /// fluid (so its samples are not on the fluid's lattice) with 4 layers, and puts the first fluid layer
    /// at ρ_0.
    #[test]
    fn wall_layouts_put_the_first_layer_at_rest_density() {
        let d = 0.02f32;
        let kernel = CubicSpline::new(2.0 * d);
        let lattice = WallLayout::new(&kernel, d, d);
        assert_eq!((lattice.offset, lattice.layers), (0.0, 2));
        let fine = WallLayout::new(&kernel, d, 0.5 * d);
        assert_eq!(fine.layers, 4);
        assert!(
            (fine.offset / d - 0.185).abs() < 0.005,
            "{}",
            fine.offset / d
        );
        // A fluid lattice particle at d from the plane, brute force over a finite wall and half-lattice.
        let v = lattice_volume(&kernel, d) as f64;
        let mut rho = 0.0f64;
        let p = Vec3A::new(0.0, d, 0.0);
        for i in -6..=6 {
            for k in -6..=6 {
                for j in 1..6 {
                    let q = Vec3A::new(i as f32 * d, j as f32 * d, k as f32 * d);
                    rho += v * kernel.w((p - q).length()) as f64;
                }
            }
        }
        let s = fine.spacing;
        for i in -12..=12 {
            for k in -12..=12 {
                for l in 0..fine.layers {
                    let q = Vec3A::new(i as f32 * s, fine.offset - l as f32 * s, k as f32 * s);
                    rho += v * (s as f64 / d as f64).powi(3) * kernel.w((p - q).length()) as f64;
                }
            }
        }
        assert!((rho - 1.0).abs() < 1e-4, "ρ/ρ_0 = {rho}");
    }
}
