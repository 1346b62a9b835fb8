//! The three generation potentials of Ihmsen, Akinci, Akinci & Teschner (2012), per fluid particle, from
//! its neighbours within the kernel support h (docs/whitewater.md):
//!
//! - trapped air (eq. 3): v_diff,i = Σ_j |v_ij| (1 − v̂_ij · x̂_ij) W̃(x_ij), large where water moves
//!   into water (v_ij = v_i − v_j, x_ij = x_i − x_j);
//! - wave crest (eq. 4–6): κ_i = Σ_j κ_ij W̃(x_ij), κ_ij = 1 − n̂_i · n̂_j for the neighbours below i's
//!   tangent plane (x̂_ji · n̂_i < 0), then κ̃_i = κ_i where the surface moves along its normal
//!   (v̂_i · n̂_i ≥ 0.6) and 0 elsewhere;
//! - kinetic energy (eq. 7), here per unit mass: E_k,i = ½ |v_i|².
//!
//! W̃(x) = 1 − |x|/h (eq. 2). The normals n̂ are the outward unit normals −∇c/|∇c| of the colour field
//! c_i = Σ_j V W_ij (cubic spline, V = (2r)³), defined only at the surface: where |∇c| h is below
//! [`SURFACE_GRADIENT`] a particle has no normal, and pairs with such a particle add no curvature
//! (inside the water the normal is noise, and the paper's sum would count every interior neighbour).

use super::cells::map_by_cell;
use crate::sph::kernel::CubicSpline;
use crate::surface::grid::Grid;
use glam::Vec3A;

/// |∇c| h above which a particle is at the surface. A particle on a flat lattice surface has
/// |∇c| h ≈ 1.1 and one a layer below ≈ 0.4 (cubic spline, h = 4r; `the_normal_is_outward_at_the_surface_only`),
/// one deep inside 0.
pub const SURFACE_GRADIENT: f32 = 0.75;

/// The lowest v̂ · n̂ at which a crest counts (Ihmsen et al.'s δ_vn).
const CREST_ALIGNMENT: f32 = 0.6;

/// The raw potentials of one fluid particle (before clamping).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Potentials {
    /// v_diff, m/s.
    pub trapped_air: f32,
    /// κ̃, dimensionless.
    pub wave_crest: f32,
    /// ½ |v|², J/kg.
    pub kinetic_energy: f32,
}

/// W̃(x) = 1 − |x|/h inside the support, 0 outside (Ihmsen et al. 2012, eq. 2).
#[inline]
pub fn weight(distance: f32, h: f32) -> f32 {
    (1.0 - distance / h).max(0.0)
}

/// The outward surface normal of each particle (zero away from the surface), from the colour-field gradient.
pub fn normals(x: &[Vec3A], grid: &Grid, h: f32, volume: f32) -> Vec<Vec3A> {
    let kernel = CubicSpline::new(h);
    map_by_cell(grid, x, |i, around| {
        let xi = x[i];
        let mut grad = Vec3A::ZERO;
        around.for_each_within(x, xi, h, |_, d, d2| {
            // d = x_j − x_i, so ∇_i W(x_i − x_j) = F(r) (x_i − x_j) = −F(r) d.
            grad -= kernel.grad_factor(d2.sqrt()) * d;
        });
        let grad = volume * grad;
        if grad.length() * h < SURFACE_GRADIENT {
            Vec3A::ZERO
        } else {
            -grad.normalize()
        }
    })
}

/// The potentials of every fluid particle (positions `x`, velocities `v`, outward normals `n` from
/// [`normals`]), in particle order. Particles with ½|v|² below `min_energy` make nothing whatever their
/// other potentials (eq. 8's Φ(E_k) is 0), so only their kinetic energy is computed.
pub fn potentials(
    x: &[Vec3A],
    v: &[Vec3A],
    n: &[Vec3A],
    grid: &Grid,
    h: f32,
    min_energy: f32,
) -> Vec<Potentials> {
    map_by_cell(grid, x, |i, around| {
        let (xi, vi, ni) = (x[i], v[i], n[i]);
        let kinetic_energy = 0.5 * vi.length_squared();
        if kinetic_energy < min_energy {
            return Potentials {
                kinetic_energy,
                ..Potentials::default()
            };
        }
        let mut trapped = 0.0f32;
        let mut curvature = 0.0f32;
        let surface = ni != Vec3A::ZERO;
        around.for_each_within(x, xi, h, |j, d, d2| {
            let j = j as usize;
            if j == i {
                return;
            }
            let r = d2.sqrt();
            let w = weight(r, h);
            let x_ij = -d / r; // x̂_ij, from j to i
            let v_ij = vi - v[j];
            let speed = v_ij.length();
            if speed > 0.0 {
                trapped += speed * (1.0 - (v_ij / speed).dot(x_ij)) * w;
            }
            if surface && n[j] != Vec3A::ZERO && (-x_ij).dot(ni) < 0.0 {
                curvature += (1.0 - ni.dot(n[j])) * w;
            }
        });
        let speed = vi.length();
        let along_normal = surface && speed > 0.0 && (vi / speed).dot(ni) >= CREST_ALIGNMENT;
        Potentials {
            trapped_air: trapped,
            wave_crest: if along_normal { curvature } else { 0.0 },
            kinetic_energy,
        }
    })
}

/// Φ(I, τ_min, τ_max) = (min(I, τ_max) − min(I, τ_min)) / (τ_max − τ_min): 0 below τ_min, 1 above τ_max,
/// linear between (Ihmsen et al. 2012, eq. 1).
#[inline]
pub fn clamp(value: f32, [lo, hi]: [f32; 2]) -> f32 {
    (value.min(hi) - value.min(lo)) / (hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block of n × n × n particles on the lattice of spacing 2r, from the origin.
    fn block(n: usize, r: f32) -> Vec<Vec3A> {
        let mut x = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    x.push(2.0 * r * Vec3A::new(i as f32, j as f32, k as f32));
                }
            }
        }
        x
    }

    #[test]
    fn the_normal_is_outward_at_the_surface_only() {
        let (r, n) = (0.01f32, 12);
        let h = 4.0 * r;
        let x = block(n, r);
        let grid = Grid::new(&x, h);
        let normals = normals(&x, &grid, h, (2.0 * r).powi(3));
        let at = |i: usize, j: usize, k: usize| normals[i + n * (j + n * k)];
        // The middle of the top face points up, the middle of the −x face points along −x.
        assert!(
            (at(6, n - 1, 6) - Vec3A::Y).length() < 1e-3,
            "{}",
            at(6, n - 1, 6)
        );
        assert!((at(0, 6, 6) + Vec3A::X).length() < 1e-3, "{}", at(0, 6, 6));
        // Two layers in and deeper: no normal.
        assert_eq!(at(6, n - 3, 6), Vec3A::ZERO);
        assert_eq!(at(6, 6, 6), Vec3A::ZERO);
    }

    #[test]
    fn water_at_rest_or_in_uniform_motion_has_no_trapped_air_and_a_flat_top_no_crest() {
        let (r, n) = (0.01f32, 10);
        let h = 4.0 * r;
        let x = block(n, r);
        let grid = Grid::new(&x, h);
        let normals = normals(&x, &grid, h, (2.0 * r).powi(3));
        // Moving up, along the top face's normal: the crest criterion holds, but the top is flat.
        let v = vec![Vec3A::new(0.0, 3.0, 0.0); x.len()];
        let p = potentials(&x, &v, &normals, &grid, h, 0.0);
        let top_middle = 5 + n * ((n - 1) + n * 5);
        assert_eq!(p[top_middle].trapped_air, 0.0);
        assert!(p[top_middle].wave_crest < 1e-3, "{:?}", p[top_middle]);
        assert!((p[top_middle].kinetic_energy - 4.5).abs() < 1e-6);
        // A corner of the block is convex: its crest potential is large when it moves along its normal.
        let corner = (n - 1) + n * ((n - 1) + n * (n - 1));
        let outward = normals[corner];
        let v = vec![3.0 * outward; x.len()];
        let p = potentials(&x, &v, &normals, &grid, h, 0.0);
        assert!(p[corner].wave_crest > 0.5, "{:?}", p[corner]);
        // The same corner moving into the water: no crest.
        let v = vec![-3.0 * outward; x.len()];
        let p = potentials(&x, &v, &normals, &grid, h, 0.0);
        assert_eq!(p[corner].wave_crest, 0.0);
    }

    #[test]
    fn two_blocks_meeting_trap_air_and_parting_ones_do_not() {
        let (r, n) = (0.01f32, 6);
        let h = 4.0 * r;
        let mut x = block(n, r);
        let gap = Vec3A::new(2.0 * r * n as f32, 0.0, 0.0);
        x.extend(block(n, r).into_iter().map(|p| p + gap));
        let grid = Grid::new(&x, h);
        let normals = normals(&x, &grid, h, (2.0 * r).powi(3));
        let m = n * n * n;
        let towards: Vec<Vec3A> = (0..2 * m)
            .map(|i| if i < m { Vec3A::X } else { -Vec3A::X })
            .collect();
        let apart: Vec<Vec3A> = towards.iter().map(|v| -*v).collect();
        // A particle on the left block's face that meets the right block.
        let face = (n - 1) + n * (3 + n * 3);
        let meeting = potentials(&x, &towards, &normals, &grid, h, 0.0)[face].trapped_air;
        let parting = potentials(&x, &apart, &normals, &grid, h, 0.0)[face].trapped_air;
        assert!(meeting > 1.0, "{meeting}");
        // Parting: v_ij along x̂_ij gives 1 − v̂·x̂ = 0 for the pair straight across; oblique pairs add a little.
        assert!(parting < 0.25 * meeting, "{parting} against {meeting}");
    }

    #[test]
    fn the_clamp_is_zero_below_one_above_and_linear_between() {
        assert_eq!(clamp(1.0, [2.0, 8.0]), 0.0);
        assert_eq!(clamp(5.0, [2.0, 8.0]), 0.5);
        assert_eq!(clamp(9.0, [2.0, 8.0]), 1.0);
    }
}
