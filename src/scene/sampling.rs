//! Particle sampling of the scene's boxes: fluid blocks on a cubic lattice of spacing 2r, boundary boxes
//! (container, obstacles) on their six faces at the same spacing.

use super::{BoxSpec, Scene};
use glam::Vec3A;

/// Particles along a side of length `len` at spacing `d`: round(len/d) − 1, so a block touching a wall keeps
/// one spacing from the wall's boundary particles (SPlisHSPlasH's convention). 0 if none fits.
pub fn lattice_count(len: f64, d: f64) -> i64 {
    ((len / d).round() as i64 - 1).max(0)
}

/// Lattice positions filling the box `[min, max]`, centred in it.
fn lattice(min: [f64; 3], max: [f64; 3], d: f64) -> Vec<[f64; 3]> {
    let n: Vec<i64> = (0..3).map(|a| lattice_count(max[a] - min[a], d)).collect();
    let first: Vec<f64> = (0..3).map(|a| min[a] + 0.5 * ((max[a] - min[a]) - (n[a] - 1) as f64 * d)).collect();
    let mut out = Vec::with_capacity((n[0] * n[1] * n[2]).max(0) as usize);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                out.push([first[0] + i as f64 * d, first[1] + j as f64 * d, first[2] + k as f64 * d]);
            }
        }
    }
    out
}

fn vec3(p: [f64; 3]) -> Vec3A {
    Vec3A::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// Whether `p` lies inside `b` grown by `margin` on every side.
fn inside(b: &BoxSpec, p: [f64; 3], margin: f64) -> bool {
    (0..3).all(|a| p[a] > b.min[a] - margin && p[a] < b.max[a] + margin)
}

/// Fluid positions and velocities of every block, block by block, leaving out particles closer than one
/// spacing to an obstacle.
pub fn fluid_particles(scene: &Scene) -> (Vec<Vec3A>, Vec<Vec3A>) {
    let d = 2.0 * scene.simulation.particle_radius;
    let (mut x, mut v) = (Vec::new(), Vec::new());
    for block in &scene.fluid {
        for p in lattice(block.min, block.max, d) {
            if scene.obstacle.iter().any(|o| inside(o, p, 0.999 * d)) {
                continue;
            }
            x.push(vec3(p));
            v.push(vec3(block.velocity));
        }
    }
    (x, v)
}

/// Points on the six faces of `b`, spaced `d` apart (the spacing is adjusted per axis to fit the side exactly).
pub fn box_surface(b: &BoxSpec, d: f64) -> Vec<Vec3A> {
    let n: Vec<i64> = (0..3).map(|a| (((b.max[a] - b.min[a]) / d).round() as i64).max(1)).collect();
    let step: Vec<f64> = (0..3).map(|a| (b.max[a] - b.min[a]) / n[a] as f64).collect();
    let mut out = Vec::new();
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            let on_side = k == 0 || k == n[2] || j == 0 || j == n[1];
            let mut i = 0;
            while i <= n[0] {
                out.push(Vec3A::new(
                    (b.min[0] + i as f64 * step[0]) as f32,
                    (b.min[1] + j as f64 * step[1]) as f32,
                    (b.min[2] + k as f64 * step[2]) as f32,
                ));
                // Interior rows only need their two ends.
                i = if on_side || i == n[0] { i + 1 } else { n[0] };
            }
        }
    }
    out
}

/// Boundary particles of the container and every obstacle.
pub fn boundary_particles(scene: &Scene) -> Vec<Vec3A> {
    let d = 2.0 * scene.simulation.particle_radius;
    let mut out = box_surface(&scene.container, d);
    for o in &scene.obstacle {
        out.extend(box_surface(o, d));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dam_break_counts_match_splishsplash() {
        for (r, n) in [(1.0 / 48.0, 23), (0.0125, 39), (1.0 / 120.0, 59)] {
            assert_eq!(lattice_count(1.0, 2.0 * r), n);
            let pts = lattice([-1.95, 0.05, -0.5], [-0.95, 1.05, 0.5], 2.0 * r);
            assert_eq!(pts.len(), n as usize * n as usize * n as usize);
            assert!((pts[0][0] - (-1.95 + 2.0 * r)).abs() < 1e-9);
        }
    }

    #[test]
    fn box_surface_has_every_face_point_once() {
        let b = BoxSpec { min: [0.0, 0.0, 0.0], max: [1.0, 0.5, 0.25] };
        let pts = box_surface(&b, 0.05);
        let (nx, ny, nz) = (21usize, 11usize, 6usize);
        assert_eq!(pts.len(), nx * ny * nz - (nx - 2) * (ny - 2) * (nz - 2));
        for p in &pts {
            let on = |v: f32, lo: f32, hi: f32| (v - lo).abs() < 1e-6 || (v - hi).abs() < 1e-6;
            assert!(on(p.x, 0.0, 1.0) || on(p.y, 0.0, 0.5) || on(p.z, 0.0, 0.25), "{p} is not on a face");
        }
    }
}
