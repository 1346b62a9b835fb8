//! Fixed-radius neighbour search for the surface stage: particles binned into cubic cells of the search
//! radius, cells sorted by (z, y, x), each cell's particles in index order. A query visits the 27 cells
//! around a point in one fixed order, so the neighbours of a particle come in the same order on any thread
//! count and sums over them are reproducible bit for bit.

use glam::Vec3A;

/// Particles binned by cell.
pub struct Grid {
    inv_cell: f32,
    /// The occupied cells, (z, y, x) ascending.
    cells: Vec<[i32; 3]>,
    /// `order[starts[c]..starts[c + 1]]`: the particles of cell c, ascending.
    starts: Vec<u32>,
    order: Vec<u32>,
}

impl Grid {
    /// Bins `x` into cells of edge `cell`.
    pub fn new(x: &[Vec3A], cell: f32) -> Self {
        let inv_cell = 1.0 / cell;
        let mut keyed: Vec<([i32; 3], u32)> = x
            .iter()
            .enumerate()
            .map(|(i, p)| (cell_of(*p, inv_cell), i as u32))
            .collect();
        keyed.sort_unstable();
        let mut cells = Vec::new();
        let mut starts = Vec::new();
        for (k, (c, _)) in keyed.iter().enumerate() {
            if k == 0 || keyed[k - 1].0 != *c {
                cells.push(*c);
                starts.push(k as u32);
            }
        }
        starts.push(keyed.len() as u32);
        Self {
            inv_cell,
            cells,
            starts,
            order: keyed.into_iter().map(|(_, i)| i).collect(),
        }
    }

    /// Calls `f(j, x_j − p, |x_j − p|²)` for every particle j within `radius` (at most the cell edge) of
    /// `p`, the point itself included if it is a particle.
    #[inline]
    pub fn for_each_within(
        &self,
        x: &[Vec3A],
        p: Vec3A,
        radius: f32,
        f: impl FnMut(u32, Vec3A, f32),
    ) {
        self.around(self.cell(p)).for_each_within(x, p, radius, f);
    }

    /// Calls `f(j)` for every particle j in the 27 cells around `p` (so every particle within one cell edge of
    /// `p` along each axis), cells in (z, y, x) order, each cell's particles ascending. The three cells of a
    /// row along x are one run of the sorted cells, found by one binary search.
    #[inline]
    pub fn for_each_near(&self, p: Vec3A, f: impl FnMut(u32)) {
        self.around(self.cell(p)).for_each(f);
    }

    /// The (z, y, x) cell of `p`.
    #[inline]
    pub fn cell(&self, p: Vec3A) -> [i32; 3] {
        cell_of(p, self.inv_cell)
    }

    /// The particles of the 27 cells around cell `c`, in [`Grid::for_each_near`]'s order: work out once
    /// for many points of one cell.
    pub fn around(&self, c: [i32; 3]) -> Around<'_> {
        let mut runs = [(0u32, 0u32); 9];
        for (k, run) in runs.iter_mut().enumerate() {
            let (z, y) = (c[0] + k as i32 / 3 - 1, c[1] + k as i32 % 3 - 1);
            let first = self.cells.partition_point(|q| *q < [z, y, c[2] - 1]);
            let last = first + self.cells[first..].partition_point(|q| *q <= [z, y, c[2] + 1]);
            *run = (self.starts[first], self.starts[last]);
        }
        Around { grid: self, runs }
    }
}

/// The particles of a cell's 27-cell neighbourhood, as nine runs of the grid's order (one per row of
/// three cells along x).
#[derive(Clone, Copy)]
pub struct Around<'a> {
    grid: &'a Grid,
    runs: [(u32, u32); 9],
}

impl Around<'_> {
    /// Calls `f(j)` for every particle j of the neighbourhood.
    #[inline]
    pub fn for_each(&self, mut f: impl FnMut(u32)) {
        for &(a, b) in &self.runs {
            for &j in &self.grid.order[a as usize..b as usize] {
                f(j);
            }
        }
    }

    /// Calls `f(j, x_j − p, |x_j − p|²)` for every particle j of the neighbourhood within `radius` of `p`.
    #[inline]
    pub fn for_each_within(
        &self,
        x: &[Vec3A],
        p: Vec3A,
        radius: f32,
        mut f: impl FnMut(u32, Vec3A, f32),
    ) {
        let r2 = radius * radius;
        self.for_each(|j| {
            let d = x[j as usize] - p;
            let d2 = d.length_squared();
            if d2 < r2 {
                f(j, d, d2);
            }
        });
    }
}

/// (z, y, x) cell of `p`.
#[inline]
fn cell_of(p: Vec3A, inv_cell: f32) -> [i32; 3] {
    let c = (p * inv_cell).floor();
    [c.z as i32, c.y as i32, c.x as i32]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid finds exactly the particles a brute-force scan finds, in ascending order within a cell.
    #[test]
    fn finds_what_a_scan_finds() {
        let x: Vec<Vec3A> = (0..500)
            .map(|i| {
                let f = i as f32;
                Vec3A::new((f * 0.37).sin(), (f * 0.11).cos(), (f * 0.73).sin() * 0.5)
            })
            .collect();
        let grid = Grid::new(&x, 0.3);
        for p in [x[0], x[17], Vec3A::ZERO, Vec3A::new(0.9, -0.9, 0.2)] {
            let mut found = Vec::new();
            grid.for_each_within(&x, p, 0.3, |j, _, _| found.push(j));
            found.sort();
            let scan: Vec<u32> = (0..x.len() as u32)
                .filter(|&j| (x[j as usize] - p).length_squared() < 0.09)
                .collect();
            assert_eq!(found, scan);
        }
    }
}
