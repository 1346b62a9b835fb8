//! Triangle meshes: vertex normals, Taubin smoothing, enclosed volume and a closed-manifold check.

use glam::Vec3A;
use rayon::prelude::*;

/// An indexed triangle mesh; triangles are wound counter-clockwise seen from outside (the air side).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Vec3A>,
    pub triangles: Vec<[u32; 3]>,
    /// Unit vertex normals (empty until [`Mesh::compute_normals`]).
    pub normals: Vec<Vec3A>,
}

impl Mesh {
    /// Area-weighted vertex normals, summed over triangles in index order (deterministic).
    pub fn compute_normals(&mut self) {
        let mut n = vec![Vec3A::ZERO; self.vertices.len()];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| self.vertices[i as usize]);
            let face = (b - a).cross(c - a);
            for &i in t {
                n[i as usize] += face;
            }
        }
        self.normals = n.into_iter().map(|v| v.normalize_or_zero()).collect();
    }

    /// Each vertex's neighbours (CSR: offsets, indices), sorted, from the triangle edges.
    fn adjacency(&self) -> (Vec<u32>, Vec<u32>) {
        let mut edges: Vec<(u32, u32)> = Vec::with_capacity(self.triangles.len() * 6);
        for t in &self.triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges.push((a, b));
                edges.push((b, a));
            }
        }
        edges.par_sort_unstable();
        edges.dedup();
        let mut offsets = vec![0u32; self.vertices.len() + 1];
        for &(a, _) in &edges {
            offsets[a as usize + 1] += 1;
        }
        for i in 0..self.vertices.len() {
            offsets[i + 1] += offsets[i];
        }
        (offsets, edges.into_iter().map(|(_, b)| b).collect())
    }

    /// Taubin's λ|μ smoothing (1995): `iterations` pairs of Laplacian steps with λ = 0.5 and μ = −0.53,
    /// which smooth the marching-cubes staircase without shrinking the volume the way plain Laplacian
    /// smoothing does. Each step reads the previous positions only, so it is deterministic.
    pub fn smooth(&mut self, iterations: usize) {
        if iterations == 0 {
            return;
        }
        let (offsets, neighbours) = self.adjacency();
        let step = |x: &[Vec3A], factor: f32| -> Vec<Vec3A> {
            (0..x.len())
                .into_par_iter()
                .map(|i| {
                    let ns = &neighbours[offsets[i] as usize..offsets[i + 1] as usize];
                    if ns.is_empty() {
                        return x[i];
                    }
                    let mean = ns.iter().map(|&j| x[j as usize]).sum::<Vec3A>() / ns.len() as f32;
                    x[i] + factor * (mean - x[i])
                })
                .collect()
        };
        for _ in 0..iterations {
            self.vertices = step(&self.vertices, 0.5);
            self.vertices = step(&self.vertices, -0.53);
        }
    }

    /// The enclosed volume (divergence theorem; positive for outward-wound closed meshes).
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize].as_dvec3());
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// Total triangle area.
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize].as_dvec3());
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// None if every edge is shared by exactly two triangles that traverse it in opposite directions (a
    /// closed, consistently oriented 2-manifold), else a description of the first offending edge.
    pub fn closed_manifold_problem(&self) -> Option<String> {
        let mut directed: Vec<(u32, u32)> = self
            .triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
            .collect();
        directed.sort_unstable();
        if let Some(w) = directed.windows(2).find(|w| w[0] == w[1]) {
            return Some(format!(
                "edge {:?} is used twice in the same direction",
                w[0]
            ));
        }
        for &(a, b) in &directed {
            if directed.binary_search(&(b, a)).is_err() {
                return Some(format!(
                    "edge ({a}, {b}) has no opposite half (open boundary)"
                ));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> Mesh {
        Mesh {
            vertices: vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y, Vec3A::Z],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
            normals: vec![],
        }
    }

    #[test]
    fn tetrahedron_volume_and_manifold() {
        let m = tetrahedron();
        assert!((m.volume() - 1.0 / 6.0).abs() < 1e-12);
        assert_eq!(m.closed_manifold_problem(), None);
        let mut open = m.clone();
        open.triangles.pop();
        assert!(open.closed_manifold_problem().unwrap().contains("open"));
        let mut flipped = m;
        flipped.triangles[3] = [1, 3, 2];
        assert!(flipped.closed_manifold_problem().is_some());
    }

    #[test]
    fn normals_point_outwards() {
        let mut m = tetrahedron();
        m.compute_normals();
        let centre = Vec3A::splat(0.25);
        for (v, n) in m.vertices.iter().zip(&m.normals) {
            assert!((*v - centre).dot(*n) > 0.0);
        }
    }
}
