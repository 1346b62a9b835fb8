//! Feature-aware mesh smoothing, after Löschner et al. 2023 ("Weighted Laplacian smoothing for surface
//! reconstruction of particle-based fluids"): the mesh is smoothed hard where the water is calm and full,
//! and left alone at splashes, sheets and crests, by per-vertex weights from the particles' neighbour
//! counts.
//!
//! - n_j: the particles within the support h of particle j (itself excluded): about 26 in the bulk, 17 in
//!   the top layer of a flat surface, 8 in a sheet one particle thick, fewer in spray.
//! - n(v) = Σ_j W(v − x_j) n_j / Σ_j W(v − x_j) at each vertex v (the isotropic cubic spline of support h);
//! - w(v) = smoothstep((n(v) − n_splash)/(n_calm − n_splash)), 0 below n_splash and 1 above n_calm;
//! - the steps x_v ← x_v + w(v) λ (x̄_v − x_v) of [`Mesh::smooth_weighted`] (x̄ the mean of the ring);
//! - then the volume the steps took from a closed mesh is given back by moving each vertex along its
//!   normal by t w(v), with t = ΔV / Σ_v w(v) A_v (A_v a third of the area around v), so the smoothing
//!   flattens without shrinking.

use super::grid::Grid;
use super::kernels::spline;
use crate::geometry::Mesh;
use glam::Vec3A;
use rayon::prelude::*;

/// Neighbour counts at which the smoothing starts (n_splash) and is full (n_calm).
#[derive(Clone, Copy, Debug)]
pub struct Weights {
    /// Kernel support h, m.
    pub support: f32,
    pub splash: f32,
    pub calm: f32,
}

/// w(v) for the vertices of `mesh` from particles at `x`.
pub fn weights(mesh: &Mesh, x: &[Vec3A], s: &Weights) -> Vec<f32> {
    let h = s.support;
    let grid = Grid::new(x, h);
    let counts: Vec<f32> = x
        .par_iter()
        .map(|&p| {
            let mut n = 0u32;
            grid.for_each_within(x, p, h, |_, _, d2| n += (d2 > 0.0) as u32);
            n as f32
        })
        .collect();
    let inv_h = 1.0 / h;
    mesh.vertices
        .par_iter()
        .map(|&v| {
            let (mut sw, mut sn) = (0.0f32, 0.0f32);
            grid.for_each_within(x, v, h, |j, _, d2| {
                let w = spline(d2.sqrt() * inv_h);
                sw += w;
                sn += w * counts[j as usize];
            });
            if sw <= 0.0 {
                return 0.0;
            }
            let t = ((sn / sw - s.splash) / (s.calm - s.splash)).clamp(0.0, 1.0);
            t * t * (3.0 - 2.0 * t)
        })
        .collect()
}

/// Smooths `mesh` by `iterations` weighted Laplacian steps of factor `lambda`, then restores its volume.
pub fn smooth(mesh: &mut Mesh, weights: &[f32], iterations: usize, lambda: f32) {
    if iterations == 0 {
        return;
    }
    let before = mesh.signed_volume();
    mesh.smooth_weighted(iterations, weights, &[lambda]);
    // Two first-order corrections bring ΔV to float precision.
    for _ in 0..2 {
        let lost = before - mesh.signed_volume();
        mesh.compute_normals();
        let moving: f64 = mesh
            .vertex_areas()
            .iter()
            .zip(weights)
            .map(|(a, &w)| a * w as f64)
            .sum();
        if moving <= 0.0 {
            return;
        }
        let t = (lost / moving) as f32;
        for ((x, n), &w) in mesh.vertices.iter_mut().zip(&mesh.normals).zip(weights) {
            *x += (t * w) * *n;
        }
    }
}
