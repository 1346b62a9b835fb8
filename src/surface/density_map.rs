//! The colour field φ(x) = Σ_j V_j W(x − x_j) of the particles (V_j = (2r)³, the lattice volume of a
//! particle, so φ ≈ 1 inside the water and falls through 1/2 at a flat surface), sampled on a sparse grid of
//! blocks.
//!
//! Grid points sit at integer multiples of the cube size in world coordinates, the same lattice in every
//! frame, so a still surface gives the same triangles frame after frame (no flicker). Space is cut into
//! blocks of [`BLOCK`]³ cells; only blocks some particle's support reaches exist. Each block samples its own
//! (BLOCK + 1)³ corner points from the particles that reach it, summed in particle-index order: a point on a
//! block border gets the same terms in the same order from both blocks, hence the same bits, so blocks are
//! independent (parallel) and still seamless.

use crate::sph::kernel::CubicSpline;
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

/// Samples φ for `positions` with the kernel `kernel`, particle volume `volume` and grid spacing
/// `cube_size`.
pub fn sample(
    positions: &[Vec3A],
    kernel: &CubicSpline,
    volume: f32,
    cube_size: f32,
) -> DensityMap {
    let h = kernel.support();
    let inv_c = 1.0 / cube_size;
    // Points a particle reaches: ceil((x − h)/c) ..= floor((x + h)/c) per axis, widened by one against
    // rounding (the distance test decides); a block needs points bB ..= (b + 1)B, so the particle belongs
    // to blocks floor((lo − 1)/B) ..= floor(hi/B).
    let ranges: Vec<([i32; 3], [i32; 3])> = positions
        .par_iter()
        .map(|p| {
            let lo = (*p - h) * inv_c;
            let hi = (*p + h) * inv_c;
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
    let blocks = groups
        .par_iter()
        .map(|&(a, b)| {
            let [bz, by, bx] = pairs[a].0;
            let coord = [bx, by, bz];
            let members = pairs[a..b].iter().map(|&(_, i)| positions[i as usize]);
            Block {
                coord,
                values: splat(coord, members, kernel, volume, cube_size),
            }
        })
        .collect();
    DensityMap { cube_size, blocks }
}

/// φ at one block's points from the particles that reach it, each added to the points within its support.
fn splat(
    coord: [i32; 3],
    particles: impl Iterator<Item = Vec3A>,
    kernel: &CubicSpline,
    volume: f32,
    cube_size: f32,
) -> Vec<f32> {
    let mut values = vec![0.0f32; POINTS * POINTS * POINTS];
    let h = kernel.support();
    let h2 = h * h;
    let origin = coord.map(|c| c * BLOCK);
    let inv_c = 1.0 / cube_size;
    for p in particles {
        let local = |v: f32, o: i32| v * inv_c - o as f32;
        let (lx, ly, lz) = (
            local(p.x, origin[0]),
            local(p.y, origin[1]),
            local(p.z, origin[2]),
        );
        // Widened by one point: the distance test, computed from global indices, decides, so both blocks
        // of a border point take the same particles.
        let span = |l: f32| span_within(l, h * inv_c);
        let (y0, y1) = span(ly);
        let (z0, z1) = span(lz);
        for k in z0..z1 {
            let dz = (origin[2] + k as i32) as f32 * cube_size - p.z;
            for j in y0..y1 {
                let dy = (origin[1] + j as i32) as f32 * cube_size - p.y;
                let dyz = dy * dy + dz * dz;
                if dyz >= h2 {
                    continue;
                }
                // The points of this row inside the support, widened by one; the distance test decides.
                let (x0, x1) = span_within(lx, (h2 - dyz).sqrt() * inv_c);
                let row = &mut values[(k * POINTS + j) * POINTS..][..POINTS];
                for (i, value) in row.iter_mut().enumerate().take(x1).skip(x0) {
                    let dx = (origin[0] + i as i32) as f32 * cube_size - p.x;
                    let r2 = dx * dx + dyz;
                    if r2 < h2 {
                        *value += volume * kernel.w(r2.sqrt());
                    }
                }
            }
        }
    }
    values
}

/// Local point indices `lo..hi` within `reach` (in cells) of local coordinate `l`, widened by one on each
/// side and clipped to the block.
#[inline]
fn span_within(l: f32, reach: f32) -> (usize, usize) {
    let lo = ((l - reach).ceil() as i32 - 1).clamp(0, BLOCK) as usize;
    let hi = ((l + reach).floor() as i32 + 1).clamp(-1, BLOCK);
    (lo, (hi + 1).max(0) as usize)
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
        let kernel = CubicSpline::new(4.0 * r);
        let c = 0.5 * r;
        let map = sample(&x, &kernel, d * d * d, c);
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
