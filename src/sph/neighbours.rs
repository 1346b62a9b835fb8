//! Neighbour search on a uniform grid (cells of the support radius h): particles are
//! binned by a counting sort, positions are copied in cell order so a query scans contiguous memory, and
//! the result is a CSR list stored in blocks. Lists are ordered (cells in z, y, x order, particles by index
//! inside a cell), so every neighbour sum is reproducible.
//!
//! Every query (fluid–fluid and fluid → boundary alike) scans the 3 × 3 rows of 3 cells around its cell.
//! A row is contiguous in the grid's cell-sorted coordinate arrays (one per axis), so it is tested in
//! place, 8 candidates at a time (one AVX2 register where the CPU has it, else two SSE registers), into
//! a bit mask, and the hits are packed into the list through a table of bit patterns, without a branch
//! per hit. On the 59K dam break at t = 0.3 s, single-threaded: fluid–fluid 20.4 ms with cells of h,
//! 23.2 ms with cells of h/2 (31 ms with a loop over the set bits, about the same as the earlier copies of
//! each 2 × 2 × 2 block's candidates); on 2 threads with cells of h, 10.6 ms with SSE, 7.8 ms with AVX2.

use glam::Vec3A;
use rayon::prelude::*;

/// Neighbour lists in compressed sparse row form, stored in blocks of [`CHUNK`] particles: the lists of
/// particle i are pairs `offsets[i]..offsets[i+1]` (global pair numbers, which per-pair arrays such as the
/// gradient cache use), kept in block i / CHUNK. Each block is filled by one parallel task in place, so the
/// search needs no second copy of the lists and, after the first step, no allocation.
#[derive(Clone, Debug, Default)]
pub struct Csr {
    pub offsets: Vec<u32>,
    blocks: Vec<Vec<u32>>,
    /// Per block, the list length of each of its particles (scratch of the search).
    counts: Vec<Vec<u32>>,
}

impl Csr {
    /// The neighbours of particle `i`.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let c = i / CHUNK;
        let base = self.offsets[c * CHUNK];
        &self.blocks[c][(self.offsets[i] - base) as usize..(self.offsets[i + 1] - base) as usize]
    }

    /// Number of particles the lists are for.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of (i, j) pairs.
    pub fn pairs(&self) -> usize {
        self.offsets.last().copied().unwrap_or(0) as usize
    }
}

/// A dense uniform grid over a fixed box, binning one point set.
#[derive(Clone, Debug)]
pub struct UniformGrid {
    origin: Vec3A,
    inv_cell: f32,
    dims: [u32; 3],
    /// `cell_start[c]..cell_start[c + 1]` indexes `sorted` for cell c.
    cell_start: Vec<u32>,
    /// Point indices, grouped by cell, ascending inside a cell (padded with [`LANES`] × `u32::MAX`).
    sorted: Vec<u32>,
    /// The points' coordinates in the order of `sorted`, one array per axis, padded with [`LANES`]
    /// points at infinity (which no distance test passes).
    xs: Vec<f32>,
    ys: Vec<f32>,
    zs: Vec<f32>,
    /// Per cell, whether any binned point lies in the cells a query from it scans ([`Self::mark_reach`]);
    /// empty when not computed.
    reach: Vec<bool>,
}

/// Cells per support radius along an axis: cells of h, so a query scans 3 × 3 rows of 3 cells (27 h³ of
/// candidates, about 216 in the bulk). Cells of h/2 (5 × 5 rows of 5 cells, 15.6 h³, about 125) test
/// fewer candidates but in rows of about 5, which fill an 8-lane test badly: in the 59K dam break the
/// neighbour phase took 18.3 ms a step with them against 15.8 ms with cells of h (docs/solvers.md).
const CELLS_PER_SUPPORT: f32 = 1.0;

/// Candidates tested per distance test: 8, two SSE registers (a row of 3 cells of h holds about 24
/// particles in the bulk: three tests).
const LANES: usize = 8;

/// For each pattern of LANES hit bits, the hit lanes in ascending order (then zeros): the gather order
/// that packs a test's hits to the front.
static COMPACT: [[u8; LANES]; 1 << LANES] = {
    let mut table = [[0u8; LANES]; 1 << LANES];
    let mut bits = 0;
    while bits < 1 << LANES {
        let (mut k, mut n) = (0, 0);
        while k < LANES {
            if bits & (1 << k) != 0 {
                table[bits][n] = k as u8;
                n += 1;
            }
            k += 1;
        }
        bits += 1;
    }
    table
};

/// Query points per parallel task: large enough to amortise, small enough to balance two cores.
const CHUNK: usize = 512;

impl UniformGrid {
    /// An empty grid for queries of radius up to `support`.
    pub fn new(support: f32) -> Self {
        // 0.1 % larger than h / CELLS_PER_SUPPORT, so that rounding in the cell coordinates can never put
        // two points closer than h farther apart than the cells a query scans (particles on a lattice of
        // spacing h/2 sit exactly on cell borders).
        let cell = support / CELLS_PER_SUPPORT * 1.001;
        Self {
            origin: Vec3A::ZERO,
            inv_cell: 1.0 / cell,
            dims: [1, 1, 1],
            cell_start: vec![0; 2],
            sorted: vec![u32::MAX; LANES],
            xs: vec![f32::INFINITY; LANES],
            ys: vec![f32::INFINITY; LANES],
            zs: vec![f32::INFINITY; LANES],
            reach: Vec::new(),
        }
    }

    /// Marks the cells from which a query can find a point at all, so [`Self::neighbours`] skips the others
    /// at the cost of one lookup. Worth it for a static set queried every step (the boundary), where most
    /// fluid particles are far from any wall. Valid until the next [`Self::build`].
    pub fn mark_reach(&mut self) {
        let d = self.dims.map(|v| v as usize);
        let mut near: Vec<bool> = (0..d[0] * d[1] * d[2])
            .map(|c| self.cell_start[c + 1] > self.cell_start[c])
            .collect();
        let reach = CELLS_PER_SUPPORT as usize;
        // Separable dilation by `reach` cells along x, then y, then z.
        for (axis, stride) in [(0, 1), (1, d[0]), (2, d[0] * d[1])] {
            let src = near.clone();
            for (c, n) in near.iter_mut().enumerate() {
                let coord = (c / stride) % d[axis];
                let lo = coord.saturating_sub(reach);
                let hi = (coord + reach).min(d[axis] - 1);
                *n = (lo..=hi).any(|k| src[c - coord * stride + k * stride]);
            }
        }
        self.reach = near;
    }

    /// Integer cell coordinates of a point, clamped into the grid.
    #[inline(always)]
    pub fn cell_of(&self, p: Vec3A) -> [u32; 3] {
        let c = ((p - self.origin) * self.inv_cell).floor();
        [
            (c.x.max(0.0) as u32).min(self.dims[0] - 1),
            (c.y.max(0.0) as u32).min(self.dims[1] - 1),
            (c.z.max(0.0) as u32).min(self.dims[2] - 1),
        ]
    }

    #[inline(always)]
    fn linear(&self, c: [u32; 3]) -> usize {
        (c[2] as usize * self.dims[1] as usize + c[1] as usize) * self.dims[0] as usize
            + c[0] as usize
    }

    /// Bins `points` (counting sort by cell; deterministic) in a grid fitted to their bounding box, so its
    /// size follows the particles, not the domain. Queries from outside the box are clamped to its border
    /// cells, which still finds every neighbour.
    pub fn build(&mut self, points: &[Vec3A]) {
        let (min, max) = points.par_iter().map(|&p| (p, p)).reduce(
            || (Vec3A::splat(f32::MAX), Vec3A::splat(f32::MIN)),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
        let (min, max) = if points.is_empty() {
            (Vec3A::ZERO, Vec3A::ZERO)
        } else {
            (min, max)
        };
        self.origin = min;
        let ext = ((max - min) * self.inv_cell).floor() + Vec3A::ONE;
        self.dims = [ext.x as u32, ext.y as u32, ext.z as u32];
        let n = self.dims.iter().map(|&d| d as usize).product::<usize>();
        self.cell_start.clear();
        self.cell_start.resize(n + 1, 0);
        let cells: Vec<u32> = points
            .par_iter()
            .map(|&p| self.linear(self.cell_of(p)) as u32)
            .collect();
        for &c in &cells {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 1..self.cell_start.len() {
            self.cell_start[c] += self.cell_start[c - 1];
        }
        let mut fill = self.cell_start.clone();
        self.sorted.clear();
        // Padded like the coordinates (the lanes past the last point read these).
        self.sorted.resize(points.len() + LANES, u32::MAX);
        for (i, &c) in cells.iter().enumerate() {
            let slot = &mut fill[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
        for (axis, out) in [&mut self.xs, &mut self.ys, &mut self.zs]
            .into_iter()
            .enumerate()
        {
            out.clear();
            out.extend(
                self.sorted[..points.len()]
                    .iter()
                    .map(|&i| points[i as usize][axis]),
            );
            // Padding, so a test of LANES candidates from any point of the last row stays in bounds.
            out.extend([f32::INFINITY; LANES]);
        }
        self.reach.clear();
    }

    /// Bit k set for each candidate `first + k`, k < LANES, other than point `skip`, closer to `p` than
    /// sqrt(`r2`) (lanes past the end of a row are masked off by the caller). The squared distance is summed (x² + y²) + z², as
    /// `Vec3A::length_squared` sums it.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn mask(&self, p: Vec3A, r2: f32, skip: u32, first: usize) -> u32 {
        use std::arch::x86_64::*;
        let end = first + LANES;
        assert!(
            end <= self.xs.len()
                && end <= self.ys.len()
                && end <= self.zs.len()
                && end <= self.sorted.len()
        );
        // SAFETY: SSE and SSE2 are part of the x86_64 baseline, so the intrinsics are always available;
        // the assert above keeps the eight values read from each array in bounds (all are padded by LANES).
        unsafe {
            let (px, py, pz, r2) = (
                _mm_set1_ps(p.x),
                _mm_set1_ps(p.y),
                _mm_set1_ps(p.z),
                _mm_set1_ps(r2),
            );
            let test = |k: usize| {
                let dx = _mm_sub_ps(_mm_loadu_ps(self.xs.as_ptr().add(k)), px);
                let dy = _mm_sub_ps(_mm_loadu_ps(self.ys.as_ptr().add(k)), py);
                let dz = _mm_sub_ps(_mm_loadu_ps(self.zs.as_ptr().add(k)), pz);
                let d2 = _mm_add_ps(
                    _mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)),
                    _mm_mul_ps(dz, dz),
                );
                _mm_movemask_ps(_mm_cmplt_ps(d2, r2)) as u32
            };
            let skip = _mm_set1_epi32(skip as i32);
            let is_skip = |k: usize| {
                let j = _mm_loadu_si128(self.sorted.as_ptr().add(k) as *const __m128i);
                _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(j, skip))) as u32
            };
            (test(first) | (test(first + 4) << 4)) & !(is_skip(first) | (is_skip(first + 4) << 4))
        }
    }

    /// The same test, one candidate at a time.
    #[cfg(not(target_arch = "x86_64"))]
    #[inline(always)]
    fn mask(&self, p: Vec3A, r2: f32, skip: u32, first: usize) -> u32 {
        let mut bits = 0u32;
        for k in 0..LANES {
            if self.sorted[first + k] == skip {
                continue;
            }
            let (dx, dy, dz) = (
                self.xs[first + k] - p.x,
                self.ys[first + k] - p.y,
                self.zs[first + k] - p.z,
            );
            bits |= ((dx * dx + dy * dy + dz * dz < r2) as u32) << k;
        }
        bits
    }

    /// Calls `row(start, end)` for each of the 3 × 3 rows of 3 cells around p's cell a query scans (z,
    /// then y) with the range of `sorted` (and of the coordinate arrays) it covers.
    #[inline(always)]
    fn for_each_row(&self, p: Vec3A, mut row: impl FnMut(usize, usize)) {
        let c = self.cell_of(p);
        let reach = CELLS_PER_SUPPORT as u32;
        let lo = |a: u32| a.saturating_sub(reach);
        let hi = |a: u32, d: u32| (a + reach).min(d - 1);
        let (x0, x1) = (lo(c[0]) as usize, hi(c[0], self.dims[0]) as usize);
        for z in lo(c[2])..=hi(c[2], self.dims[2]) {
            for y in lo(c[1])..=hi(c[1], self.dims[1]) {
                let first = self.linear([0, y, z]);
                row(
                    self.cell_start[first + x0] as usize,
                    self.cell_start[first + x1 + 1] as usize,
                );
            }
        }
    }

    /// Appends to `out` every binned point j ≠ `skip` strictly within `sqrt(r2)` of `p`, scanning the
    /// 3 × 3 rows of 3 cells around p's cell (cells in z, y, x order, points by index inside a cell). A
    /// row is contiguous in the cell-sorted coordinate arrays, so it is tested in place, [`LANES`]
    /// candidates at a time, with no copy, and a test's hits are packed into `out` through [`COMPACT`]
    /// (about 30 neighbours among some 216 candidates).
    #[inline(always)]
    fn query(&self, p: Vec3A, r2: f32, skip: u32, out: &mut Vec<u32>) {
        self.for_each_row(p, |start, end| {
            // Branch-free compaction: each test's hits are written in lane order through the table
            // of bit patterns, all LANES slots at once, and the length advances by their count (a
            // loop over the set bits mispredicts its exit at about every test).
            out.reserve(end - start + LANES);
            let spare = out.spare_capacity_mut();
            let mut m = 0;
            let mut first = start;
            while first < end {
                let live = (end - first).min(LANES);
                let bits = self.mask(p, r2, skip, first) & ((1u32 << live) - 1);
                let order = &COMPACT[bits as usize];
                let src: &[u32; LANES] = self.sorted[first..first + LANES]
                    .try_into()
                    .expect("LANES entries");
                let dst: &mut [_; LANES] =
                    (&mut spare[m..m + LANES]).try_into().expect("LANES slots");
                for (d, &k) in dst.iter_mut().zip(order) {
                    d.write(src[k as usize % LANES]);
                }
                m += bits.count_ones() as usize;
                first += LANES;
            }
            // SAFETY: every test wrote the LANES slots from m on and m then grew by its hits, so the
            // first m slots are written. Hits are candidates tested, so m ≤ first − start <
            // end − start and m + LANES stays within the reserve.
            unsafe { out.set_len(out.len() + m) };
        });
    }

    /// [`Self::query`] with AVX2: one 8-lane register per test, and the hits packed by one lane
    /// permutation instead of eight moves. The same operations (no fused multiply-add: the squared
    /// distance is still (x² + y²) + z² rounded after each step), so the same lists, bit for bit.
    ///
    /// # Safety
    /// The CPU must have AVX2 (`is_x86_feature_detected!("avx2")`).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn query_avx2(&self, p: Vec3A, r2: f32, skip: u32, out: &mut Vec<u32>) {
        use std::arch::x86_64::*;
        let (px, py, pz, r2v) = (
            _mm256_set1_ps(p.x),
            _mm256_set1_ps(p.y),
            _mm256_set1_ps(p.z),
            _mm256_set1_ps(r2),
        );
        let skipv = _mm256_set1_epi32(skip as i32);
        self.for_each_row(p, |start, end| {
            out.reserve(end - start + LANES);
            let len = out.len();
            let dst = out.as_mut_ptr().add(len);
            let mut m = 0;
            let mut first = start;
            while first < end {
                let live = (end - first).min(LANES);
                assert!(
                    first + LANES <= self.xs.len()
                        && first + LANES <= self.ys.len()
                        && first + LANES <= self.zs.len()
                        && first + LANES <= self.sorted.len()
                );
                // SAFETY (this block and the store below): the assert keeps the eight values read
                // from each padded array in bounds; the store writes eight slots from len + m,
                // within the reserve as in `query` (m ≤ first − start).
                let dx = _mm256_sub_ps(_mm256_loadu_ps(self.xs.as_ptr().add(first)), px);
                let dy = _mm256_sub_ps(_mm256_loadu_ps(self.ys.as_ptr().add(first)), py);
                let dz = _mm256_sub_ps(_mm256_loadu_ps(self.zs.as_ptr().add(first)), pz);
                let d2 = _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                    _mm256_mul_ps(dz, dz),
                );
                let j = _mm256_loadu_si256(self.sorted.as_ptr().add(first) as *const __m256i);
                let near = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(d2, r2v)) as u32;
                let me =
                    _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(j, skipv))) as u32;
                let bits = near & !me & ((1u32 << live) - 1);
                let order = _mm256_cvtepu8_epi32(_mm_loadl_epi64(
                    COMPACT[bits as usize].as_ptr() as *const __m128i
                ));
                _mm256_storeu_si256(
                    dst.add(m) as *mut __m256i,
                    _mm256_permutevar8x32_epi32(j, order),
                );
                m += bits.count_ones() as usize;
                first += LANES;
            }
            // SAFETY: as in `query`: the first m slots from len are written.
            out.set_len(len + m);
        });
    }

    /// The distance from `p` to the nearest binned point, or `cap` where none is closer (`cap` at most the
    /// support the grid was made for).
    pub fn nearest(&self, p: Vec3A, cap: f32) -> f32 {
        let mut best = cap * cap;
        self.for_each_row(p, |start, end| {
            for k in start..end {
                let d = Vec3A::new(self.xs[k], self.ys[k], self.zs[k]) - p;
                best = best.min(d.length_squared());
            }
        });
        best.sqrt()
    }

    /// Neighbour lists of `queries` among the binned points within `radius` (strictly closer). With
    /// `skip_self`, query i never lists point i (queries == points).
    pub fn neighbours(&self, queries: &[Vec3A], radius: f32, skip_self: bool, out: &mut Csr) {
        self.neighbours_with(queries, radius, skip_self, has_avx2() && !force_sse(), out);
    }

    /// [`Self::neighbours`], with the AVX2 test if `avx2` (which the CPU must have) or the SSE one.
    fn neighbours_with(
        &self,
        queries: &[Vec3A],
        radius: f32,
        skip_self: bool,
        avx2: bool,
        out: &mut Csr,
    ) {
        assert!(!avx2 || has_avx2(), "AVX2 requested on a CPU without it");
        let r2 = radius * radius;
        let n_blocks = queries.len().div_ceil(CHUNK);
        out.blocks.resize_with(n_blocks, Vec::new);
        out.counts.resize_with(n_blocks, Vec::new);
        queries
            .par_chunks(CHUNK)
            .zip(out.blocks.par_iter_mut().zip(out.counts.par_iter_mut()))
            .enumerate()
            .for_each(|(ci, (chunk, (idx, counts)))| {
                idx.clear();
                counts.clear();
                for (k, &p) in chunk.iter().enumerate() {
                    let i = (ci * CHUNK + k) as u32;
                    if !self.reach.is_empty() && !self.reach[self.linear(self.cell_of(p))] {
                        counts.push(0);
                        continue;
                    }
                    let before = idx.len();
                    let skip = if skip_self { i } else { u32::MAX };
                    match avx2 {
                        // SAFETY: the CPU has AVX2 (asserted above).
                        #[cfg(target_arch = "x86_64")]
                        true => unsafe { self.query_avx2(p, r2, skip, idx) },
                        _ => self.query(p, r2, skip, idx),
                    }
                    counts.push((idx.len() - before) as u32);
                }
            });
        out.offsets.clear();
        out.offsets.reserve(queries.len() + 1);
        out.offsets.push(0);
        let mut total = 0u32;
        for counts in &out.counts {
            for &c in counts {
                total += c;
                out.offsets.push(total);
            }
        }
    }
}

/// Whether the CPU has AVX2 (the neighbour test then runs eight lanes in one register).
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// Whether `HYSPH_NO_AVX2` is set: the search then takes the SSE path even on a CPU with AVX2 (to compare
/// the two, which give the same lists).
fn force_sse() -> bool {
    static NO_AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *NO_AVX2.get_or_init(|| std::env::var_os("HYSPH_NO_AVX2").is_some())
}

/// Interleaves the low 10 bits of x, y, z into a 30-bit Morton (z-order) code.
pub fn morton(c: [u32; 3]) -> u32 {
    fn spread(mut v: u32) -> u32 {
        v &= 0x3ff;
        v = (v | (v << 16)) & 0x030000ff;
        v = (v | (v << 8)) & 0x0300f00f;
        v = (v | (v << 4)) & 0x030c30c3;
        v = (v | (v << 2)) & 0x09249249;
        v
    }
    spread(c[0]) | (spread(c[1]) << 1) | (spread(c[2]) << 2)
}

/// The permutation that orders `points` along a z-order curve of the grid's cells (ties by index, so the
/// order is unique): `perm[new] = old`.
pub fn z_order(grid: &UniformGrid, points: &[Vec3A]) -> Vec<u32> {
    let mut keys: Vec<(u32, u32)> = points
        .par_iter()
        .enumerate()
        .map(|(i, &p)| (morton(grid.cell_of(p)), i as u32))
        .collect();
    keys.par_sort_unstable();
    keys.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute(points: &[Vec3A], queries: &[Vec3A], r: f32, skip_self: bool) -> Vec<Vec<u32>> {
        queries
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let mut v: Vec<u32> = (0..points.len() as u32)
                    .filter(|&j| {
                        !(skip_self && j as usize == i)
                            && (points[j as usize] - *q).length_squared() < r * r
                    })
                    .collect();
                v.sort();
                v
            })
            .collect()
    }

    fn sorted_lists(csr: &Csr) -> Vec<Vec<u32>> {
        (0..csr.len())
            .map(|i| {
                let mut v = csr.of(i).to_vec();
                v.sort();
                v
            })
            .collect()
    }

    /// The AVX2 test and the SSE test give the same lists, in the same order, fluid–fluid and against a
    /// second point set, so a run does not depend on the CPU it runs on.
    #[test]
    fn avx2_and_sse_give_the_same_lists() {
        if !has_avx2() {
            eprintln!("no AVX2 on this CPU: only the SSE path runs");
            return;
        }
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut cloud = |n: usize| -> Vec<Vec3A> {
            (0..n)
                .map(|_| Vec3A::new(rng.gen(), rng.gen(), rng.gen()) * 0.6)
                .collect()
        };
        let (points, others) = (cloud(4000), cloud(1500));
        for h in [0.05, 0.08, 0.13] {
            let mut grid = UniformGrid::new(h);
            grid.build(&points);
            let mut other = UniformGrid::new(h);
            other.build(&others);
            for (g, skip) in [(&grid, true), (&other, false)] {
                let (mut a, mut b) = (Csr::default(), Csr::default());
                g.neighbours_with(&points, h, skip, true, &mut a);
                g.neighbours_with(&points, h, skip, false, &mut b);
                assert_eq!(a.offsets, b.offsets, "h = {h}");
                assert!(a.pairs() > 0);
                for i in 0..points.len() {
                    assert_eq!(a.of(i), b.of(i), "h = {h}, query {i}");
                }
            }
        }
    }

    #[test]
    fn grid_search_equals_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let min = Vec3A::new(-1.0, 0.0, -0.5);
        let max = Vec3A::new(1.0, 1.0, 0.5);
        let r = 0.13;
        let pts: Vec<Vec3A> = (0..3000)
            .map(|_| {
                Vec3A::new(
                    rng.gen_range(-1.0..1.0),
                    rng.gen_range(0.0..1.0),
                    rng.gen_range(-0.5..0.5),
                )
            })
            .collect();
        let others: Vec<Vec3A> = (0..700)
            .map(|_| {
                Vec3A::new(
                    rng.gen_range(-1.1..1.1),
                    rng.gen_range(-0.1..1.1),
                    rng.gen_range(-0.6..0.6),
                )
            })
            .collect();
        let _ = (min, max);
        let mut grid = UniformGrid::new(r);
        grid.build(&pts);
        let mut csr = Csr::default();
        grid.neighbours(&pts, r, true, &mut csr);
        assert_eq!(sorted_lists(&csr), brute(&pts, &pts, r, true));
        // Queries from another set (fluid → boundary), some outside the grid box.
        grid.neighbours(&others, r, false, &mut csr);
        assert_eq!(sorted_lists(&csr), brute(&pts, &others, r, false));
        // The same with the reach marks that let far queries skip the scan.
        grid.mark_reach();
        grid.neighbours(&others, r, false, &mut csr);
        assert_eq!(sorted_lists(&csr), brute(&pts, &others, r, false));
        let sparse: Vec<Vec3A> = pts.iter().step_by(50).copied().collect();
        grid.build(&sparse);
        grid.mark_reach();
        grid.neighbours(&others, r, false, &mut csr);
        assert_eq!(sorted_lists(&csr), brute(&sparse, &others, r, false));

        // After a z-order re-sort the lists are the same sets, relabelled.
        let perm = z_order(&grid, &pts);
        let resorted: Vec<Vec3A> = perm.iter().map(|&o| pts[o as usize]).collect();
        grid.build(&resorted);
        grid.neighbours(&resorted, r, true, &mut csr);
        assert_eq!(sorted_lists(&csr), brute(&resorted, &resorted, r, true));
        let mut seen = vec![false; pts.len()];
        perm.iter().for_each(|&o| seen[o as usize] = true);
        assert!(seen.iter().all(|&s| s), "z_order is a permutation");
    }

    /// Points of a lattice of spacing h/2 sit exactly on cell borders; pairs just under h apart must be found.
    #[test]
    fn lattice_points_on_cell_borders() {
        let d = 0.025f32;
        let pts: Vec<Vec3A> = (0..1000)
            .map(|q| Vec3A::new((q % 10) as f32, ((q / 10) % 10) as f32, (q / 100) as f32) * d)
            .collect();
        let shifted: Vec<Vec3A> = pts.iter().map(|p| *p + Vec3A::splat(0.5 * d)).collect();
        let mut grid = UniformGrid::new(2.0 * d);
        grid.build(&pts);
        let mut csr = Csr::default();
        grid.neighbours(&pts, 2.0 * d, true, &mut csr);
        assert_eq!(sorted_lists(&csr), brute(&pts, &pts, 2.0 * d, true));
        grid.neighbours(&shifted, 2.0 * d, false, &mut csr);
        assert_eq!(sorted_lists(&csr), brute(&pts, &shifted, 2.0 * d, false));
    }

    /// Rows of many candidates (a lattice of spacing h/8: some 20 points per row of cells), so the hits
    /// of several tests of one row are packed after each other; and queries into an unbuilt and an empty
    /// grid find nothing.
    #[test]
    fn dense_rows_and_empty_grids() {
        let h = 0.1f32;
        let pts: Vec<Vec3A> = (0..4096)
            .map(|q| {
                Vec3A::new((q % 16) as f32, ((q / 16) % 16) as f32, (q / 256) as f32) * (h / 8.0)
            })
            .collect();
        let mut grid = UniformGrid::new(h);
        let mut csr = Csr::default();
        grid.neighbours(&pts[..10], h, false, &mut csr);
        assert_eq!(csr.pairs(), 0, "an unbuilt grid has no points");
        grid.build(&[]);
        grid.neighbours(&pts[..10], h, false, &mut csr);
        assert_eq!((csr.len(), csr.pairs()), (10, 0));
        grid.build(&pts);
        grid.neighbours(&pts, h, true, &mut csr);
        assert!(
            csr.of(8 + 16 * 8 + 256 * 8).len() > 1000,
            "the centre point has over 1000 neighbours"
        );
        assert_eq!(sorted_lists(&csr), brute(&pts, &pts, h, true));
    }

    #[test]
    fn morton_interleaves() {
        assert_eq!(morton([1, 0, 0]), 1);
        assert_eq!(morton([0, 1, 0]), 2);
        assert_eq!(morton([0, 0, 1]), 4);
        assert_eq!(morton([3, 3, 3]), 63);
    }

    /// The nearest binned point's distance matches a brute-force search, capped, also for queries
    /// outside the points' box.
    #[test]
    fn nearest_matches_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let points: Vec<Vec3A> = (0..300)
            .map(|_| Vec3A::new(rng.gen(), rng.gen(), rng.gen()))
            .collect();
        let cap = 0.15;
        let mut grid = UniformGrid::new(cap);
        grid.build(&points);
        for _ in 0..500 {
            let q = Vec3A::new(rng.gen(), rng.gen(), rng.gen()) * 1.6 - Vec3A::splat(0.3);
            let brute = (points.iter())
                .map(|p| (*p - q).length())
                .fold(cap, f32::min);
            assert_eq!(grid.nearest(q, cap), brute, "at {q}");
        }
    }
}
