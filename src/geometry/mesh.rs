//! The crate's one triangle mesh, [`Mesh`]: the scene's meshes (read from OBJ, generated assets, rigid
//! bodies), placed by a [`Placement`] (scale, then rotation, then translation), checked for closure and
//! orientation, handed to parry3d as a [`TriMesh`] for point-inside and distance queries; and the
//! reconstructed water surfaces, with vertex normals and Taubin smoothing. Area and volume are summed in
//! double precision over triangles in index order.

use glam::{DMat3, DVec3, Vec3, Vec3A};
use parry3d::shape::{TriMesh, TriMeshFlags};
use rayon::prelude::*;
use std::collections::HashMap;

/// An indexed triangle mesh in single precision. Triangles are counter-clockwise seen from outside
/// (outward normals) in a mesh that passed [`check_closed`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Vec3A>,
    pub triangles: Vec<[u32; 3]>,
    /// Unit vertex normals, one per vertex, or empty (until [`Mesh::compute_normals`]).
    pub normals: Vec<Vec3A>,
}

/// Where a mesh goes in the scene: x ↦ R (s ⊙ x) + t, with s the per-axis scale, R the rotation and t the
/// translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    pub scale: DVec3,
    /// Rotation about the fixed x axis, then y, then z, in degrees.
    pub rotate_deg: DVec3,
    pub translate: DVec3,
}

impl Default for Placement {
    fn default() -> Self {
        Self {
            scale: DVec3::ONE,
            rotate_deg: DVec3::ZERO,
            translate: DVec3::ZERO,
        }
    }
}

impl Placement {
    /// R = R_z · R_y · R_x (x first, about fixed axes).
    pub fn rotation(&self) -> DMat3 {
        let r = self.rotate_deg * (std::f64::consts::PI / 180.0);
        DMat3::from_rotation_z(r.z) * DMat3::from_rotation_y(r.y) * DMat3::from_rotation_x(r.x)
    }

    /// The rigid part alone (rotation and translation) applied to a point of the scaled mesh.
    pub fn pose(&self, p: DVec3) -> DVec3 {
        self.rotation() * p + self.translate
    }

    /// The whole placement applied to a point of the mesh file.
    pub fn apply(&self, p: DVec3) -> DVec3 {
        self.pose(p * self.scale)
    }
}

impl Mesh {
    /// A mesh without normals.
    pub fn new(vertices: Vec<Vec3A>, triangles: Vec<[u32; 3]>) -> Self {
        Self {
            vertices,
            triangles,
            normals: Vec::new(),
        }
    }

    /// Whether every vertex has a normal.
    pub fn has_normals(&self) -> bool {
        self.normals.len() == self.vertices.len() && !self.vertices.is_empty()
    }

    /// The mesh scaled per axis (the part of a placement that changes distances).
    pub fn scaled(&self, s: DVec3) -> Mesh {
        self.map(|p| p * s)
    }

    /// The mesh with the whole placement applied.
    pub fn placed(&self, p: &Placement) -> Mesh {
        let r = p.rotation();
        self.map(|x| r * (x * p.scale) + p.translate)
    }

    /// The vertices moved by `f` in double precision (normals dropped).
    fn map(&self, f: impl Fn(DVec3) -> DVec3) -> Mesh {
        Mesh::new(
            self.vertices
                .iter()
                .map(|v| f(v.as_dvec3()).as_vec3a())
                .collect(),
            self.triangles.clone(),
        )
    }

    /// Merges vertices at exactly the same position (an OBJ file may repeat them per face group), keeping
    /// the first occurrence's order.
    pub fn welded(&self) -> Mesh {
        let mut index: HashMap<[u32; 3], u32> = HashMap::new();
        let mut vertices = Vec::new();
        let remap: Vec<u32> = self
            .vertices
            .iter()
            .map(|v| {
                let key = v.to_array().map(|c| (c + 0.0).to_bits());
                *index.entry(key).or_insert_with(|| {
                    vertices.push(*v);
                    vertices.len() as u32 - 1
                })
            })
            .collect();
        Mesh::new(
            vertices,
            self.triangles
                .iter()
                .map(|t| t.map(|i| remap[i as usize]))
                .collect(),
        )
    }

    /// The mesh without its degenerate triangles (a repeated vertex or zero area), and how many there were.
    pub fn without_degenerate(&self) -> (Mesh, usize) {
        let keep: Vec<[u32; 3]> = self
            .triangles
            .iter()
            .copied()
            .filter(|&t| {
                self.triangle_area(t) > 0.0 && t[0] != t[1] && t[1] != t[2] && t[0] != t[2]
            })
            .collect();
        let dropped = self.triangles.len() - keep.len();
        (
            Mesh {
                triangles: keep,
                ..self.clone()
            },
            dropped,
        )
    }

    /// The corners of triangle `t` in double precision.
    pub fn corners(&self, t: [u32; 3]) -> [DVec3; 3] {
        t.map(|i| self.vertices[i as usize].as_dvec3())
    }

    /// Area of triangle `t`, m².
    pub fn triangle_area(&self, t: [u32; 3]) -> f64 {
        let [a, b, c] = self.corners(t);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Total surface area, m².
    pub fn area(&self) -> f64 {
        self.triangles.iter().map(|&t| self.triangle_area(t)).sum()
    }

    /// Enclosed volume by the divergence theorem, m³: positive for a closed mesh with outward normals.
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|&t| {
                let [a, b, c] = self.corners(t);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    /// Axis-aligned bounds (min, max).
    pub fn bounds(&self) -> (Vec3A, Vec3A) {
        self.vertices.iter().fold(
            (Vec3A::splat(f32::MAX), Vec3A::splat(f32::MIN)),
            |(lo, hi), &v| (lo.min(v), hi.max(v)),
        )
    }

    /// The vertices as parry3d and rapier take them.
    pub fn points(&self) -> Vec<Vec3> {
        self.vertices.iter().map(|&v| Vec3::from(v)).collect()
    }

    /// The mesh as a parry3d `TriMesh` with pseudo-normals, so `contains_point` works (for a closed,
    /// outward-oriented mesh; see [`check_closed`]).
    pub fn to_trimesh(&self) -> TriMesh {
        TriMesh::with_flags(
            self.points(),
            self.triangles.clone(),
            TriMeshFlags::ORIENTED,
        )
        .expect("a mesh with triangles")
    }

    /// Each vertex's share of the area around it: a third of the area of every triangle it is a corner
    /// of, summed in triangle order.
    pub fn vertex_areas(&self) -> Vec<f64> {
        let mut area = vec![0.0f64; self.vertices.len()];
        for &t in &self.triangles {
            let a = self.triangle_area(t) / 3.0;
            for i in t {
                area[i as usize] += a;
            }
        }
        area
    }

    /// Area-weighted vertex normals n_i = Σ (b − a) × (c − a) over the triangles at vertex i, normalised;
    /// summed over triangles in index order (deterministic).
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

    /// Taubin's λ|μ smoothing (1995): `iterations` pairs of Laplacian steps x_i ← x_i + f (x̄_i − x_i)
    /// (x̄_i the mean of i's neighbours) with f = λ = 0.5, then f = μ = −0.53, which smooth the
    /// marching-cubes staircase without shrinking the volume the way plain Laplacian smoothing does. Each
    /// step reads the previous positions only, so it is deterministic.
    pub fn smooth(&mut self, iterations: usize) {
        let ones = vec![1.0; self.vertices.len()];
        self.smooth_weighted(iterations, &ones, &[0.5, -0.53]);
    }

    /// `iterations` rounds of Laplacian steps x_i ← x_i + w_i f (x̄_i − x_i), one step per factor f of
    /// `factors` in each round, with per-vertex weights w_i in [0, 1] (0 leaves a vertex where it is).
    pub fn smooth_weighted(&mut self, iterations: usize, weights: &[f32], factors: &[f32]) {
        if iterations == 0 {
            return;
        }
        let (offsets, neighbours) = self.adjacency();
        let step = |x: &[Vec3A], factor: f32| -> Vec<Vec3A> {
            (0..x.len())
                .into_par_iter()
                .map(|i| {
                    let ns = &neighbours[offsets[i] as usize..offsets[i + 1] as usize];
                    if ns.is_empty() || weights[i] == 0.0 {
                        return x[i];
                    }
                    let mean = ns.iter().map(|&j| x[j as usize]).sum::<Vec3A>() / ns.len() as f32;
                    x[i] + (weights[i] * factor) * (mean - x[i])
                })
                .collect()
        };
        for _ in 0..iterations {
            for &f in factors {
                self.vertices = step(&self.vertices, f);
            }
        }
    }

    /// Connected components: triangles sharing a vertex are connected (union-find over the vertices,
    /// triangles in index order); vertices of no triangle are not counted.
    pub fn connected_components(&self) -> usize {
        let mut parent: Vec<u32> = (0..self.vertices.len() as u32).collect();
        let root = |parent: &mut Vec<u32>, mut i: u32| {
            while parent[i as usize] != i {
                let up = parent[parent[i as usize] as usize];
                parent[i as usize] = up;
                i = up;
            }
            i
        };
        let mut used = vec![false; self.vertices.len()];
        for t in &self.triangles {
            for &i in t {
                used[i as usize] = true;
                let (a, b) = (root(&mut parent, t[0]), root(&mut parent, i));
                parent[a.max(b) as usize] = a.min(b);
            }
        }
        (0..parent.len())
            .filter(|&i| used[i] && parent[i] == i as u32)
            .count()
    }
}

/// Why a mesh does not bound a volume.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum NotClosed {
    #[error("the mesh has no triangles")]
    Empty,
    #[error(
        "it has a hole: the edge from {a} to {b} belongs to one triangle only \
         ({open} open edges in all); a closed mesh has every edge shared by two triangles"
    )]
    Hole { a: Vec3, b: Vec3, open: usize },
    #[error(
        "the edge from {a} to {b} is shared by {count} triangles; each edge of a closed mesh is shared by \
         exactly two"
    )]
    NonManifold { a: Vec3, b: Vec3, count: usize },
    #[error(
        "triangles {first} and {second} meet at the edge from {a} to {b} with opposite orientations; \
         every triangle must be counter-clockwise seen from outside"
    )]
    Inconsistent {
        first: usize,
        second: usize,
        a: Vec3,
        b: Vec3,
    },
    #[error(
        "its normals point inward (enclosed volume {volume:.6} m³ is negative); reverse the triangles' \
         vertex order"
    )]
    Inward { volume: f64 },
}

/// Checks that a (welded) mesh is closed and consistently oriented with outward normals: every edge is
/// shared by exactly two triangles that traverse it in opposite directions, and the enclosed volume is
/// positive. Needed wherever the mesh must bound a volume: fluid from a mesh, rigid bodies.
pub fn check_closed(mesh: &Mesh) -> Result<(), NotClosed> {
    if mesh.triangles.is_empty() {
        return Err(NotClosed::Empty);
    }
    // Directed edges (from, to) → triangles traversing them, in triangle order.
    let mut directed: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (n, t) in mesh.triangles.iter().enumerate() {
        for k in 0..3 {
            directed.entry((t[k], t[(k + 1) % 3])).or_default().push(n);
        }
    }
    let v = |i: u32| Vec3::from(mesh.vertices[i as usize]);
    // Visit edges in triangle order so the first problem reported does not depend on hashing.
    let mut open = Vec::new();
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let fwd = &directed[&(a, b)];
            let back = directed.get(&(b, a)).map_or(0, |x| x.len());
            if fwd.len() > 1 {
                if back == 0 && fwd.len() == 2 {
                    return Err(NotClosed::Inconsistent {
                        first: fwd[0],
                        second: fwd[1],
                        a: v(a),
                        b: v(b),
                    });
                }
                return Err(NotClosed::NonManifold {
                    a: v(a),
                    b: v(b),
                    count: fwd.len() + back,
                });
            }
            if back > 1 {
                return Err(NotClosed::NonManifold {
                    a: v(a),
                    b: v(b),
                    count: 1 + back,
                });
            }
            if back == 0 {
                open.push((a, b));
            }
        }
    }
    if let Some(&(a, b)) = open.first() {
        return Err(NotClosed::Hole {
            a: v(a),
            b: v(b),
            open: open.len(),
        });
    }
    let volume = mesh.signed_volume();
    if volume <= 0.0 {
        return Err(NotClosed::Inward { volume });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube as 12 outward triangles.
    pub(crate) fn cube() -> Mesh {
        let vertices = (0..8)
            .map(|i| Vec3A::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
            .collect();
        let quads = [
            [0, 2, 3, 1], // z = 0, normal −z
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        Mesh::new(vertices, triangles)
    }

    #[test]
    fn cube_is_closed_with_unit_volume() {
        let c = cube();
        assert_eq!(check_closed(&c), Ok(()));
        assert!((c.signed_volume() - 1.0).abs() < 1e-12);
        assert!((c.area() - 6.0).abs() < 1e-12);
        let t = c.to_trimesh();
        use parry3d::query::PointQuery;
        assert!(t.contains_local_point(Vec3::splat(0.5)));
        assert!(!t.contains_local_point(Vec3::new(1.5, 0.5, 0.5)));
    }

    #[test]
    fn open_flipped_and_inward_meshes_are_named() {
        let mut open = cube();
        open.triangles.pop();
        assert!(matches!(
            check_closed(&open),
            Err(NotClosed::Hole { open: 3, .. })
        ));
        let mut flipped = cube();
        flipped.triangles[0].swap(1, 2);
        assert!(matches!(
            check_closed(&flipped),
            Err(NotClosed::Inconsistent { .. })
        ));
        let mut inward = cube();
        for t in &mut inward.triangles {
            t.swap(1, 2);
        }
        assert!(matches!(
            check_closed(&inward),
            Err(NotClosed::Inward { .. })
        ));
        assert_eq!(check_closed(&Mesh::default()), Err(NotClosed::Empty));
    }

    #[test]
    fn welding_and_degenerate_triangles() {
        let c = cube();
        // Split every triangle onto its own three vertices, as some exporters do.
        let split = Mesh::new(
            c.triangles
                .iter()
                .flat_map(|t| t.map(|i| c.vertices[i as usize]))
                .collect(),
            (0..12).map(|n| [3 * n, 3 * n + 1, 3 * n + 2]).collect(),
        );
        assert!(check_closed(&split).is_err());
        let w = split.welded();
        assert_eq!(w.vertices.len(), 8);
        assert_eq!(check_closed(&w), Ok(()));
        let mut d = c.clone();
        d.triangles.push([0, 0, 1]);
        d.triangles.push([0, 1, 0]);
        let (clean, dropped) = d.without_degenerate();
        assert_eq!((dropped, clean.triangles.len()), (2, 12));
    }

    /// The outward tetrahedron (0, X, Y, Z).
    fn tetrahedron() -> Mesh {
        Mesh::new(
            vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y, Vec3A::Z],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
    }

    #[test]
    fn tetrahedron_volume_and_closure() {
        let m = tetrahedron();
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-12);
        assert_eq!(check_closed(&m), Ok(()));
        let mut open = m.clone();
        open.triangles.pop();
        assert!(matches!(check_closed(&open), Err(NotClosed::Hole { .. })));
        let mut flipped = m;
        flipped.triangles[3] = [1, 3, 2];
        assert!(check_closed(&flipped).is_err());
    }

    #[test]
    fn connected_components_count_touching_triangles_as_one() {
        assert_eq!(Mesh::default().connected_components(), 0);
        assert_eq!(cube().connected_components(), 1);
        // Two cubes apart, with an unused vertex: two components.
        let mut two = cube();
        let shifted: Vec<Vec3A> = two.vertices.iter().map(|v| *v + Vec3A::X * 3.0).collect();
        two.triangles
            .extend(cube().triangles.iter().map(|t| t.map(|i| i + 8)));
        two.vertices.extend(shifted);
        two.vertices.push(Vec3A::splat(9.0));
        assert_eq!(two.connected_components(), 2);
        // Three tetrahedra where the third shares a vertex with each of the first two: one component, in
        // either triangle order.
        let mut chain = tetrahedron();
        let t = tetrahedron();
        for (k, shift) in [(4u32, Vec3A::X * 5.0), (8, Vec3A::X * 10.0)] {
            chain.vertices.extend(t.vertices.iter().map(|v| *v + shift));
            chain
                .triangles
                .extend(t.triangles.iter().map(|tri| tri.map(|i| i + k)));
        }
        assert_eq!(chain.connected_components(), 3);
        chain.triangles.push([3, 8, 11]);
        chain.triangles.push([7, 9, 11]);
        assert_eq!(chain.connected_components(), 1);
        chain.triangles.reverse();
        assert_eq!(chain.connected_components(), 1);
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

    #[test]
    fn placement_scales_then_rotates_then_translates() {
        let p = Placement {
            scale: DVec3::new(2.0, 1.0, 1.0),
            rotate_deg: DVec3::new(0.0, 0.0, 90.0),
            translate: DVec3::new(0.0, 0.0, 5.0),
        };
        let x = p.apply(DVec3::X);
        assert!((x - DVec3::new(0.0, 2.0, 5.0)).length() < 1e-12, "{x}");
        // x first, then y: (0, 1, 0) → x 90° → (0, 0, 1) → y 90° → (1, 0, 0).
        let q = Placement {
            rotate_deg: DVec3::new(90.0, 90.0, 0.0),
            ..Default::default()
        };
        assert!((q.apply(DVec3::Y) - DVec3::X).length() < 1e-12);
    }
}
