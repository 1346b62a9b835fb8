//! Tessendorf's FFT ocean (Tessendorf 2001, "Simulating Ocean Water", §4): a periodic tile of size L on
//! an N × N grid whose elevation, choppy displacement, normals and Jacobian at time t are inverse FFTs of
//! the spectral amplitudes h(k, t).
//!
//! Grid: point (i, j) is at x = i L/N, z = j L/N, stored at index j N + i. Wave vectors are
//! k = (2π/L)(m, n) with m, n ∈ [−N/2, N/2), array index m mod N. The Nyquist row and column
//! (m or n = −N/2) and k = 0 carry no wave, so every wave's −k is on the grid too and the field is real.
//!
//! Amplitudes (Tessendorf eq. 42, with the variance split between k and −k so the tile has the
//! spectrum's m0): h0(k) = (ξr + i ξi)/√2 · √(F(k) Δk² / 2), with F(k) = S(|k|, θ)/|k| the spectrum per
//! unit area of the k plane, Δk = 2π/L, and ξr, ξi independent standard normals. Then
//! h(k, t) = h0(k) e^{−iωt} + conj(h0(−k)) e^{iωt} (Tessendorf eq. 43, with the sign of t chosen so that
//! each wave travels along +k, i.e. towards the spreading's θ0), and Σ_k E|h(k, t)|² = Σ_k F Δk² ≈ m0.

use super::spectrum::{dispersion, Spectrum};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::PI;
use std::sync::Arc;

/// The ChaCha stream of the tile's amplitudes: the scene seed picks the key, this the stream, so other
/// random uses of the same seed never share numbers with it.
pub const AMPLITUDE_STREAM: u64 = 0x6f63_6561_6e68_3030; // "oceanh00"

/// What a tile is made from.
#[derive(Clone, Debug, PartialEq)]
pub struct TileParams {
    /// N, points per side (even, ≥ 4).
    pub n: usize,
    /// L, the side (m).
    pub size: f64,
    /// Water depth d (m), `f64::INFINITY` for deep water.
    pub depth: f64,
    /// λ, the factor on the horizontal displacement (0: no chop; about 1: Gerstner-like crests).
    pub choppiness: f64,
    /// The scene seed.
    pub seed: u64,
    /// The wavenumbers this tile holds, [k_lo, k_hi) in rad/m ([`super::cascade`]); [`WHOLE_SPECTRUM`]
    /// for a tile that holds every wave its grid can.
    pub band: [f64; 2],
    /// The bands of the other tiles of the same sea: where n of them hold |k| too, this tile holds
    /// 1/(n + 1) of the spectrum's variance there ([`super::cascade`]); empty for a lone tile.
    pub shared_with: Vec<[f64; 2]>,
    /// α, the grid's turn in the x–z plane (rad, from +x towards +z): the tile's own axes point along
    /// (cos α, sin α) and (−sin α, cos α) in the world ([`Surface`] holds its fields on those axes).
    pub rotation: f64,
    /// Which cascade of a sea this tile is (0 for a lone tile): it picks the amplitudes' stream, so the
    /// cascades of one seed draw independent numbers.
    pub cascade: u32,
}

/// The band of a tile that holds the whole spectrum.
pub const WHOLE_SPECTRUM: [f64; 2] = [0.0, f64::INFINITY];

/// A tile's parameters that cannot make a tile.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum TileError {
    #[error("ocean tile: n = {0} must be even and at least 4")]
    BadN(usize),
    #[error("ocean tile: size = {0} m must be positive and finite")]
    BadSize(f64),
    #[error("ocean tile: depth = {0} m must be positive (or infinite)")]
    BadDepth(f64),
}

/// The tile: the amplitudes h0(k), the wave vectors and their ω(|k|), and the planned FFT of length N.
#[derive(Clone)]
pub struct Tile {
    pub params: TileParams,
    h0: Vec<Complex64>,
    k: Vec<[f64; 2]>,
    omega: Vec<f64>,
    fft: Arc<dyn Fft<f64>>,
}

/// The tile's fields at one time, on the grid (index j N + i).
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    pub n: usize,
    pub size: f64,
    /// The tile's turn α ([`TileParams::rotation`]): grid point (i, j) is at i L/N (cos α, sin α) +
    /// j L/N (−sin α, cos α), and the vectors below are on those axes.
    pub rotation: f64,
    /// η, the elevation (m): η(x) = Σ h(k, t) e^{ik·x}.
    pub elevation: Vec<f64>,
    /// D, the horizontal displacement (x, z) of the grid point (m): D = λ Σ i k/|k| h(k, t) e^{ik·x}.
    /// The displaced point is (x + Dx, η, z + Dz). Tessendorf writes −i k/|k| with his e^{+iωt}; with a
    /// positive λ either sign convention must pull points towards the crests, which for a wave
    /// a cos(k·x − ωt) is D = −λ a k̂ sin(k·x − ωt), the Gerstner wave: +i here.
    pub displacement: Vec<[f64; 2]>,
    /// The unit normal (x, y, z) from the slope of η: (−∂η/∂x, 1, −∂η/∂z)/|…| (Tessendorf eq. 44; the
    /// undisplaced grid's slope).
    pub normal: Vec<[f64; 3]>,
    /// The slope (∂η/∂x, ∂η/∂z).
    pub slope: Vec<[f64; 2]>,
    /// The displacement's derivatives (∂Dx/∂x, ∂Dz/∂z, ∂Dx/∂z = ∂Dz/∂x): summed over cascades they give
    /// the sea's Jacobian ([`jacobian`]).
    pub strain: Vec<[f64; 3]>,
    /// J, the Jacobian of the displaced grid (Tessendorf eq. 45):
    /// J = (1 + ∂Dx/∂x)(1 + ∂Dz/∂z) − ∂Dx/∂z ∂Dz/∂x; J < 1 where the grid is compressed, J < 0 where it
    /// folds over (breaking crests).
    pub jacobian: Vec<f64>,
}

impl Surface {
    /// The foam mask: where J < `threshold` (Tessendorf §4.6 suggests thresholds below 1).
    pub fn foam(&self, threshold: f64) -> Vec<bool> {
        self.jacobian.iter().map(|&j| j < threshold).collect()
    }

    /// Hs = 4 √m0 of the elevation over the grid (the mean is 0 by construction: k = 0 is empty).
    pub fn hs(&self) -> f64 {
        let m0 = self.elevation.iter().map(|e| e * e).sum::<f64>() / self.elevation.len() as f64;
        4.0 * m0.sqrt()
    }
}

/// A vector on a tile's axes, turned by α, in world x–z: (c v_x − s v_z, s v_x + c v_z).
pub fn to_world(rotation: f64, v: [f64; 2]) -> [f64; 2] {
    let (s, c) = rotation.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// A world point (x, z) on the axes of a tile turned by α: (x c + z s, −x s + z c).
pub fn to_tile(rotation: f64, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = rotation.sin_cos();
    [p[0] * c + p[1] * s, -p[0] * s + p[1] * c]
}

/// The strain (∂Dx/∂x, ∂Dz/∂z, ∂Dx/∂z) on a tile's axes, in world x–z: R S Rᵀ for R the turn by α.
pub fn strain_to_world(rotation: f64, e: [f64; 3]) -> [f64; 3] {
    let (s, c) = rotation.sin_cos();
    let [xx, zz, xz] = e;
    [
        c * c * xx - 2.0 * c * s * xz + s * s * zz,
        s * s * xx + 2.0 * c * s * xz + c * c * zz,
        c * s * (xx - zz) + (c * c - s * s) * xz,
    ]
}

/// J = (1 + ∂Dx/∂x)(1 + ∂Dz/∂z) − (∂Dx/∂z)² (Tessendorf eq. 45) of the strain (∂Dx/∂x, ∂Dz/∂z, ∂Dx/∂z).
pub fn jacobian(strain: &[f64; 3]) -> f64 {
    (1.0 + strain[0]) * (1.0 + strain[1]) - strain[2] * strain[2]
}

/// Standard normal pair by the Box–Muller transform of two uniforms in (0, 1].
fn normal_pair(rng: &mut ChaCha8Rng) -> (f64, f64) {
    let uniform =
        |rng: &mut ChaCha8Rng| ((rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64);
    let (u1, u2) = (uniform(rng), uniform(rng));
    let r = (-2.0 * u1.ln()).sqrt();
    let a = 2.0 * PI * u2;
    (r * a.cos(), r * a.sin())
}

/// `out` = the transpose of the n × n row-major `data`.
fn transpose(data: &[Complex64], out: &mut [Complex64], n: usize) {
    for (j, row) in data.chunks_exact(n).enumerate() {
        for (i, &v) in row.iter().enumerate() {
            out[i * n + j] = v;
        }
    }
}

/// Grid point (i, j)'s wave vector k = (2π/L)(m, n) and its F(k) = S(|k|, θ)/|k| (0 for the Nyquist
/// row and column, k = 0 and wave vectors outside the tile's band), divided among the tiles whose bands
/// hold |k| ([`TileParams::shared_with`]).
fn mode(spectrum: &Spectrum, params: &TileParams, i: usize, j: usize) -> ([f64; 2], f64) {
    let n = params.n;
    let dk = 2.0 * PI / params.size;
    let wave = |i: usize| {
        if i < n / 2 {
            i as f64
        } else {
            i as f64 - n as f64
        }
    };
    let kv = [wave(i) * dk, wave(j) * dk];
    let km = kv[0].hypot(kv[1]);
    let outside = km < params.band[0] || km >= params.band[1];
    let empty = i == n / 2 || j == n / 2 || km == 0.0 || outside;
    let f = if empty {
        0.0
    } else {
        let holders = 1
            + (params.shared_with.iter())
                .filter(|b| km >= b[0] && km < b[1])
                .count();
        let theta = kv[1].atan2(kv[0]) + params.rotation;
        spectrum.directional_density(km, theta, params.depth) / km / holders as f64
    };
    (kv, f)
}

/// The variance a tile of `params` holds in expectation, Σ_k F(k) Δk² over its grid (Tessendorf eq. 42's
/// E|h(k, t)|² summed): the part of the spectrum's m0 its grid and band can carry.
pub fn expected_m0(spectrum: &Spectrum, params: &TileParams) -> f64 {
    let dk = 2.0 * PI / params.size;
    (0..params.n * params.n)
        .map(|p| mode(spectrum, params, p % params.n, p / params.n).1 * dk * dk)
        .sum()
}

impl Tile {
    /// Draws h0 for every grid k: one normal pair per grid point in index order (the empty Nyquist and
    /// k = 0 points and those outside the band too), so the numbers a point gets depend on the seed, the
    /// cascade and N only.
    pub fn new(spectrum: &Spectrum, params: TileParams) -> Result<Tile, TileError> {
        let n = params.n;
        if n < 4 || !n.is_multiple_of(2) {
            return Err(TileError::BadN(n));
        }
        if !params.size.is_finite() || params.size <= 0.0 {
            return Err(TileError::BadSize(params.size));
        }
        if params.depth.is_nan() || params.depth <= 0.0 {
            return Err(TileError::BadDepth(params.depth));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(params.seed);
        rng.set_stream(AMPLITUDE_STREAM + u64::from(params.cascade));
        let dk = 2.0 * PI / params.size;
        let (mut h0, mut k, mut omega) = (
            Vec::with_capacity(n * n),
            Vec::with_capacity(n * n),
            Vec::with_capacity(n * n),
        );
        for j in 0..n {
            for i in 0..n {
                let (xr, xi) = normal_pair(&mut rng);
                let (kv, f) = mode(spectrum, &params, i, j);
                let scale = (f * dk * dk / 2.0).sqrt() / 2f64.sqrt();
                h0.push(Complex64::new(xr * scale, xi * scale));
                k.push(kv);
                omega.push(dispersion(kv[0].hypot(kv[1]), params.depth).0);
            }
        }
        let fft = FftPlanner::new().plan_fft_inverse(n);
        Ok(Tile {
            params,
            h0,
            k,
            omega,
            fft,
        })
    }

    /// The amplitudes h0(k), index j N + i.
    pub fn amplitudes(&self) -> &[Complex64] {
        &self.h0
    }

    /// The wave vectors k (rad/m) on the tile's own axes, index j N + i.
    pub fn wave_vectors(&self) -> &[[f64; 2]] {
        &self.k
    }

    /// The wave vectors in world x–z ([`TileParams::rotation`] applied), index j N + i.
    pub fn world_wave_vectors(&self) -> Vec<[f64; 2]> {
        self.k
            .iter()
            .map(|&k| to_world(self.params.rotation, k))
            .collect()
    }

    /// ω(|k|) (rad/s), index j N + i.
    pub fn frequencies(&self) -> &[f64] {
        &self.omega
    }

    /// h(k, t) = h0(k) e^{−iωt} + conj(h0(−k)) e^{iωt} at grid index `idx`.
    fn h(&self, idx: usize, t: f64) -> Complex64 {
        let n = self.params.n;
        let (i, j) = (idx % n, idx / n);
        let neg = ((n - j) % n) * n + (n - i) % n;
        let phase = Complex64::from_polar(1.0, -self.omega[idx] * t);
        self.h0[idx] * phase + self.h0[neg].conj() * phase.conj()
    }

    /// h(k, t) at every grid index.
    fn spectrum_at(&self, t: f64) -> Vec<Complex64> {
        (0..self.h0.len())
            .into_par_iter()
            .map(|idx| self.h(idx, t))
            .collect()
    }

    /// The 2D inverse FFT of `data` in place: rows, then columns, each row on its own (rayon over rows, no
    /// reductions, so the same bytes on any thread count).
    fn inverse_fft(&self, data: &mut [Complex64]) {
        let n = self.params.n;
        let rows = |d: &mut [Complex64]| d.par_chunks_mut(n).for_each(|row| self.fft.process(row));
        rows(data);
        let mut transposed = vec![Complex64::default(); n * n];
        transpose(data, &mut transposed, n);
        rows(&mut transposed);
        transpose(&transposed, data, n);
    }

    /// Two real fields Σ_k m(k) h(k, t) e^{ik·x} at once, for the spectral multipliers `ma` and `mb`
    /// (e.g. i kx for ∂η/∂x): each has a Hermitian spectrum (m(−k) = conj m(k)), so one complex inverse FFT
    /// of ma h + i mb h gives field a as its real part and field b as its imaginary part.
    fn field_pair(
        &self,
        h: &[Complex64],
        ma: impl Fn([f64; 2]) -> Complex64 + Sync,
        mb: impl Fn([f64; 2]) -> Complex64 + Sync,
    ) -> (Vec<f64>, Vec<f64>) {
        let i = Complex64::new(0.0, 1.0);
        let mut data: Vec<Complex64> = (0..h.len())
            .into_par_iter()
            .map(|idx| (ma(self.k[idx]) + i * mb(self.k[idx])) * h[idx])
            .collect();
        self.inverse_fft(&mut data);
        (
            data.iter().map(|c| c.re).collect(),
            data.iter().map(|c| c.im).collect(),
        )
    }

    /// η alone at time t (one FFT).
    pub fn elevation(&self, t: f64) -> Vec<f64> {
        let mut data = self.spectrum_at(t);
        self.inverse_fft(&mut data);
        data.into_iter().map(|c| c.re).collect()
    }

    /// Every field at time t: η, D (2 fields), the slope (2) and the displacement's derivatives (3), as
    /// four inverse FFTs of two real fields each ([`Tile::field_pair`]).
    pub fn surface(&self, t: f64) -> Surface {
        let lambda = self.params.choppiness;
        let unit = |k: [f64; 2], c: usize| {
            if k[0] == 0.0 && k[1] == 0.0 {
                0.0
            } else {
                k[c] / k[0].hypot(k[1])
            }
        };
        let i = Complex64::new(0.0, 1.0);
        let h = self.spectrum_at(t);
        // D = λ i k̂ h;  ∂/∂x_a of it = λ i k̂_b · i k_a h = −λ k_a k_b/|k| h.
        let disp = move |c: usize| move |k: [f64; 2]| i * lambda * unit(k, c);
        let slope = move |c: usize| move |k: [f64; 2]| i * k[c];
        let strain = move |a: usize, b: usize| {
            move |k: [f64; 2]| Complex64::new(-lambda * k[a] * unit(k, b), 0.0)
        };
        // The displacement's fields pair with each other, so λ = 0 leaves D = 0 and J = 1 exactly.
        let (elevation, sx) = self.field_pair(&h, |_| Complex64::new(1.0, 0.0), slope(0));
        let (sz, jxz) = self.field_pair(&h, slope(1), strain(0, 1));
        let (dx, dz) = self.field_pair(&h, disp(0), disp(1));
        let (jxx, jzz) = self.field_pair(&h, strain(0, 0), strain(1, 1));
        let count = elevation.len();
        let displacement = (0..count).map(|p| [dx[p], dz[p]]).collect();
        let normal = (0..count)
            .map(|p| {
                let len = (sx[p] * sx[p] + 1.0 + sz[p] * sz[p]).sqrt();
                [-sx[p] / len, 1.0 / len, -sz[p] / len]
            })
            .collect();
        let strain: Vec<[f64; 3]> = (0..count).map(|p| [jxx[p], jzz[p], jxz[p]]).collect();
        let jacobian = strain.iter().map(jacobian).collect();
        Surface {
            n: self.params.n,
            size: self.params.size,
            rotation: self.params.rotation,
            elevation,
            displacement,
            normal,
            slope: (0..count).map(|p| [sx[p], sz[p]]).collect(),
            strain,
            jacobian,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ocean::spectrum::Spreading;

    fn sea() -> Spectrum {
        Spectrum::jonswap(2.0, 8.0, 3.3, Spreading::new(2.0, 0.4))
    }

    fn params(n: usize, size: f64, seed: u64) -> TileParams {
        TileParams {
            n,
            size,
            depth: 50.0,
            choppiness: 1.0,
            seed,
            band: WHOLE_SPECTRUM,
            shared_with: Vec::new(),
            rotation: 0.0,
            cascade: 0,
        }
    }

    fn bytes(s: &Surface) -> Vec<u8> {
        let mut out = Vec::new();
        let fields = [&s.elevation, &s.jacobian];
        for f in fields {
            out.extend(f.iter().flat_map(|v| v.to_le_bytes()));
        }
        out.extend(
            s.displacement
                .iter()
                .flatten()
                .flat_map(|v| v.to_le_bytes()),
        );
        out.extend(s.normal.iter().flatten().flat_map(|v| v.to_le_bytes()));
        out
    }

    /// Tp = 8 s at d = 50 m: λp ≈ 98 m, kp ≈ 0.064 rad/m. L = 6400 m ≈ 65 λp gives Δk ≈ kp/65, so the
    /// peak (relative width ≈ 2σ = 0.14) spans ≈ 9 Δk and its directions (s = 2) a few hundred modes;
    /// N = 1024 reaches |k| = 512 Δk ≈ 8 kp on the axes, past which the k⁻³ tail holds ≈ 1 % of m0. The
    /// sampling spread of the tile's m0 (Σ w |ξ|², |ξ|² exponential) is √(Σ w²)/Σ w ≈ 1.1 %, 0.5 % on Hs.
    #[test]
    fn tile_has_the_spectrum_hs() {
        let s = sea();
        let tile = Tile::new(&s, params(1024, 6400.0, 7)).unwrap();
        let dk = 2.0 * PI / 6400.0;
        let n = tile.params.n;
        let w: Vec<f64> = (0..n * n)
            .map(|idx| {
                let k = tile.k[idx];
                let km = k[0].hypot(k[1]);
                let empty = idx % n == n / 2 || idx / n == n / 2 || km == 0.0;
                if empty {
                    0.0
                } else {
                    s.directional_density(km, k[1].atan2(k[0]), 50.0) / km * dk * dk
                }
            })
            .collect();
        let (sum, sum2) = (w.iter().sum::<f64>(), w.iter().map(|x| x * x).sum::<f64>());
        assert!(
            (sum / s.m0() - 1.0).abs() < 0.015,
            "the grid resolves {:.4} of m0",
            sum / s.m0()
        );
        assert!(
            sum2.sqrt() / sum < 0.012,
            "sampling spread of m0 {:.4}",
            sum2.sqrt() / sum
        );
        let eta = tile.elevation(0.0);
        let hs = 4.0 * (eta.iter().map(|e| e * e).sum::<f64>() / eta.len() as f64).sqrt();
        assert!(
            (hs / s.hs() - 1.0).abs() < 0.02,
            "tile Hs {hs} spectrum {}",
            s.hs()
        );
        // Parseval: the grid's variance is Σ |h(k, t)|², at any t (one-sided spreading: one term per k).
        let parseval: f64 = (0..n * n).map(|idx| tile.h(idx, 3.0).norm_sqr()).sum();
        let later = tile.elevation(3.0);
        let m0_later = later.iter().map(|e| e * e).sum::<f64>() / later.len() as f64;
        assert!((m0_later / parseval - 1.0).abs() < 1e-9);
    }

    #[test]
    fn same_seed_same_bytes_on_1_and_2_threads() {
        let s = sea();
        let run = |threads: usize, seed: u64| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                bytes(
                    &Tile::new(&s, params(128, 800.0, seed))
                        .unwrap()
                        .surface(12.5),
                )
            })
        };
        let one = run(1, 3);
        assert_eq!(one, run(1, 3));
        assert_eq!(one, run(2, 3));
        assert_ne!(one, run(2, 4), "another seed, another sea");
    }

    /// One wave a cos ψ, ψ = k·x − ωt + φ, alone on the grid: every field against its closed form,
    /// D = −λ a k̂ sin ψ (Gerstner), J = 1 − λ a |k| cos ψ, n ∝ (a kx sin ψ, 1, a kz sin ψ).
    #[test]
    fn one_wave_has_the_gerstner_fields() {
        let (n, size, lambda, a, phi, t) = (16, 40.0, 0.8, 0.3, 0.4, 1.7);
        let mut tile = Tile::new(
            &sea(),
            TileParams {
                choppiness: lambda,
                ..params(n, size, 5)
            },
        )
        .unwrap();
        tile.h0.iter_mut().for_each(|h| *h = Complex64::default());
        let idx = 2 * n + 3;
        tile.h0[idx] = Complex64::from_polar(a / 2.0, phi);
        let (k, omega) = (tile.k[idx], tile.omega[idx]);
        let km = k[0].hypot(k[1]);
        let s = tile.surface(t);
        for j in 0..n {
            for i in 0..n {
                let p = j * n + i;
                let (x, z) = (i as f64 * size / n as f64, j as f64 * size / n as f64);
                let psi = k[0] * x + k[1] * z - omega * t + phi;
                let close = |got: f64, want: f64| (got - want).abs() < 1e-13;
                assert!(close(s.elevation[p], a * psi.cos()), "η at {p}");
                assert!(
                    close(s.displacement[p][0], -lambda * a * k[0] / km * psi.sin()),
                    "Dx at {p}"
                );
                assert!(
                    close(s.displacement[p][1], -lambda * a * k[1] / km * psi.sin()),
                    "Dz at {p}"
                );
                assert!(
                    close(s.jacobian[p], 1.0 - lambda * a * km * psi.cos()),
                    "J at {p}"
                );
                let (sx, sz) = (a * k[0] * psi.sin(), a * k[1] * psi.sin());
                let len = (sx * sx + 1.0 + sz * sz).sqrt();
                assert!(
                    close(s.normal[p][0], sx / len)
                        && close(s.normal[p][1], 1.0 / len)
                        && close(s.normal[p][2], sz / len)
                );
            }
        }
    }

    #[test]
    fn no_chop_leaves_the_grid_in_place() {
        let tile = Tile::new(
            &sea(),
            TileParams {
                choppiness: 0.0,
                ..params(64, 800.0, 1)
            },
        )
        .unwrap();
        let surface = tile.surface(1.0);
        assert!(surface.jacobian.iter().all(|&j| j == 1.0));
        assert!(surface.displacement.iter().flatten().all(|&d| d == 0.0));
        assert!(surface.foam(1.0).iter().all(|&f| !f));
        // With chop, points move towards the crests: J < 1 where η is highest.
        let chop = Tile::new(&sea(), params(64, 800.0, 1))
            .unwrap()
            .surface(1.0);
        let top = (0..chop.elevation.len())
            .max_by(|&a, &b| chop.elevation[a].total_cmp(&chop.elevation[b]))
            .unwrap();
        assert!(
            chop.jacobian[top] < 1.0,
            "J at the highest crest {}",
            chop.jacobian[top]
        );
        assert!(chop
            .normal
            .iter()
            .all(
                |n| ((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) - 1.0).abs() < 1e-12 && n[1] > 0.0
            ));
    }

    #[test]
    fn bad_parameters_are_errors() {
        let s = sea();
        assert_eq!(
            Tile::new(&s, params(7, 100.0, 0)).err(),
            Some(TileError::BadN(7))
        );
        assert_eq!(
            Tile::new(&s, params(2, 100.0, 0)).err(),
            Some(TileError::BadN(2))
        );
        assert_eq!(
            Tile::new(&s, params(8, -1.0, 0)).err(),
            Some(TileError::BadSize(-1.0))
        );
        assert!(Tile::new(
            &s,
            TileParams {
                depth: 0.0,
                ..params(8, 1.0, 0)
            }
        )
        .is_err());
    }
}
