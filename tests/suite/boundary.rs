//! Boundary volumes on the scene's sampled walls (crate::sph::boundary with crate::scene::sampling).

use glam::Vec3A;
use hysph::scene::sampling::box_shell;
use hysph::scene::BoxSpec;
use hysph::sph::boundary::{lattice_volume, volumes};
use hysph::sph::kernel::CubicSpline;

/// Fluid lattice points filling a container sampled by `box_shell` are at rest density everywhere:
/// in the middle, next to a face, along an edge and in a corner.
#[test]
fn fluid_in_a_sampled_box_is_at_rest_density() {
    let d = 0.05f32;
    let kernel = CubicSpline::new(2.0 * d);
    let v = lattice_volume(&kernel, d);
    let b = BoxSpec {
        min: [0.0; 3],
        max: [0.6, 0.6, 0.6],
    };
    let (wall, cell) = box_shell(&b, d as f64, 2, true);
    let vb = volumes(v, d, &vec![cell; wall.len()]);
    let fluid: Vec<Vec3A> = (1..12)
        .flat_map(|i| {
            (1..12).flat_map(move |j| {
                (1..12).map(move |k| Vec3A::new(i as f32, j as f32, k as f32) * d)
            })
        })
        .collect();
    let density = |p: Vec3A| {
        let f: f64 = fluid
            .iter()
            .map(|q| v as f64 * kernel.w((p - *q).length()) as f64)
            .sum();
        let w: f64 = wall
            .iter()
            .zip(&vb)
            .map(|(q, &vol)| vol as f64 * kernel.w((p - *q).length()) as f64)
            .sum();
        f + w
    };
    for (what, p) in [
        ("middle", [6, 6, 6]),
        ("face", [1, 6, 6]),
        ("edge", [1, 1, 6]),
        ("corner", [1, 1, 1]),
    ] {
        let rho = density(Vec3A::new(p[0] as f32, p[1] as f32, p[2] as f32) * d);
        assert!((rho - 1.0).abs() < 1e-4, "{what}: ρ/ρ0 = {rho}");
    }
}
