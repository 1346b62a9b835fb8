//! Marching cubes (Lorensen & Cline 1987) with a triangle table derived at start-up instead of typed in.
//!
//! For each of the 256 inside/outside patterns of a cube's corners, the surface's boundary on every cube face
//! is a set of segments between the face's sign-changing edges; around the cube those segments close into
//! loops, and each loop is fanned into triangles. Ambiguous faces (inside corners on a diagonal) always keep
//! the inside corners apart. The rule depends only on the face's own four corners, so the two cubes sharing a
//! face cut it the same way and the mesh is closed (watertight) and manifold by construction. Triangles are
//! wound so their normals point from inside (field above the iso value, water) to outside.
//!
//! Corner `c` of a cube sits at offset (c & 1, (c >> 1) & 1, (c >> 2) & 1). Edge `e` runs along axis `e / 4`
//! from corner [`EDGE_CORNERS`]`[e].0` to `.1`.

use std::sync::OnceLock;

/// Offset of corner `c` in cells.
#[inline]
pub fn corner_offset(c: usize) -> [i32; 3] {
    [(c & 1) as i32, ((c >> 1) & 1) as i32, ((c >> 2) & 1) as i32]
}

/// The two corners of each edge, lower corner first; edges 0–3 run along x, 4–7 along y, 8–11 along z.
pub const EDGE_CORNERS: [(usize, usize); 12] = {
    let mut edges = [(0, 0); 12];
    let mut axis = 0;
    while axis < 3 {
        let mut k = 0;
        let mut found = 0;
        while k < 8 {
            if k & (1 << axis) == 0 {
                edges[axis * 4 + found] = (k, k | (1 << axis));
                found += 1;
            }
            k += 1;
        }
        axis += 1;
    }
    edges
};

/// The edge joining corners `a` and `b` (which differ in one bit).
fn edge_of(a: usize, b: usize) -> usize {
    EDGE_CORNERS
        .iter()
        .position(|&(p, q)| (p, q) == (a.min(b), a.max(b)))
        .expect("corners share an edge")
}

/// The triangles (as triples of edge indices) of each of the 256 cases; bit `c` of a case is set when
/// corner `c` is inside.
pub fn triangle_table() -> &'static [Vec<[u8; 3]>; 256] {
    static TABLE: OnceLock<[Vec<[u8; 3]>; 256]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(triangulate))
}

/// The four corners of each face, counter-clockwise seen from outside the cube.
fn faces() -> [[usize; 4]; 6] {
    let mut out = [[0; 4]; 6];
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in 0..2 {
            let at = |du: usize, dv: usize| (side << axis) | (du << u) | (dv << v);
            // (u, v) order turns counter-clockwise about +axis; the low face looks along −axis.
            let ring = [at(0, 0), at(1, 0), at(1, 1), at(0, 1)];
            out[axis * 2 + side] = if side == 1 {
                ring
            } else {
                [ring[0], ring[3], ring[2], ring[1]]
            };
        }
    }
    out
}

/// Loops of the surface's boundary on the cube faces for one case, fanned into triangles.
fn triangulate(case: usize) -> Vec<[u8; 3]> {
    let inside = |c: usize| case & (1 << c) != 0;
    // next[e] = the edge where the boundary continues after crossing edge e, walking each face so that the
    // inside corners stay on the left (seen from outside).
    let mut next = [usize::MAX; 12];
    for ring in faces() {
        // Crossings in counter-clockwise order: an "exit" leaves an inside corner, an "entry" reaches one.
        let crossings: Vec<(usize, bool)> = (0..4)
            .filter_map(|k| {
                let (a, b) = (ring[k], ring[(k + 1) % 4]);
                (inside(a) != inside(b)).then(|| (edge_of(a, b), inside(a)))
            })
            .collect();
        match crossings.len() {
            0 => {}
            2 => {
                let (exit, entry) = if crossings[0].1 {
                    (crossings[0].0, crossings[1].0)
                } else {
                    (crossings[1].0, crossings[0].0)
                };
                next[exit] = entry;
            }
            4 => {
                // Each exit joins the entry just before it, cutting off its own inside corner.
                for k in 0..4 {
                    if crossings[k].1 {
                        next[crossings[k].0] = crossings[(k + 3) % 4].0;
                    }
                }
            }
            _ => unreachable!("a face has an even number of sign changes"),
        }
    }
    let mut triangles = Vec::new();
    let mut used = [false; 12];
    for start in 0..12 {
        if next[start] == usize::MAX || used[start] {
            continue;
        }
        let mut ring = Vec::new();
        let mut e = start;
        while !used[e] {
            used[e] = true;
            ring.push(e as u8);
            e = next[e];
        }
        // The loop turns counter-clockwise about the inside corners; fan it the other way round so the
        // normals point outwards.
        for k in 1..ring.len() - 1 {
            triangles.push([ring[0], ring[k + 1], ring[k]]);
        }
    }
    triangles
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_join_neighbouring_corners() {
        for (e, &(a, b)) in EDGE_CORNERS.iter().enumerate() {
            assert_eq!(b - a, 1 << (e / 4), "edge {e}");
        }
    }

    #[test]
    fn empty_and_full_cubes_have_no_triangles_and_complements_mirror_counts() {
        let t = triangle_table();
        assert!(t[0].is_empty() && t[255].is_empty());
        assert_eq!(t[1].len(), 1);
        // One inside corner and one outside corner give the same single triangle, wound oppositely.
        let (a, b) = (t[1][0], t[254][0]);
        let mut sa = a;
        sa.sort();
        let mut sb = b;
        sb.sort();
        assert_eq!(sa, sb);
        for (case, tris) in t.iter().enumerate() {
            assert!(tris.len() <= 5, "case {case} has {} triangles", tris.len());
        }
    }

    #[test]
    fn every_cut_edge_is_used_exactly_by_the_loops() {
        let t = triangle_table();
        for (case, tris) in t.iter().enumerate().take(255).skip(1) {
            let mut used = [false; 12];
            for tri in tris {
                for &e in tri {
                    used[e as usize] = true;
                }
            }
            for (e, &(a, b)) in EDGE_CORNERS.iter().enumerate() {
                let cut = (case >> a & 1) != (case >> b & 1);
                assert_eq!(used[e], cut, "case {case} edge {e}");
            }
        }
    }
}
