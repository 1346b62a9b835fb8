//! Quality measures of a reconstructed surface (docs/surface.md), for the benches and tests: the flatness of a
//! still pool's top face and the mesh's volume against the particles'. Sums run in vertex or triangle
//! order in double precision, so the figures are deterministic.

use crate::geometry::Mesh;

/// Where a still pool's top face is looked at: a rectangle of x and z away from the walls, and the floor
/// and the water level (y), m. Only vertices above mid-depth, (floor + level) / 2, count.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pool {
    pub x: [f32; 2],
    pub z: [f32; 2],
    pub floor: f32,
    pub level: f32,
}

/// The flatness of a top face: area-weighted over its upward vertices (weight: a third of the area of the
/// triangles at the vertex).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Flatness {
    /// Vertices measured.
    pub vertices: usize,
    /// Mean angle of their unit normals from +y, acos n_y, degrees.
    pub mean_tilt_deg: f64,
    /// Mean height ȳ, m.
    pub mean_height: f64,
    /// Height spread √(Σ w (y − ȳ)² / Σ w), m.
    pub height_std: f64,
}

/// The flatness of `mesh`'s top face in `pool`: the vertices inside the rectangle, above mid-depth, whose
/// normal points up (n_y > 0.5). The mesh's own normals are used; a mesh without normals gets
/// [`Mesh::compute_normals`]. None when no vertex qualifies.
pub fn flatness(mesh: &Mesh, pool: &Pool) -> Option<Flatness> {
    let computed;
    let normals = if mesh.has_normals() {
        &mesh.normals
    } else {
        let mut m = mesh.clone();
        m.compute_normals();
        computed = m.normals;
        &computed
    };
    let weight = mesh.vertex_areas();
    let mid = 0.5 * (pool.floor + pool.level);
    let inside = |v: f32, r: [f32; 2]| v >= r[0] && v <= r[1];
    let chosen: Vec<(f64, f64, f64)> = mesh
        .vertices
        .iter()
        .zip(normals)
        .zip(&weight)
        .filter(|((x, n), &w)| {
            let n = n.normalize_or_zero();
            w > 0.0 && n.y > 0.5 && x.y > mid && inside(x.x, pool.x) && inside(x.z, pool.z)
        })
        .map(|((x, n), &w)| {
            let ny = n.normalize_or_zero().y.clamp(-1.0, 1.0) as f64;
            (w, ny.acos().to_degrees(), x.y as f64)
        })
        .collect();
    if chosen.is_empty() {
        return None;
    }
    let total: f64 = chosen.iter().map(|c| c.0).sum();
    let mean = |f: &dyn Fn(&(f64, f64, f64)) -> f64| {
        chosen.iter().map(|c| c.0 * f(c)).sum::<f64>() / total
    };
    let mean_height = mean(&|c| c.2);
    Some(Flatness {
        vertices: chosen.len(),
        mean_tilt_deg: mean(&|c| c.1),
        mean_height,
        height_std: mean(&|c| (c.2 - mean_height).powi(2)).sqrt(),
    })
}

/// The mesh's signed volume over the particles' lattice volume, V / (N (2r)³); 1 for a mesh that encloses
/// exactly the particles' volume.
pub fn volume_ratio(mesh: &Mesh, particles: usize, radius: f32) -> f64 {
    mesh.signed_volume() / (particles as f64 * (2.0 * radius as f64).powi(3))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3A;

    /// A square grid of n × n cells of edge d from (x0, z0), at height y(x), wound counter-clockwise seen
    /// from +y (normals up); its vertex indices start at `first`.
    fn grid(n: u32, d: f32, x0: f32, z0: f32, y: impl Fn(f32) -> f32, first: u32) -> Mesh {
        let mut vertices = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                let x = x0 + i as f32 * d;
                vertices.push(Vec3A::new(x, y(x), z0 + j as f32 * d));
            }
        }
        let v = |i: u32, j: u32| first + i * (n + 1) + j;
        let mut triangles = Vec::new();
        for i in 0..n {
            for j in 0..n {
                triangles.push([v(i, j), v(i, j + 1), v(i + 1, j)]);
                triangles.push([v(i + 1, j), v(i, j + 1), v(i + 1, j + 1)]);
            }
        }
        Mesh::new(vertices, triangles)
    }

    const POOL: Pool = Pool {
        x: [-0.15, 0.15],
        z: [-0.15, 0.15],
        floor: 0.0,
        level: 0.2,
    };

    #[test]
    fn a_flat_top_face_has_no_tilt_and_no_spread() {
        // A flat face at 0.19 m over the pool and a second, upward face below mid-depth that must not count.
        let mut m = grid(50, 0.01, -0.25, -0.25, |_| 0.19, 0);
        let low = grid(50, 0.01, -0.25, -0.25, |_| 0.05, m.vertices.len() as u32);
        m.vertices.extend(low.vertices);
        m.triangles.extend(low.triangles);
        let f = flatness(&m, &POOL).unwrap();
        // The rectangle holds 31 × 31 grid points (x, z = −0.15 … 0.15, within rounding of the edges).
        assert!((29 * 29..=31 * 31).contains(&f.vertices), "{}", f.vertices);
        assert!(f.mean_tilt_deg < 0.01, "{}", f.mean_tilt_deg);
        assert!(f.height_std < 1e-6, "{}", f.height_std);
        assert!((f.mean_height - 0.19).abs() < 1e-6);
        // Facing down (the triangles reversed), no vertex points up.
        for t in &mut m.triangles {
            t.swap(1, 2);
        }
        assert_eq!(flatness(&m, &POOL), None);
    }

    #[test]
    fn a_tilted_face_has_its_angle_and_height_spread() {
        let theta = 10f32.to_radians();
        let slope = theta.tan();
        let m = grid(50, 0.01, -0.25, -0.25, |x| 0.15 + slope * x, 0);
        let f = flatness(&m, &POOL).unwrap();
        assert!((f.mean_tilt_deg - 10.0).abs() < 1e-3, "{}", f.mean_tilt_deg);
        // Interior vertices weigh the same: the spread is slope × the std of the chosen x.
        let xs: Vec<f64> = m
            .vertices
            .iter()
            .filter(|v| v.x.abs() <= 0.15 && v.z.abs() <= 0.15)
            .map(|v| v.x as f64)
            .collect();
        let mx = xs.iter().sum::<f64>() / xs.len() as f64;
        let sx = (xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>() / xs.len() as f64).sqrt();
        let expected = slope as f64 * sx;
        assert!(
            (f.height_std / expected - 1.0).abs() < 1e-3,
            "{} against {expected}",
            f.height_std
        );
        // A face steeper than 60° is not a top face.
        let steep = grid(50, 0.01, -0.25, -0.25, |x| 0.15 + 2.0 * x, 0);
        assert_eq!(flatness(&steep, &POOL), None);
    }

    #[test]
    fn volume_ratio_is_the_mesh_volume_over_the_particles() {
        // The tetrahedron (0, X, Y, Z) encloses 1/6 m³; one particle of r = 0.5 m stands for 1 m³.
        let mut t = Mesh::new(
            vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y, Vec3A::Z],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        );
        assert!((volume_ratio(&t, 1, 0.5) - 1.0 / 6.0).abs() < 1e-12);
        assert!((volume_ratio(&t, 2, 0.25) - 4.0 / 6.0).abs() < 1e-12);
        for tri in &mut t.triangles {
            tri.swap(1, 2);
        }
        assert!((volume_ratio(&t, 1, 0.5) + 1.0 / 6.0).abs() < 1e-12);
    }
}
