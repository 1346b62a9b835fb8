//! Per-vertex attributes of a reconstructed surface, interpolated from the particles with the kernels of the
//! colour field ([`super::kernels`]): the velocity is the Shepard-normalised
//! v(x) = Σ_j V_j W_j(x) v_j / Σ_j V_j W_j(x), the estimate the VDB's `velocity` grid holds at voxel centres
//! ([`super::volume`]), here at the mesh's vertices.
//!
//! The kernels reaching a vertex are found in a [`Grid`] of the kernel centres with cells of the largest
//! support half-width ([`Kernels::reach`]): a kernel whose support holds x has its centre within one reach of
//! x along each axis, so in one of the 27 cells around x; a kernel whose support box does not hold x is
//! skipped before its weight is evaluated (its weight is 0: the box holds the support). Terms are summed in
//! the grid's order, vertices in parallel: the same bits on any thread count. A vertex that no kernel reaches (Σ V W = 0; not on the iso
//! surface, where Σ V W = iso > 0, only if smoothing moved a vertex out of every support) gets velocity zero.

use super::grid::Grid;
use super::kernels::Kernels;
use glam::Vec3A;
use rayon::prelude::*;

/// v(x) = Σ_j V_j W_j(x) v_j / Σ_j V_j W_j(x) at each of `points`, for particles with kernels `kernels` and
/// velocities `v` (zero where no kernel reaches).
pub fn velocities(kernels: &Kernels, v: &[Vec3A], points: &[Vec3A]) -> Vec<Vec3A> {
    assert_eq!(kernels.len(), v.len(), "one velocity per kernel");
    let reach = kernels.reach();
    if reach <= 0.0 || !reach.is_finite() {
        return vec![Vec3A::ZERO; points.len()];
    }
    let grid = Grid::new(&kernels.centres, reach);
    points
        .par_iter()
        .map(|&x| {
            let (mut weight, mut sum) = (0.0f32, Vec3A::ZERO);
            grid.for_each_near(x, |j| {
                let j = j as usize;
                let d = x - kernels.centres[j];
                if (d.abs() - kernels.extents[j]).max_element() > 0.0 {
                    return;
                }
                let w = kernels.weight(j, d);
                weight += w;
                sum += w * v[j];
            });
            if weight > 0.0 {
                sum / weight
            } else {
                Vec3A::ZERO
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::{kernels, reconstruct, Method, Parameters};

    /// Particles on a lattice of spacing 2r filling the box `lo`..`hi`.
    fn block(lo: Vec3A, hi: Vec3A, r: f32) -> Vec<Vec3A> {
        let d = 2.0 * r;
        let n = ((hi - lo) / d).floor();
        let mut x = Vec::new();
        for k in 0..=n.z as i32 {
            for j in 0..=n.y as i32 {
                for i in 0..=n.x as i32 {
                    x.push(lo + Vec3A::new(i as f32, j as f32, k as f32) * d);
                }
            }
        }
        x
    }

    const METHODS: [Method; 2] = [Method::Isotropic, Method::Anisotropic];

    /// The default surface of particles `x` (velocities `v`) with `method`'s kernels, and its vertex
    /// velocities.
    fn surface_velocities(
        x: &[Vec3A],
        v: &[Vec3A],
        r: f32,
        method: Method,
    ) -> (crate::geometry::Mesh, Vec<Vec3A>) {
        let p = Parameters {
            method,
            ..Default::default()
        };
        let mesh = reconstruct(x, r, &p);
        let u = velocities(&kernels(x, r, &p), v, &mesh.vertices);
        (mesh, u)
    }

    /// A block moving at (1, 0, 0) gives (1, 0, 0) at every vertex of its surface, within 1 % (without the
    /// normalisation the surface, where Σ V W = ½, would move at half the speed).
    #[test]
    fn a_translating_block_gives_its_velocity_at_the_vertices() {
        let r = 0.01;
        let x = block(Vec3A::new(-0.1, 0.0, 0.03), Vec3A::new(0.12, 0.1, 0.17), r);
        let v = vec![Vec3A::X; x.len()];
        for method in METHODS {
            let (mesh, u) = surface_velocities(&x, &v, r, method);
            let worst = u
                .iter()
                .map(|u| (*u - Vec3A::X).length())
                .fold(0.0, f32::max);
            eprintln!(
                "{method:?}: {} vertices, worst |v − (1, 0, 0)| = {worst}",
                u.len()
            );
            assert!(mesh.vertices.len() > 1000);
            assert!(worst < 0.01, "{method:?}: worst {worst}");
        }
    }

    /// A ball in rigid rotation v = Ω × (x − c) gives Ω × (x − c) at its surface's vertices within a few % of
    /// the largest speed |Ω| R (measured: mean 3.8 % isotropic, 3.5 % anisotropic; worst 6.0 % and 6.9 %;
    /// bounds 4.5 % and 8 %): the weighted mean of the particles reaching a vertex lies a little inside the
    /// surface, which slows the interpolated rotation there (a Shepard average reproduces constant fields
    /// exactly, linear ones only up to that offset).
    #[test]
    fn a_rotating_ball_gives_omega_cross_x_at_the_vertices() {
        let r = 0.01;
        let (c, radius) = (Vec3A::new(0.05, -0.1, 0.02), 0.2);
        let x: Vec<Vec3A> = block(Vec3A::splat(-radius), Vec3A::splat(radius), r)
            .into_iter()
            .filter(|p| p.length() < radius)
            .map(|p| p + c)
            .collect();
        let omega = Vec3A::new(0.5, 2.0, -1.0);
        let v: Vec<Vec3A> = x.iter().map(|p| omega.cross(*p - c)).collect();
        let top = omega.length() * radius;
        let mut results = Vec::new();
        for method in METHODS {
            let (mesh, u) = surface_velocities(&x, &v, r, method);
            let errors: Vec<f32> = u
                .iter()
                .zip(&mesh.vertices)
                .map(|(u, y)| (*u - omega.cross(*y - c)).length() / top)
                .collect();
            let worst = errors.iter().copied().fold(0.0, f32::max);
            let mean = errors.iter().sum::<f32>() / errors.len() as f32;
            eprintln!("{method:?}: error / |Ω|R: mean {mean}, worst {worst}");
            results.push((method, mean, worst));
        }
        for (method, mean, worst) in results {
            assert!(
                mean < 0.045 && worst < 0.08,
                "{method:?}: mean {mean}, worst {worst}"
            );
        }
    }

    /// The VDB's `velocity` grid (sampled by [`crate::surface::volume`] at voxel centres from the same
    /// kernels, as the `vdb` stage does) agrees with the vertex velocities, on a ball whose particles turn
    /// and shear (v = Ω × (x − c) + (0, 0, s sin(k x))): interpolated trilinearly to a vertex from the eight
    /// voxels around it, it differs from the vertex's velocity only by the interpolation's error, which
    /// shrinks with the voxel. In units of the largest speed (measured, median / worst): voxel r (the
    /// export's default) 0.28 % / 1.6 % isotropic, 0.42 % / 2.9 % anisotropic (the flattened kernels vary
    /// faster across the surface); voxel r/4 0.02 % / 0.10 % and 0.03 % / 0.18 %.
    #[test]
    fn the_vdb_velocity_grid_agrees_at_the_vertices() {
        use crate::surface::volume::{sample, VolumeSettings};
        use std::collections::HashMap;
        let r = 0.01;
        let (c, radius) = (Vec3A::new(0.013, 0.2, -0.04), 0.15);
        let x: Vec<Vec3A> = block(Vec3A::splat(-radius), Vec3A::splat(radius), r)
            .into_iter()
            .filter(|p| p.length() < radius)
            .map(|p| p + c)
            .collect();
        let omega = Vec3A::new(0.0, 1.5, 0.7);
        let field =
            |p: Vec3A| omega.cross(p - c) + Vec3A::new(0.0, 0.0, 0.3 * (20.0 * (p.x - c.x)).sin());
        let v: Vec<Vec3A> = x.iter().map(|p| field(*p)).collect();
        let top = v.iter().map(|v| v.length()).fold(0.0, f32::max);
        for method in METHODS {
            let p = Parameters {
                method,
                ..Default::default()
            };
            let k = kernels(&x, r, &p);
            let mesh = reconstruct(&x, r, &p);
            let at_vertices = velocities(&k, &v, &mesh.vertices);
            // (voxel, bound on the median, bound on the worst), errors / the largest speed.
            for (voxel, median_bound, worst_bound) in [(r, 0.01, 0.05), (0.25 * r, 0.001, 0.005)] {
                let s = VolumeSettings {
                    voxel_size: voxel,
                    iso: 0.5,
                    half_width: 3.0,
                    min_density: 0.01,
                };
                let grid: HashMap<[i32; 3], Vec3A> = sample(&k, &v, &s)
                    .velocity
                    .into_iter()
                    .map(|(ijk, u)| (ijk, Vec3A::from(u)))
                    .collect();
                // Every 37th vertex whose eight voxels the grid holds (φ ≥ min_density at all of them).
                let mut errors: Vec<f32> = mesh
                    .vertices
                    .iter()
                    .zip(&at_vertices)
                    .step_by(37)
                    .filter_map(|(y, u)| {
                        let g = *y / voxel;
                        let (base, t) = (g.floor(), g - g.floor());
                        let mut sum = Vec3A::ZERO;
                        for corner in 0..8 {
                            let o = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
                            let ijk = std::array::from_fn(|a| base[a] as i32 + o[a]);
                            let w: f32 = (0..3)
                                .map(|a| if o[a] == 1 { t[a] } else { 1.0 - t[a] })
                                .product();
                            sum += w * *grid.get(&ijk)?;
                        }
                        Some((sum - *u).length() / top)
                    })
                    .collect();
                errors.sort_by(f32::total_cmp);
                assert!(
                    errors.len() > 100,
                    "{method:?}: {} vertices compared",
                    errors.len()
                );
                let (median, worst) = (errors[errors.len() / 2], errors[errors.len() - 1]);
                eprintln!(
                    "{method:?}, voxel {voxel}: VDB against vertex velocity at {} vertices: median {median}, \
                     worst {worst} of the largest speed",
                    errors.len()
                );
                assert!(
                    median < median_bound && worst < worst_bound,
                    "{method:?}, voxel {voxel}: median {median}, worst {worst}"
                );
            }
        }
    }

    /// No kernel reaches a point far away: velocity zero, and no kernels at all gives zeros.
    #[test]
    fn unreached_points_get_zero() {
        let x = vec![Vec3A::ZERO, Vec3A::new(0.02, 0.0, 0.0)];
        let k = Kernels::isotropic(&x, 0.04, 8e-6);
        let v = vec![Vec3A::ONE; 2];
        let u = velocities(&k, &v, &[Vec3A::new(0.01, 0.0, 0.0), Vec3A::splat(1.0)]);
        assert!((u[0] - Vec3A::ONE).length() < 1e-6);
        assert_eq!(u[1], Vec3A::ZERO);
        assert!(velocities(&Kernels::default(), &[], &[Vec3A::ZERO]) == [Vec3A::ZERO]);
    }
}
