//! A sea summed from several Tessendorf tiles, the cascades, so that it never repeats. Cascade c is a tile
//! of side L_c = L_0 ρ^c with ρ = φ^(−1/4) (φ the golden ratio, so no two sides have a rational ratio). Its
//! band is the wavenumbers its grid resolves, from [`MIN_WAVES`] wavelengths per side to its grid's
//! reach (the largest tile from 0); where n bands overlap, each of those tiles holds 1/n of the
//! spectrum's variance, with its own random amplitudes. The sum is a Gaussian sea with the spectrum: the
//! long waves in the large tiles, the short ones in the small, and the peak, which every grid resolves,
//! shared by all. Each tile repeats with its side; the sum does not, and a shift by one side leaves the
//! sea correlated with itself by about that tile's share of the variance, 1/C near the peak
//! (docs/waves.md, "The far field").
//!
//! Each grid is turned by its own angle ([`turn`]), so that the rows of waves along one grid axis do not
//! line up over the cascades either.
//!
//! One cascade (C = 1) is the lone tile of [`Tile`], band [0, ∞), unturned, bit for bit.

use super::spectrum::{wavenumber, Spectrum};
use super::tile::{self, expected_m0, Surface, Tile, TileError, TileParams, WHOLE_SPECTRUM};
use super::{Kinematics, Omnidirectional};
use std::f64::consts::PI;

/// ρ = L_{c+1}/L_c = φ^(−1/4): no ratio of two sides, a power of φ^(1/4), is rational.
pub const RATIO: f64 = 0.886_651_779_253_239_6;

/// A sea's tiles before they are drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct SeaParams {
    /// C, the number of cascades (≥ 1).
    pub cascades: usize,
    /// L_0, the largest tile's side (m).
    pub size: f64,
    /// N, grid points per side of every tile.
    pub n: usize,
    /// Water depth d (m), `f64::INFINITY` for deep water.
    pub depth: f64,
    /// λ, the factor on the horizontal displacement.
    pub choppiness: f64,
    /// The scene seed.
    pub seed: u64,
}

/// The sides L_c = L_0 ρ^c (m), largest first.
pub fn sizes(size: f64, cascades: usize) -> Vec<f64> {
    (0..cascades).map(|c| size * RATIO.powi(c as i32)).collect()
}

/// The largest |k| a tile of side `size` and `n` points holds along an axis, (N/2 − 1) 2π/L (rad/m).
pub fn reach(size: f64, n: usize) -> f64 {
    (n as f64 / 2.0 - 1.0) * 2.0 * PI / size
}

/// The wavenumber of S(k)'s peak (rad/m): the largest S(k) on a log grid of 20 000 points over
/// [1e-4, 1e4] rad/m; for JONSWAP and Pierson–Moskowitz the wavenumber of ωp = 2π/Tp.
pub fn peak_wavenumber(spectrum: &Spectrum, depth: f64) -> f64 {
    if let Omnidirectional::Jonswap { tp, .. } = spectrum.omni {
        return wavenumber(2.0 * PI / tp, depth);
    }
    let k = |p: usize| 10f64.powf(-4.0 + 8.0 * p as f64 / 20_000.0);
    let best = (0..=20_000).max_by(|&a, &b| {
        let (sa, sb) = (
            spectrum.wavenumber_density(k(a), depth),
            spectrum.wavenumber_density(k(b), depth),
        );
        sa.total_cmp(&sb).then(b.cmp(&a))
    });
    k(best.unwrap_or(0))
}

/// The fewest wavelengths of a wave across a tile that holds it: below that its directions are too
/// coarse a fan (a wave of 4 wavelengths per tile can point only in the grid's few directions).
pub const MIN_WAVES: f64 = 4.0;

/// Each cascade's band: tile c of side L_c holds [MIN_WAVES · 2π/L_c, [`reach`]) (the largest tile from
/// 0, the smallest up to ∞ then clipped by its grid), so at every k the tiles whose grids resolve it share
/// its variance.
pub fn bands(sizes: &[f64], n: usize) -> Vec<[f64; 2]> {
    let c = sizes.len();
    if c <= 1 {
        return vec![WHOLE_SPECTRUM];
    }
    (0..c)
        .map(|i| {
            let lo = if i == 0 {
                0.0
            } else {
                MIN_WAVES * 2.0 * PI / sizes[i]
            };
            let hi = if i == c - 1 {
                f64::INFINITY
            } else {
                reach(sizes[i], n)
            };
            [lo, hi]
        })
        .collect()
}

/// Each cascade's tile parameters: side L_c, its band and the others' ([`bands`]), its stream.
pub fn tile_params(p: &SeaParams) -> Vec<TileParams> {
    let sizes = sizes(p.size, p.cascades);
    let bands = bands(&sizes, p.n);
    sizes
        .iter()
        .enumerate()
        .map(|(c, &size)| TileParams {
            n: p.n,
            size,
            depth: p.depth,
            choppiness: p.choppiness,
            seed: p.seed,
            band: bands[c],
            shared_with: (bands.iter().enumerate())
                .filter(|&(o, _)| o != c)
                .map(|(_, &b)| b)
                .collect(),
            rotation: turn(c),
            cascade: c as u32,
        })
        .collect()
}

/// Cascade c's grid turn α_c = frac(c (φ − 1)) · 90° (rad): the grids' rows point in directions no two
/// tiles share (a grid looks the same turned by 90°), so no row of waves along a grid axis (k_z = 0,
/// the same at every z) adds up over the cascades, and each tile repeats along axes of its own. 0 for
/// the first.
pub fn turn(c: usize) -> f64 {
    let golden = 0.618_033_988_749_894_9;
    (c as f64 * golden).fract() * 0.5 * PI
}

/// Hs = 4 √m0 the cascades hold in expectation ([`expected_m0`] summed): the spectrum's Hs less what no
/// grid carries (waves longer than the largest tile, shorter than the smallest's reach, or beyond a
/// tile's reach inside its band).
pub fn expected_hs(spectrum: &Spectrum, p: &SeaParams) -> f64 {
    let m0: f64 = tile_params(p)
        .iter()
        .map(|t| expected_m0(spectrum, t))
        .sum();
    4.0 * m0.sqrt()
}

/// The sea: its tiles, largest first.
#[derive(Clone)]
pub struct Sea {
    pub tiles: Vec<Tile>,
}

/// The sea's fields summed over its cascades at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point {
    /// η (m).
    pub elevation: f64,
    /// D (x, z) (m).
    pub displacement: [f64; 2],
    /// (∂η/∂x, ∂η/∂z).
    pub slope: [f64; 2],
    /// (∂Dx/∂x, ∂Dz/∂z, ∂Dx/∂z).
    pub strain: [f64; 3],
}

impl Point {
    /// The unit normal (−∂η/∂x, 1, −∂η/∂z)/|…| (Tessendorf eq. 44).
    pub fn normal(&self) -> [f64; 3] {
        let [sx, sz] = self.slope;
        let len = (sx * sx + 1.0 + sz * sz).sqrt();
        [-sx / len, 1.0 / len, -sz / len]
    }

    /// J of the summed displacement (Tessendorf eq. 45).
    pub fn jacobian(&self) -> f64 {
        tile::jacobian(&self.strain)
    }
}

/// Where `v` (in grid spacings) falls between grid points: the lower point and the weight of the upper
/// one; within 1e-9 of a grid point it is that point exactly, so a mesh on a tile's own lattice takes the
/// tile's values bit for bit.
fn cell(v: f64) -> (i64, f64) {
    let i = v.floor();
    let t = v - i;
    if t < 1e-9 {
        (i as i64, 0.0)
    } else if t > 1.0 - 1e-9 {
        (i as i64 + 1, 0.0)
    } else {
        (i as i64, t)
    }
}

/// The fields of `surfaces` (one per cascade, any sizes and turns) summed at world (x, z): each tile's
/// bilinear interpolation on its periodic grid at the point's coordinates on the tile's axes
/// ([`tile::to_tile`]), its vectors turned back to world x–z, added in cascade order.
pub fn sample(surfaces: &[Surface], x: f64, z: f64) -> Point {
    let mut p = Point::default();
    for s in surfaces {
        let n = s.n as i64;
        let dx = s.size / s.n as f64;
        let local = tile::to_tile(s.rotation, [x, z]);
        let ((i, tx), (j, tz)) = (cell(local[0] / dx), cell(local[1] / dx));
        let at = |a: i64, b: i64| (b.rem_euclid(n) * n + a.rem_euclid(n)) as usize;
        let corners = [
            (at(i, j), (1.0 - tx) * (1.0 - tz)),
            (at(i + 1, j), tx * (1.0 - tz)),
            (at(i, j + 1), (1.0 - tx) * tz),
            (at(i + 1, j + 1), tx * tz),
        ];
        let value = |f: &dyn Fn(usize) -> f64| {
            if tx == 0.0 && tz == 0.0 {
                f(corners[0].0)
            } else {
                corners.iter().map(|&(q, w)| w * f(q)).sum()
            }
        };
        p.elevation += value(&|q| s.elevation[q]);
        let pair = |f: &dyn Fn(usize) -> [f64; 2]| {
            tile::to_world(s.rotation, [value(&|q| f(q)[0]), value(&|q| f(q)[1])])
        };
        let (d, slope) = (pair(&|q| s.displacement[q]), pair(&|q| s.slope[q]));
        let e = tile::strain_to_world(
            s.rotation,
            [
                value(&|q| s.strain[q][0]),
                value(&|q| s.strain[q][1]),
                value(&|q| s.strain[q][2]),
            ],
        );
        for a in 0..2 {
            p.displacement[a] += d[a];
            p.slope[a] += slope[a];
        }
        for (sum, v) in p.strain.iter_mut().zip(e) {
            *sum += v;
        }
    }
    p
}

impl Sea {
    /// Draws every cascade's tile ([`tile_params`]).
    pub fn new(spectrum: &Spectrum, params: &SeaParams) -> Result<Sea, TileError> {
        let tiles = tile_params(params)
            .into_iter()
            .map(|t| Tile::new(spectrum, t))
            .collect::<Result<_, _>>()?;
        Ok(Sea { tiles })
    }

    /// Every cascade's fields at time t, largest tile first.
    pub fn surfaces(&self, t: f64) -> Vec<Surface> {
        self.tiles.iter().map(|tile| tile.surface(t)).collect()
    }

    /// Every wave of every cascade, cascade after cascade ([`Kinematics::from_tile`]).
    pub fn kinematics(&self) -> Kinematics {
        let mut all = Kinematics::from_tile(&self.tiles[0]);
        for tile in &self.tiles[1..] {
            all.components
                .extend(Kinematics::from_tile(tile).components);
        }
        all
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocean::spectrum::Spreading;

    /// The lighthouse shot's sea: JONSWAP Hs = 0.2 m, Tp = 1.35 s, γ = 3.3, s = 10, 0.48 m deep.
    fn shot() -> (Spectrum, SeaParams) {
        let s = Spectrum::jonswap(0.2, 1.35, 3.3, Spreading::new(10.0, 0.0));
        let depth = 0.48;
        let lp = 2.0 * PI / peak_wavenumber(&s, depth);
        let p = SeaParams {
            cascades: 8,
            size: 40.0 * lp,
            n: 128,
            depth,
            choppiness: 0.8,
            seed: 7,
        };
        (s, p)
    }

    #[test]
    fn every_wavenumber_up_to_the_reach_has_a_tile_and_the_shares_add_to_one() {
        let (_, p) = shot();
        let tiles = tile_params(&p);
        assert_eq!(tiles.len(), 8);
        assert_eq!(tiles[0].band[0], 0.0);
        assert_eq!(tiles[7].band[1], f64::INFINITY);
        let top = reach(tiles[7].size, p.n);
        for step in 1..2000 {
            let k = top * step as f64 / 2000.0;
            let holders: Vec<_> = tiles
                .iter()
                .filter(|t| k >= t.band[0] && k < t.band[1])
                .collect();
            assert!(!holders.is_empty(), "no tile holds k = {k}");
            for t in &holders {
                let others = t
                    .shared_with
                    .iter()
                    .filter(|b| k >= b[0] && k < b[1])
                    .count();
                assert_eq!(others + 1, holders.len());
                assert!(k <= reach(t.size, t.n), "{k} beyond the grid of {t:?}");
                let waves = k * t.size / (2.0 * PI);
                assert!(
                    t.cascade == 0 || waves >= MIN_WAVES * (1.0 - 1e-12),
                    "{waves} waves"
                );
            }
        }
        // The peak is resolved by every tile.
        let kp = peak_wavenumber(&shot().0, p.depth);
        assert!(tiles.iter().all(|t| kp >= t.band[0] && kp < t.band[1]));
    }

    #[test]
    fn the_cascades_hold_the_spectrums_hs() {
        let (s, p) = shot();
        let hs = expected_hs(&s, &p);
        assert!((hs / 0.2 - 1.0).abs() < 0.02, "Hs {hs} of 0.2");
    }

    #[test]
    fn one_cascade_is_the_lone_tile() {
        let (s, mut p) = shot();
        p.cascades = 1;
        let sea = Sea::new(&s, &p).unwrap();
        let lone = Tile::new(
            &s,
            TileParams {
                n: p.n,
                size: p.size,
                depth: p.depth,
                choppiness: p.choppiness,
                seed: p.seed,
                band: WHOLE_SPECTRUM,
                shared_with: Vec::new(),
                rotation: 0.0,
                cascade: 0,
            },
        )
        .unwrap();
        assert_eq!(sea.tiles[0].surface(2.5), lone.surface(2.5));
    }

    #[test]
    fn a_sample_at_a_grid_point_is_the_sum_of_the_tiles_there() {
        let (s, p) = shot();
        let sea = Sea::new(&s, &p).unwrap();
        let surfaces = sea.surfaces(1.0);
        let s0 = &surfaces[0];
        let dx = s0.size / s0.n as f64;
        let kin = sea.kinematics();
        for (i, j) in [(0, 0), (5, 17), (127, 3)] {
            let (x, z) = (i as f64 * dx, j as f64 * dx);
            let point = sample(&surfaces, x, z);
            let direct = kin.elevation(x, z, 1.0);
            // Bilinear in the smaller tiles, exact in the largest: compare with the direct sum loosely,
            // and the largest tile's own value exactly.
            assert!(
                (point.elevation - direct).abs() < 0.02,
                "{point:?} {direct}"
            );
            assert_eq!(
                sample(&surfaces[..1], x, z).elevation,
                s0.elevation[j * 128 + i]
            );
        }
    }
}
