//! Poisson-disk sampling of a mesh surface (the paper's PDS for static boundaries): dense random
//! candidates spread over the triangles by area, visited in random order, each kept unless a kept sample
//! lies closer than the disk distance (dart throwing, accelerated by a hash grid of cells one distance
//! wide). A seeded ChaCha8 stream drives every random choice, so the same mesh, distance and seed give
//! the same samples, bit for bit, on any machine and thread count.
//!
//! With enough candidates the result is maximal in practice: every surface point lies within about one
//! distance of a sample, and no two samples are closer than the distance.

use super::mesh::Mesh;
use glam::{DVec3, Vec3};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;

/// Candidates per disk-distance² of surface: enough that the candidates leave no uncovered gap wider
/// than a small fraction of the distance (the coverage test samples the surface far finer).
pub const CANDIDATES_PER_AREA: f64 = 40.0;

/// The seed the scene's boundaries use.
pub const SEED: u64 = 0x6879_7370_6870_6473; // "hysphpds"

/// Uniform in [0, 1) from 53 random bits.
fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform below `n` (n ≥ 1), without modulo bias worth the name for the sizes used here.
fn below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((uniform(rng) * n as f64) as usize).min(n - 1)
}

/// Random points on the surface, uniform by area: each triangle gets its expected share, the fraction
/// drawn at random, and points uniform inside it. Returned in random order.
fn candidates(mesh: &Mesh, per_area: f64, rng: &mut ChaCha8Rng) -> Vec<DVec3> {
    let mut out = Vec::new();
    for &t in &mesh.triangles {
        let [a, b, c] = mesh.corners(t);
        let expected = mesh.triangle_area(t) * per_area;
        let n = expected.floor() as usize + (uniform(rng) < expected.fract()) as usize;
        for _ in 0..n {
            // Uniform on the triangle: fold the unit square onto it.
            let (mut u, mut v) = (uniform(rng), uniform(rng));
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            out.push(a + u * (b - a) + v * (c - a));
        }
    }
    // Fisher–Yates, so the dart throwing does not sweep the triangles in file order.
    for i in (1..out.len()).rev() {
        out.swap(i, below(rng, i + 1));
    }
    out
}

/// Poisson-disk samples on the surface of `mesh`, no two closer than `distance` (m).
pub fn poisson_disk(mesh: &Mesh, distance: f64, seed: u64) -> Vec<Vec3> {
    assert!(distance > 0.0 && distance.is_finite());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cands = candidates(mesh, CANDIDATES_PER_AREA / (distance * distance), &mut rng);
    let cell = |p: DVec3| (p / distance).floor().as_ivec3().to_array();
    // Lookups only; nothing is read out of the map in its own order.
    let mut grid: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
    let mut kept: Vec<DVec3> = Vec::new();
    let d2 = distance * distance;
    for p in cands {
        let c = cell(p);
        let mut free = true;
        'scan: for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if let Some(ids) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) {
                        if ids
                            .iter()
                            .any(|&i| (kept[i as usize] - p).length_squared() < d2)
                        {
                            free = false;
                            break 'scan;
                        }
                    }
                }
            }
        }
        if free {
            grid.entry(c).or_default().push(kept.len() as u32);
            kept.push(p);
        }
    }
    kept.into_iter().map(|p| p.as_vec3()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(side: f32) -> Mesh {
        Mesh::new(
            vec![
                glam::Vec3A::ZERO,
                glam::Vec3A::new(side, 0.0, 0.0),
                glam::Vec3A::new(side, side, 0.0),
                glam::Vec3A::new(0.0, side, 0.0),
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn samples_keep_their_distance_and_cover_a_square() {
        let d = 0.05;
        let s = poisson_disk(&square(1.0), d, 7);
        for (i, a) in s.iter().enumerate() {
            for b in &s[i + 1..] {
                assert!((*a - *b).length() as f64 >= d * 0.999);
            }
        }
        // Maximal in practice: every point of a fine grid has a sample within 1.5 d (in fact within d).
        let mut worst = 0.0f32;
        for i in 0..=100 {
            for j in 0..=100 {
                let p = Vec3::new(i as f32 / 100.0, j as f32 / 100.0, 0.0);
                let near = s.iter().map(|q| (*q - p).length()).fold(f32::MAX, f32::min);
                worst = worst.max(near);
            }
        }
        assert!(worst < 1.5 * d as f32, "a point {worst} m from any sample");
        // The density of a maximal disk sampling: about 0.7 samples per d².
        let per = s.len() as f64 * d * d;
        assert!((0.55..0.9).contains(&per), "{per} samples per d²");
    }

    #[test]
    fn same_seed_same_samples() {
        let a = poisson_disk(&square(0.5), 0.03, 1);
        assert_eq!(a, poisson_disk(&square(0.5), 0.03, 1));
        assert_ne!(a, poisson_disk(&square(0.5), 0.03, 2));
    }
}
