//! The meshes of `assets/meshes/`, generated here so they can be regenerated (`hysph assets`): a
//! lighthouse, a hemisphere, a Wigley ship hull and a spar buoy. Each is closed with outward normals
//! (unit-tested with [`check_closed`]), y up, standing on y = 0, in metres at the size a scene uses with
//! scale 1. The round ones are surfaces of revolution of a profile about the y axis.

use super::mesh::{check_closed, Mesh};
use glam::Vec3A;
use std::f64::consts::{FRAC_PI_2, TAU};

/// Segments around the axis of the surfaces of revolution.
const SEGMENTS: usize = 64;

/// The surface of revolution of `profile` (radius, height) pairs, from the bottom pole (radius 0) to the
/// top pole (radius 0), about the y axis. Points of equal height make flat annuli (steps and ledges).
pub fn lathe(profile: &[(f64, f64)], segments: usize) -> Mesh {
    assert!(profile.len() >= 3 && profile[0].0 == 0.0 && profile[profile.len() - 1].0 == 0.0);
    let mut m = Mesh::default();
    for &(r, y) in profile {
        for s in 0..segments {
            let a = TAU * s as f64 / segments as f64;
            m.vertices.push(Vec3A::new(
                (r * a.cos()) as f32,
                y as f32,
                (r * a.sin()) as f32,
            ));
        }
    }
    let at = |k: usize, s: usize| (k * segments + s % segments) as u32;
    for k in 0..profile.len() - 1 {
        for s in 0..segments {
            // Outward: the profile runs bottom to top with the solid on its inner side.
            let (a, b, c, d) = (at(k, s), at(k, s + 1), at(k + 1, s + 1), at(k + 1, s));
            m.triangles.push([a, d, c]);
            m.triangles.push([a, c, b]);
        }
    }
    finish(m)
}

/// Welds coincident vertices (the poles, seams where a radius is 0) and drops the triangles that
/// collapsed there.
fn finish(m: Mesh) -> Mesh {
    m.welded().without_degenerate().0
}

/// A lighthouse 1 m tall: a round plinth, a tapered tower, a gallery ledge, the lantern room and a
/// conical roof.
pub fn lighthouse() -> Mesh {
    lathe(
        &[
            (0.0, 0.0),
            (0.22, 0.0),
            (0.22, 0.10), // plinth
            (0.15, 0.10),
            (0.10, 0.70), // tapered tower
            (0.15, 0.70),
            (0.15, 0.745), // gallery
            (0.08, 0.745),
            (0.08, 0.88), // lantern
            (0.11, 0.88),
            (0.11, 0.90), // roof eave
            (0.0, 1.0),
        ],
        SEGMENTS,
    )
}

/// A hemisphere of radius 1 m, flat side down.
pub fn hemisphere() -> Mesh {
    let rings = 24;
    let mut profile = vec![(0.0, 0.0), (0.5, 0.0)];
    profile.extend((0..rings).map(|i| {
        let a = FRAC_PI_2 * i as f64 / rings as f64;
        (a.cos(), a.sin())
    }));
    profile.push((0.0, 1.0));
    lathe(&profile, SEGMENTS)
}

/// A spar buoy 1.2 m tall: a slender ballasted spar, a float collar at the waterline, a mast and a
/// conical topmark.
pub fn spar_buoy() -> Mesh {
    lathe(
        &[
            (0.0, 0.0),
            (0.05, 0.0),
            (0.05, 0.55), // spar
            (0.13, 0.55),
            (0.13, 0.75), // float collar
            (0.035, 0.75),
            (0.035, 1.05), // mast
            (0.07, 1.05),
            (0.0, 1.2), // topmark
        ],
        SEGMENTS,
    )
}

/// Wigley's parabolic hull, the standard analytic hull of ship hydrodynamics: length L = 1 m along x
/// (bow at −x), beam B = 0.1 m along z, draught T = 0.0625 m (L/B = 10, B/T = 1.6), with the half
/// breadth z = B/2 (1 − ξ²)(1 − ζ²), ξ = 2x/L, ζ = (T − y)/T, below the waterline y = T and straight
/// sides above it up to a flat deck at y = 0.1 m. The keel lies on y = 0.
pub fn wigley_hull() -> Mesh {
    let (l, b, t, deck) = (1.0f64, 0.1f64, 0.0625f64, 0.1f64);
    let (nx, ny) = (64usize, 16usize);
    let half = |xi: f64, y: f64| {
        let zeta = ((t - y) / t).max(0.0);
        0.5 * b * (1.0 - xi * xi) * (1.0 - zeta * zeta)
    };
    let mut m = Mesh::default();
    // Port (+z) then starboard (−z) side, each on an (nx + 1) × (ny + 1) grid of stations and heights.
    for side in [1.0, -1.0] {
        for j in 0..=ny {
            // Heights bunched towards the keel, where the sections curve most.
            let y = deck * (j as f64 / ny as f64).powf(1.5);
            for i in 0..=nx {
                let xi = -1.0 + 2.0 * i as f64 / nx as f64;
                m.vertices.push(Vec3A::new(
                    (0.5 * l * xi) as f32,
                    y as f32,
                    (side * half(xi, y)) as f32,
                ));
            }
        }
    }
    let at = |side: usize, i: usize, j: usize| ((side * (ny + 1) + j) * (nx + 1) + i) as u32;
    // Grid points on the centre plane (keel, stem, stern), shared by both sides.
    let central = |i: usize, j: usize| j == 0 || i == 0 || i == nx;
    for j in 0..ny {
        for i in 0..nx {
            // Split each quad along a diagonal that leaves no triangle wholly on the centre plane (it would
            // be the same triangle on both sides).
            let flip = central(i, j) && central(i + 1, j) && central(i + 1, j + 1);
            for s in 0..2 {
                let (a, b, c, d) = (
                    at(s, i, j),
                    at(s, i + 1, j),
                    at(s, i + 1, j + 1),
                    at(s, i, j + 1),
                );
                let (t0, t1) = if flip {
                    ([a, b, d], [b, c, d])
                } else {
                    ([a, b, c], [a, c, d])
                };
                for t in [t0, t1] {
                    // The starboard side is the mirror image: reversed winding.
                    m.triangles
                        .push(if s == 0 { t } else { [t[0], t[2], t[1]] });
                }
            }
        }
    }
    for i in 0..nx {
        let (p0, p1, s0, s1) = (
            at(0, i, ny),
            at(0, i + 1, ny),
            at(1, i, ny),
            at(1, i + 1, ny),
        );
        m.triangles.push([p0, p1, s0]);
        m.triangles.push([p1, s1, s0]);
    }
    finish(m)
}

/// Every asset: file stem, mesh, one line about it.
pub fn all() -> Vec<(&'static str, Mesh, &'static str)> {
    vec![
        (
            "lighthouse",
            lighthouse(),
            "lighthouse, 1 m tall: plinth, tapered tower, gallery, lantern, roof",
        ),
        (
            "hemisphere",
            hemisphere(),
            "hemisphere of radius 1 m, flat side down",
        ),
        (
            "wigley_hull",
            wigley_hull(),
            "Wigley hull L = 1 m, B = 0.1 m, T = 0.0625 m, deck at 0.1 m; bow at -x",
        ),
        (
            "spar_buoy",
            spar_buoy(),
            "spar buoy 1.2 m tall: spar, float collar, mast, topmark",
        ),
    ]
}

/// Every asset as the OBJ file `hysph assets` writes: file name, mesh and the header comment (what it is,
/// how it was made, its size).
pub fn files() -> Vec<(String, Mesh, String)> {
    all()
        .into_iter()
        .map(|(stem, mesh, about)| {
            debug_assert_eq!(check_closed(&mesh), Ok(()));
            let comment = format!(
                "{about}\nGenerated by `hysph assets` (src/geometry/assets.rs); y up, metres, outward normals.\n\
                 {} vertices, {} triangles",
                mesh.vertices.len(),
                mesh.triangles.len()
            );
            (format!("{stem}.obj"), mesh, comment)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::obj;
    use std::path::Path;

    #[test]
    fn every_asset_is_closed_and_outward() {
        for (stem, mesh, _) in all() {
            assert_eq!(check_closed(&mesh), Ok(()), "{stem}");
            let (lo, _) = mesh.bounds();
            assert!(lo.y.abs() < 1e-6, "{stem} stands on y = 0");
        }
    }

    #[test]
    fn volumes_are_the_analytic_ones() {
        let v = hemisphere().signed_volume();
        let exact = 2.0 / 3.0 * std::f64::consts::PI;
        assert!((v / exact - 1.0).abs() < 0.01, "hemisphere {v} vs {exact}");
        // Wigley: ∫∫ 2 z dx dy below the waterline = L B T (2/3)(2/3), plus straight sides above.
        let (l, b, t, deck) = (1.0, 0.1, 0.0625, 0.1);
        let exact = l * b * t * 4.0 / 9.0 + l * b * (2.0 / 3.0) * (deck - t);
        let v = wigley_hull().signed_volume();
        assert!((v / exact - 1.0).abs() < 0.01, "hull {v} vs {exact}");
    }

    #[test]
    fn the_committed_assets_are_what_the_code_makes() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes");
        for (name, mesh, comment) in files() {
            let committed = std::fs::read(dir.join(&name))
                .unwrap_or_else(|_| panic!("assets/meshes/{name} missing: run `hysph assets`"));
            let mut made = Vec::new();
            obj::write(&mut made, &mesh, &comment).unwrap();
            assert_eq!(
                committed, made,
                "assets/meshes/{name} differs from what `hysph assets` writes"
            );
        }
    }
}
