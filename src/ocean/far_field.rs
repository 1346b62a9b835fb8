//! The far-field mesh: the sea's cascades summed at one time over a square around the tank, displaced
//! (x + Dx, level + η, z + Dz), with a hole over the tank's inner region.
//!
//! Vertices sit on the finest cascade's lattice in world coordinates: lattice point (i, j) (any integers)
//! is at (i Δ, j Δ), Δ = L/N of that cascade, and takes the sum of every cascade's fields there (on a
//! tile's own lattice its values, (i mod N, j mod N); elsewhere bilinear in its grid). With one cascade
//! the mesh is the periodic tile and agrees with [`super::Kinematics`] of the same tile at every lattice
//! point. A cell (i, j)–(i + 1, j + 1)
//! is two triangles, both facing +y; a cell with a corner strictly inside the hole is left out, so no
//! triangle reaches into the inner region, and vertices no triangle uses are dropped.
//!
//! Per vertex: the summed slope's normal, `foam` (1 where the Jacobian J < threshold, else 0; Tessendorf 2001
//! §4.6) and `blend`, from the undisplaced (x, z): 0 at the hole's edge rising linearly across each
//! relaxation band to 1 at the walls and beyond, blend = min(1, max(o_x/w_x, o_z/w_z)), o the distance
//! outside the hole along the axis and w the band's width on that side (a side with no band: 1 at once).

use super::cascade::sample;
use super::tile::Surface;
use crate::geometry::Mesh;
use glam::Vec3A;
use rayon::prelude::*;

/// A rectangle of the x–z plane: [min[0], max[0]] × [min[1], max[1]] (x, z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl Rect {
    /// Whether (x, z) lies strictly inside.
    pub fn contains_strictly(&self, x: f64, z: f64) -> bool {
        x > self.min[0] && x < self.max[0] && z > self.min[1] && z < self.max[1]
    }
}

/// Where the mesh goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// The centre (x, z) of the covered square (m).
    pub centre: [f64; 2],
    /// Its side (m): the lattice points within half of it of the centre (to the nearest point).
    pub extent: f64,
    /// The still water level y (m).
    pub level: f64,
    /// The hole: the tank's inner region.
    pub hole: Rect,
    /// The tank's walls: where `blend` reaches 1.
    pub walls: Rect,
}

/// The mesh and its per-vertex columns.
#[derive(Clone, Debug)]
pub struct FarField {
    pub mesh: Mesh,
    pub foam: Vec<f32>,
    pub blend: Vec<f32>,
    /// Each vertex's lattice point (i, j), world x = i L/N, z = j L/N.
    pub lattice: Vec<[i64; 2]>,
}

/// The distance-to-band ratio o/w along one axis for coordinate `v`.
fn ramp(v: f64, hole: (f64, f64), walls: (f64, f64)) -> f64 {
    let (outside, width) = if v < hole.0 {
        (hole.0 - v, hole.0 - walls.0)
    } else if v > hole.1 {
        (v - hole.1, walls.1 - hole.1)
    } else {
        return 0.0;
    };
    if width > 0.0 {
        outside / width
    } else {
        1.0
    }
}

/// `blend` at the undisplaced (x, z).
pub fn blend(x: f64, z: f64, hole: &Rect, walls: &Rect) -> f64 {
    let bx = ramp(x, (hole.min[0], hole.max[0]), (walls.min[0], walls.max[0]));
    let bz = ramp(z, (hole.min[1], hole.max[1]), (walls.min[1], walls.max[1]));
    bx.max(bz).min(1.0)
}

/// The far-field mesh of the sea whose cascades' fields are `surfaces` over `layout`, on the lattice of
/// the finest cascade's spacing, each vertex the cascades' sum there ([`sample`]); foam where
/// J < `foam_threshold`. Rows in parallel, each written in lattice order: the same bytes on any thread
/// count.
pub fn far_field(surfaces: &[Surface], layout: &Layout, foam_threshold: f64) -> FarField {
    let dx = surfaces
        .iter()
        .map(|s| s.size / s.n as f64)
        .fold(f64::INFINITY, f64::min);
    let half = layout.extent / 2.0;
    let first = [
        ((layout.centre[0] - half) / dx).round() as i64,
        ((layout.centre[1] - half) / dx).round() as i64,
    ];
    let count = (layout.extent / dx).round() as usize + 1;
    let world = |a: usize, b: usize| {
        (
            (first[0] + a as i64) as f64 * dx,
            (first[1] + b as i64) as f64 * dx,
        )
    };
    let inside = |a: usize, b: usize| {
        let (x, z) = world(a, b);
        layout.hole.contains_strictly(x, z)
    };
    let cells = count - 1;
    // kept[b * cells + a]: cell (a, b) has no corner strictly inside the hole.
    let kept: Vec<bool> = (0..cells * cells)
        .into_par_iter()
        .map(|c| {
            let (a, b) = (c % cells, c / cells);
            !(inside(a, b) || inside(a + 1, b) || inside(a, b + 1) || inside(a + 1, b + 1))
        })
        .collect();
    let cell = |a: usize, b: usize| a < cells && b < cells && kept[b * cells + a];
    let used: Vec<bool> = (0..count * count)
        .into_par_iter()
        .map(|v| {
            let (a, b) = (v % count, v / count);
            cell(a, b)
                || (a > 0 && cell(a - 1, b))
                || (b > 0 && cell(a, b - 1))
                || (a > 0 && b > 0 && cell(a - 1, b - 1))
        })
        .collect();
    // index[v]: the vertex number of lattice point v among the used ones, in lattice order.
    let mut index = vec![u32::MAX; count * count];
    let mut points = Vec::new();
    for (v, &u) in used.iter().enumerate() {
        if u {
            index[v] = points.len() as u32;
            points.push(v);
        }
    }
    let attributes: Vec<(Vec3A, Vec3A, f32, f32, [i64; 2])> = points
        .par_iter()
        .map(|&v| {
            let (a, b) = (v % count, v / count);
            let lattice = [first[0] + a as i64, first[1] + b as i64];
            let (x, z) = world(a, b);
            let p = sample(surfaces, x, z);
            let d = p.displacement;
            let position = Vec3A::new(
                (x + d[0]) as f32,
                (layout.level + p.elevation) as f32,
                (z + d[1]) as f32,
            );
            let nm = p.normal();
            let normal = Vec3A::new(nm[0] as f32, nm[1] as f32, nm[2] as f32);
            let foam = if p.jacobian() < foam_threshold {
                1.0
            } else {
                0.0
            };
            let blend = blend(x, z, &layout.hole, &layout.walls) as f32;
            (position, normal, foam, blend, lattice)
        })
        .collect();
    let triangles: Vec<[u32; 3]> = (0..cells)
        .into_par_iter()
        .flat_map_iter(|b| {
            let index = &index;
            (0..cells).filter(move |&a| cell(a, b)).flat_map(move |a| {
                let v = |a: usize, b: usize| index[b * count + a];
                let (p, q, r, s) = (v(a, b), v(a + 1, b), v(a, b + 1), v(a + 1, b + 1));
                [[p, r, q], [q, r, s]]
            })
        })
        .collect();
    let mut mesh = Mesh::new(attributes.iter().map(|a| a.0).collect(), triangles);
    mesh.normals = attributes.iter().map(|a| a.1).collect();
    FarField {
        mesh,
        foam: attributes.iter().map(|a| a.2).collect(),
        blend: attributes.iter().map(|a| a.3).collect(),
        lattice: attributes.iter().map(|a| a.4).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocean::spectrum::{Spectrum, Spreading};
    use crate::ocean::tile::{Tile, TileParams};

    fn surface(n: usize, size: f64) -> Surface {
        let s = Spectrum::jonswap(0.5, 3.0, 3.3, Spreading::new(4.0, 0.3));
        let params = TileParams {
            n,
            size,
            depth: 10.0,
            choppiness: 1.0,
            seed: 3,
            band: crate::ocean::tile::WHOLE_SPECTRUM,
            shared_with: Vec::new(),
            rotation: 0.0,
            cascade: 0,
        };
        Tile::new(&s, params).unwrap().surface(1.5)
    }

    fn layout() -> Layout {
        Layout {
            centre: [2.0, 1.0],
            extent: 40.0,
            level: 0.7,
            hole: Rect {
                min: [1.0, 0.0],
                max: [3.5, 2.0],
            },
            walls: Rect {
                min: [0.0, 0.0],
                max: [4.0, 2.0],
            },
        }
    }

    /// Over two tiles and a half: every vertex has the tile's fields at its lattice point mod N, no
    /// triangle has a corner strictly inside the hole, the triangles face up, and blend runs 0 → 1.
    #[test]
    fn the_mesh_is_the_periodic_tile_with_a_hole() {
        let (n, size) = (32, 16.0);
        let s = surface(n, size);
        let l = layout();
        let f = far_field(std::slice::from_ref(&s), &l, 0.9);
        let dx = size / n as f64;
        assert_eq!(f.mesh.vertices.len(), f.lattice.len());
        for (k, ij) in f.lattice.iter().enumerate() {
            let g = (ij[1].rem_euclid(32) * 32 + ij[0].rem_euclid(32)) as usize;
            let (x, z) = (ij[0] as f64 * dx, ij[1] as f64 * dx);
            let p = f.mesh.vertices[k];
            assert_eq!(p.y, (0.7 + s.elevation[g]) as f32);
            assert_eq!(p.x, (x + s.displacement[g][0]) as f32);
            assert_eq!(p.z, (z + s.displacement[g][1]) as f32);
            assert_eq!(f.foam[k], f32::from(u8::from(s.jacobian[g] < 0.9)));
            assert!((x - 2.0).abs() <= 20.0 + dx && (z - 1.0).abs() <= 20.0 + dx);
        }
        // Corners: (centre ± 20) / 0.5 → lattice −36..44 in x, −38..42 in z: 81 points a side.
        let xs: Vec<i64> = f.lattice.iter().map(|l| l[0]).collect();
        assert_eq!((xs.iter().min(), xs.iter().max()), (Some(&-36), Some(&44)));
        let mut used = vec![false; f.lattice.len()];
        for t in &f.mesh.triangles {
            let [a, b, c] = t.map(|i| f.lattice[i as usize]);
            let up = (b[1] - a[1]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[1] - a[1]);
            assert!(up > 0, "triangle {t:?} faces down");
            for ij in [a, b, c] {
                assert!(!l
                    .hole
                    .contains_strictly(ij[0] as f64 * dx, ij[1] as f64 * dx));
            }
            t.iter().for_each(|&i| used[i as usize] = true);
        }
        assert!(used.iter().all(|&u| u), "every vertex is used");
        // The hole's lattice points: x in (1, 3.5) → i = 3..=6, z in (0, 2) → j = 1..=3: 12 points gone.
        assert_eq!(f.lattice.len(), 81 * 81 - 12);
        assert_eq!(f.mesh.triangles.len(), 2 * (80 * 80 - 5 * 4));
        // Blend: 0 at the hole's edge, half way across the −x band, 1 at and beyond the walls.
        let b = |x: f64, z: f64| blend(x, z, &l.hole, &l.walls);
        assert_eq!(b(1.0, 1.0), 0.0);
        assert_eq!(b(0.5, 1.0), 0.5);
        assert_eq!(b(0.0, 1.0), 1.0);
        assert_eq!(b(-7.0, 1.0), 1.0);
        assert_eq!(b(3.75, 1.0), 0.5);
        // No band on the z walls: 1 just outside.
        assert_eq!(b(2.0, 2.01), 1.0);
    }

    /// One tile (extent L) on 1 and 2 threads: the same mesh and columns to the bit.
    #[test]
    fn the_same_on_any_thread_count() {
        let s = surface(64, 16.0);
        let l = Layout {
            extent: 16.0,
            ..layout()
        };
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| far_field(std::slice::from_ref(&s), &l, 0.9))
        };
        let (a, b) = (run(1), run(2));
        assert_eq!(a.mesh.vertices, b.mesh.vertices);
        assert_eq!(a.mesh.normals, b.mesh.normals);
        assert_eq!(a.mesh.triangles, b.mesh.triangles);
        assert_eq!((a.foam, a.blend), (b.foam, b.blend));
        // x in (1, 3.5) holds i = 5..=13 of the 0.25 m lattice, z in (0, 2) j = 1..=7.
        assert_eq!(a.lattice.len(), 65 * 65 - 9 * 7);
    }
}
