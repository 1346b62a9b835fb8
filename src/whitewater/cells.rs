//! Neighbour sums for many points, grouped by grid cell: each cell's 27-cell neighbourhood is looked up
//! once for all the points in it ([`crate::surface::grid::Around`]). The neighbours of a point come in
//! the grid's fixed order whatever the grouping, so results are the same bytes on any thread count.

use crate::surface::grid::{Around, Grid};
use glam::Vec3A;
use rayon::prelude::*;

/// `f(i, neighbourhood of point i's cell)` for every point, in point order.
pub fn map_by_cell<T: Send>(
    grid: &Grid,
    points: &[Vec3A],
    f: impl Fn(usize, &Around) -> T + Sync,
) -> Vec<T> {
    let mut keyed: Vec<([i32; 3], u32)> = points
        .par_iter()
        .enumerate()
        .map(|(i, p)| (grid.cell(*p), i as u32))
        .collect();
    keyed.par_sort_unstable();
    let mut starts: Vec<usize> = (0..keyed.len())
        .filter(|&k| k == 0 || keyed[k - 1].0 != keyed[k].0)
        .collect();
    starts.push(keyed.len());
    let done: Vec<(u32, T)> = starts
        .par_windows(2)
        .flat_map_iter(|w| {
            let group = &keyed[w[0]..w[1]];
            let around = grid.around(group[0].0);
            let f = &f;
            group
                .iter()
                .map(move |&(_, i)| (i, f(i as usize, &around)))
                .collect::<Vec<_>>()
        })
        .collect();
    let mut out: Vec<Option<T>> = (0..points.len()).map(|_| None).collect();
    for (i, t) in done {
        out[i as usize] = Some(t);
    }
    out.into_iter()
        .map(|t| t.expect("every point is in one group"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grouped_sums_equal_the_plain_query() {
        let x: Vec<Vec3A> = (0..2000)
            .map(|i| {
                let f = i as f32;
                Vec3A::new((f * 0.37).sin(), (f * 0.11).cos(), (f * 0.73).sin() * 0.5)
            })
            .collect();
        let grid = Grid::new(&x, 0.2);
        let queries: Vec<Vec3A> = x.iter().step_by(3).map(|p| *p * 0.9).collect();
        let grouped = map_by_cell(&grid, &queries, |i, around| {
            let mut sum = Vec3A::ZERO;
            around.for_each_within(&x, queries[i], 0.2, |_, d, d2| sum += d * d2);
            sum
        });
        let plain: Vec<Vec3A> = queries
            .iter()
            .map(|q| {
                let mut sum = Vec3A::ZERO;
                grid.for_each_within(&x, *q, 0.2, |_, d, d2| sum += d * d2);
                sum
            })
            .collect();
        assert_eq!(
            grouped, plain,
            "bit for bit: the same neighbours in the same order"
        );
    }
}
