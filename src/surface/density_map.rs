//! The colour field φ(x) = Σ_j V_j W(x − x_j) of the particles (V_j = (2r)³, the lattice volume of a
//! particle, so φ ≈ 1 inside the water and falls through 1/2 at a flat surface), sampled on a sparse grid of
//! blocks. W is the SPH core's cubic spline, written branch-free as k·(2(1 − q)₊³ − 8(½ − q)₊³) so the
//! loop over a row of points vectorises. (Müller et al.'s poly6 kernel would save the square root, but on
//! the particle lattice at h = 2 spacings it sums to 0.97–0.98 depending on the point's place between
//! particles, which would print the lattice onto the surface; the cubic spline sums to 1 within 0.1 %.)
//!
//! Grid points sit at integer multiples of the cube size in world coordinates, the same lattice in every
//! frame, so a still surface gives the same triangles frame after frame (no flicker). Space is cut into
//! blocks of [`BLOCK`]³ cells; only blocks some particle's support reaches exist. Each block samples its own
//! (BLOCK + 1)³ corner points from the particles that reach it, summed in particle-index order: a point on a
//! block border gets the same terms in the same order from both blocks, hence the same bits, so blocks are
//! independent (parallel) and still seamless.

use super::kernels::{spline, Kernels};
use glam::Vec3A;
use rayon::prelude::*;

/// Cells per block edge.
pub const BLOCK: i32 = 16;
/// Corner points per block edge.
pub const POINTS: usize = BLOCK as usize + 1;

/// One block of the sparse grid: its coordinates (in blocks) and φ at its (BLOCK + 1)³ corner points,
/// x fastest.
pub struct Block {
    pub coord: [i32; 3],
    pub values: Vec<f32>,
}

impl Block {
    /// φ at local point (i, j, k), each in 0..=BLOCK.
    #[inline]
    pub fn value(&self, i: usize, j: usize, k: usize) -> f32 {
        self.values[(k * POINTS + j) * POINTS + i]
    }

    /// Global index of the block's first point.
    pub fn origin(&self) -> [i32; 3] {
        self.coord.map(|c| c * BLOCK)
    }
}

/// The sampled field: the blocks in coordinate order.
pub struct DensityMap {
    pub cube_size: f32,
    pub blocks: Vec<Block>,
}

/// Samples φ = Σ_j V_j W_j of `kernels` on the grid of spacing `cube_size`.
pub fn sample(kernels: &Kernels, cube_size: f32) -> DensityMap {
    let blocks = sample_blocks(kernels, cube_size, |coord, members| {
        let mut values = vec![0.0f32; POINTS * POINTS * POINTS];
        let row = |row: &mut [f32], s: &Span| {
            let scale = kernels.scales[s.particle as usize];
            // Branch-free: points outside the support add +0.0, which changes no bits.
            for (n, value) in row[s.x0..s.x1].iter_mut().enumerate() {
                let dx = (s.base + n as i32) as f32 * cube_size - s.centre.x;
                let q2 = (s.a_xx * dx + 2.0 * s.b) * dx + s.c;
                *value += scale * spline(positive(q2).sqrt());
            }
        };
        splat(coord, members, kernels, cube_size, row, &mut values);
        Block { coord, values }
    });
    DensityMap { cube_size, blocks }
}

/// The blocks that the kernels reach, each made by `make(coord, its particles in index order)`, in block
/// order.
pub fn sample_blocks<B: Send>(
    kernels: &Kernels,
    cube_size: f32,
    make: impl Fn([i32; 3], &mut dyn Iterator<Item = u32>) -> B + Sync,
) -> Vec<B> {
    let inv_c = 1.0 / cube_size;
    // Points a kernel reaches: ceil((c − e)/c) ..= floor((c + e)/c) per axis (e its box half-width), widened
    // by one against rounding (the distance test decides); a block needs points bB ..= (b + 1)B, so the
    // particle belongs to blocks floor((lo − 1)/B) ..= floor(hi/B).
    let ranges: Vec<([i32; 3], [i32; 3])> = kernels
        .centres
        .par_iter()
        .zip(&kernels.extents)
        .map(|(p, e)| {
            let lo = (*p - *e) * inv_c;
            let hi = (*p + *e) * inv_c;
            let lo = [lo.x, lo.y, lo.z].map(|v| (v.ceil() as i32 - 2).div_euclid(BLOCK));
            let hi = [hi.x, hi.y, hi.z].map(|v| (v.floor() as i32 + 1).div_euclid(BLOCK));
            (lo, hi)
        })
        .collect();
    // (block, particle) pairs, sorted: each block's particles in index order.
    let mut pairs: Vec<([i32; 3], u32)> = Vec::new();
    for (i, (lo, hi)) in ranges.iter().enumerate() {
        for bz in lo[2]..=hi[2] {
            for by in lo[1]..=hi[1] {
                for bx in lo[0]..=hi[0] {
                    pairs.push(([bz, by, bx], i as u32));
                }
            }
        }
    }
    pairs.par_sort_unstable();
    let mut groups: Vec<(usize, usize)> = Vec::new();
    let mut start = 0;
    for k in 1..=pairs.len() {
        if k == pairs.len() || pairs[k].0 != pairs[start].0 {
            groups.push((start, k));
            start = k;
        }
    }
    groups
        .par_iter()
        .map(|&(a, b)| {
            let [bz, by, bx] = pairs[a].0;
            let mut members = pairs[a..b].iter().map(|&(_, i)| i);
            make([bx, by, bz], &mut members)
        })
        .collect()
}

/// One row of a block's points that a kernel may reach: points `x0..x1` of the row (x fastest, global x
/// index `base + n` for the n-th), the row's offset (dy, dz) from the kernel's centre, and the kernel's
/// q² = a_xx dx² + 2 b dx + c along the row (dx the point's x offset from the centre).
pub struct Span {
    pub x0: usize,
    pub x1: usize,
    pub base: i32,
    pub dy: f32,
    pub dz: f32,
    pub centre: Vec3A,
    pub a_xx: f32,
    pub b: f32,
    pub c: f32,
    pub particle: u32,
}

/// The loop shared by every field sampled on a block: for each particle (in order) and each row of the
/// block's points within its kernel's support, calls `row(values, span)` with `values` the row's slice of
/// `out` (`POINTS` entries per row times `per_point` values). The spans are computed from global
/// coordinates and only then clipped to the block, so both blocks of a border point take the same particles
/// for it, and the sums agree bit for bit.
pub fn splat<T>(
    coord: [i32; 3],
    particles: &mut dyn Iterator<Item = u32>,
    kernels: &Kernels,
    cube_size: f32,
    mut row: impl FnMut(&mut [T], &Span),
    out: &mut [T],
) {
    let per_point = out.len() / (POINTS * POINTS * POINTS);
    let origin = coord.map(|c| c * BLOCK);
    let inv_c = 1.0 / cube_size;
    for particle in particles {
        let j = particle as usize;
        let (p, e, a) = (kernels.centres[j], kernels.extents[j], kernels.forms[j]);
        let (y0, y1) = span_within(p.y * inv_c, e.y * inv_c, origin[1]);
        let (z0, z1) = span_within(p.z * inv_c, e.z * inv_c, origin[2]);
        for z in z0..z1 {
            let dz = (origin[2] + z as i32) as f32 * cube_size - p.z;
            for k in y0..y1 {
                let dy = (origin[1] + k as i32) as f32 * cube_size - p.y;
                // q² < 1 along the row: a_xx dx² + 2 b dx + c < 1.
                let b = a[3] * dy + a[4] * dz;
                let c = a[1] * dy * dy + a[2] * dz * dz + 2.0 * a[5] * dy * dz;
                let disc = b * b - a[0] * (c - 1.0);
                if disc <= 0.0 {
                    continue;
                }
                let mid = p.x - b / a[0];
                let (x0, x1) = span_within(mid * inv_c, disc.sqrt() / a[0] * inv_c, origin[0]);
                if x1 <= x0 {
                    continue;
                }
                let start = (z * POINTS + k) * POINTS * per_point;
                let values = &mut out[start..start + POINTS * per_point];
                let span = Span {
                    x0,
                    x1,
                    base: origin[0] + x0 as i32,
                    dy,
                    dz,
                    centre: p,
                    a_xx: a[0],
                    b,
                    c,
                    particle,
                };
                row(values, &span);
            }
        }
    }
}

/// max(x, 0) without f32::max's NaN rule, so the loop vectorises (x is never NaN here).
#[inline(always)]
fn positive(x: f32) -> f32 {
    if x > 0.0 {
        x
    } else {
        0.0
    }
}

/// Local point indices `lo..hi` (of the block starting at global index `origin`) within `reach` (in cells)
/// of global coordinate `g` (in cells): the global span first, then clipped to the block.
#[inline]
fn span_within(g: f32, reach: f32, origin: i32) -> (usize, usize) {
    let lo = ((g - reach).ceil() as i32 - origin).clamp(0, BLOCK + 1) as usize;
    let hi = ((g + reach).floor() as i32 - origin).clamp(-1, BLOCK);
    (lo, ((hi + 1) as usize).max(lo))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lattice of particles at spacing d gives φ ≈ 1 in the middle and ≈ 1/2 on its flat face.
    #[test]
    fn lattice_is_one_inside_and_half_at_the_face() {
        let r = 0.01f32;
        let d = 2.0 * r;
        let mut x = Vec::new();
        for k in 0..20 {
            for j in 0..20 {
                for i in 0..20 {
                    x.push(Vec3A::new(i as f32, j as f32, k as f32) * d + Vec3A::splat(0.5 * d));
                }
            }
        }
        let c = 0.5 * r;
        let map = sample(&Kernels::isotropic(&x, 4.0 * r, d * d * d), c);
        let at = |p: Vec3A| -> f32 {
            let g = (p / c).round();
            let (gi, gj, gk) = (g.x as i32, g.y as i32, g.z as i32);
            for b in &map.blocks {
                let o = b.origin();
                let l = [gi - o[0], gj - o[1], gk - o[2]];
                if l.iter().all(|&v| (0..BLOCK).contains(&v)) {
                    return b.value(l[0] as usize, l[1] as usize, l[2] as usize);
                }
            }
            0.0
        };
        let mid = at(Vec3A::splat(10.0 * d));
        assert!((mid - 1.0).abs() < 0.01, "inside {mid}");
        // The face of the block of cubes the particles fill is at x = 0 (particles start at d/2).
        let face = at(Vec3A::new(0.0, 10.0 * d, 10.0 * d));
        assert!((face - 0.5).abs() < 0.01, "face {face}");
        assert_eq!(at(Vec3A::splat(-1.0)), 0.0);
    }
}
