//! The vector-calculus sums over the neighbour lists: the density rate (Eq. 11), the symmetric pressure
//! gradient (Eqs. 13, 20), the explicit viscosity Laplacian, the difference curls of Eq. 29, the pair
//! curl and its transpose of the adjoint micropolar form, the pair sums of the conservative micropolar
//! form, the difference gradient and the XSPH sum.

use super::{At, Pairs};
use glam::Vec3A;

impl Pairs<'_> {
    /// (Dρ_i/Dt) / ρ_0 = Σ_j V_j (u_i − u_j)·∇W_ij + Σ_b V_b (u_i − v_b)·∇W_ib  (Eq. 11 with moving
    /// boundaries), for a velocity field `u`.
    pub fn density_rate(&self, at: At, u: &[Vec3A], out: &mut [f32]) {
        let vb = &self.boundary.volume;
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| (u[i] - u[j]).dot(g),
            |i, b, _, g| vb[b] * self.boundary.relative(u[i], b).dot(g),
            |_, s, sb| self.volume * s + sb,
        );
    }

    /// Σ_j V_j (v_ij·x_ij)/(|x_ij|² + 0.01h²) ∇W_ij + Σ_b V_b (v_i·x_ib)/(|x_ib|² + 0.01h²) ∇W_ib, the sum of
    /// the explicit viscosity Laplacian (forces::viscosity).
    pub fn velocity_laplacian_sum(&self, at: At, v: &[Vec3A], out: &mut [Vec3A]) {
        let eps = 0.01 * self.kernel.support() * self.kernel.support();
        let vb = &self.boundary.volume;
        self.gradient_sum(
            at,
            out,
            |i, j, x, g| ((v[i] - v[j]).dot(x) / (x.length_squared() + eps)) * g,
            |i, b, x, g| {
                (vb[b] * self.boundary.relative(v[i], b).dot(x) / (x.length_squared() + eps)) * g
            },
            |_, acc, accb| self.volume * acc + accb,
        );
    }
    /// The difference curls (Eq. 29) of the velocity `a` and a vector field `b` in one pass:
    /// (∇×A)_i = (ρ_0/ρ_i) [Σ_j V_j (A_i − A_j) × ∇W_ij + Σ_b V_b (A_i − A_b) × ∇W_ib], i.e. Eq. 29's
    /// (1/ρ_i) Σ_j m_j (A_i − A_j) × ∇W_ij with boundary particles as neighbours (as Bender et al. 2019
    /// treat Akinci boundaries): for the velocity A_b = v_b, the body's velocity there (zero for static
    /// walls), for `b` (ω) A_b = 0. `density` is ρ_i;
    /// `scale` multiplies the result (1/m_0 of [`crate::sph::boundary::lattice_first_moment`]).
    pub fn difference_curls(
        &self,
        at: At,
        scale: f32,
        density: &[f32],
        a: &[Vec3A],
        b: &[Vec3A],
        out: &mut [CurlPair],
    ) {
        let vb = &self.boundary.volume;
        let rho0 = self.rest_density;
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| CurlPair((a[i] - a[j]).cross(g), (b[i] - b[j]).cross(g)),
            |i, bd, _, g| {
                let g = vb[bd] * g;
                CurlPair(self.boundary.relative(a[i], bd).cross(g), b[i].cross(g))
            },
            |i, s, sb| {
                let f = scale * rho0 / density[i];
                CurlPair(
                    f * (self.volume * s.0 + sb.0),
                    f * (self.volume * s.1 + sb.1),
                )
            },
        );
    }

    /// The difference curl (Eq. 29) of one field, as [`Self::difference_curls`] computes its first field,
    /// bit for bit. `scratch` is reused; after the call its second fields hold the fluid neighbours' part
    /// of the same curl, (ρ_0/ρ_i) Σ_j V_j (A_i − A_j) × ∇W_ij times `scale` (the curl over fluid–fluid
    /// pairs, without the walls' term).
    pub fn difference_curl(
        &self,
        at: At,
        scale: f32,
        density: &[f32],
        a: &[Vec3A],
        scratch: &mut Vec<CurlPair>,
        out: &mut [Vec3A],
    ) {
        scratch.resize(a.len(), CurlPair::default());
        let vb = &self.boundary.volume;
        let rho0 = self.rest_density;
        self.gradient_sum(
            at,
            scratch,
            |i, j, _, g| CurlPair((a[i] - a[j]).cross(g), Vec3A::ZERO),
            |i, bd, _, g| {
                CurlPair(
                    self.boundary.relative(a[i], bd).cross(vb[bd] * g),
                    Vec3A::ZERO,
                )
            },
            |i, s, sb| {
                let f = scale * rho0 / density[i];
                CurlPair(f * (self.volume * s.0 + sb.0), f * (self.volume * s.0))
            },
        );
        for (o, c) in out.iter_mut().zip(scratch.iter()) {
            *o = c.0;
        }
    }

    /// The pair difference curl G of the adjoint micropolar form (docs/turbulence.md):
    /// (G v)_i = s [V Σ_j (v_i − v_j) × ∇W_ij + Σ_b V_b (v_i − v_b) × ∇W_ib] with s = `scale`, Eq. 29's
    /// curl without its ρ_0/ρ_i factor, so that [`Self::transposed_difference_curl`] is exactly its
    /// transpose. A boundary particle's v_b is its body's velocity (zero for static walls).
    pub fn pair_difference_curl(&self, at: At, scale: f32, v: &[Vec3A], out: &mut [Vec3A]) {
        let vb = &self.boundary.volume;
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| (v[i] - v[j]).cross(g),
            |i, b, _, g| vb[b] * self.boundary.relative(v[i], b).cross(g),
            |_, s, sb| scale * (self.volume * s + sb),
        );
    }

    /// Gᵀ of [`Self::pair_difference_curl`]: (Gᵀ ω)_i = s [V Σ_j ∇W_ij × (ω_i + ω_j) + Σ_b V_b ∇W_ib × ω_i]
    /// (boundary particles carry ω_b = 0), the symmetric curl of ω. For any v and ω,
    /// Σ_i ω_i · (G v)_i = Σ_i v_i · (Gᵀ ω)_i over the fluid when the walls are at rest: pairing each sum
    /// over i and j, both equal ½ Σ_ij V² (ω_i + ω_j) · ((v_i − v_j) × ∇W_ij), and for a boundary
    /// neighbour ω_i · (v_i × g) = v_i · (g × ω_i).
    pub fn transposed_difference_curl(&self, at: At, scale: f32, w: &[Vec3A], out: &mut [Vec3A]) {
        let vb = &self.boundary.volume;
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| g.cross(w[i] + w[j]),
            |i, b, _, g| vb[b] * g.cross(w[i]),
            |_, s, sb| scale * (self.volume * s + sb),
        );
    }

    /// The pair sums of the conservative micropolar form (docs/turbulence.md), for velocities `v` and
    /// angular velocities `w`, with g = ∇W_ij = F x_ij, P⊥ = I − x̂x̂ᵀ and boundary particles as neighbours
    /// of zero v and ω:
    /// - `.0`, linear: Σ_j V_j [2F P⊥(v_i − v_j) − (ω_i + ω_j) × g] (a tangential friction and the
    ///   symmetric curl of ω);
    /// - `.1`, angular: Σ_j V_j [(v_i − v_j) × g + F (|x|² ω_i − x (x·ω_i))] (Eq. 29's difference curl of v
    ///   and the pair form of −2ω).
    ///
    /// For each fluid pair the forces are equal and opposite and their moment x_ij × f_ij cancels the two
    /// torques, so linear and angular momentum (Σ m x × v + Σ m Θ ω) are conserved exactly, and the pair's
    /// energy change is ≤ 0. Both sums are multiplied by `scale`.
    pub fn micropolar_pair_sums(
        &self,
        at: At,
        scale: f32,
        v: &[Vec3A],
        w: &[Vec3A],
        out: &mut [CurlPair],
    ) {
        let vb = &self.boundary.volume;
        let pair = |vij: Vec3A, wi: Vec3A, wsum: Vec3A, x: Vec3A, g: Vec3A| {
            let r2 = x.length_squared();
            let f = if r2 > 0.0 { g.dot(x) / r2 } else { 0.0 };
            let tangential = vij - (vij.dot(x) / r2.max(f32::MIN_POSITIVE)) * x;
            CurlPair(
                (2.0 * f) * tangential - wsum.cross(g),
                vij.cross(g) + f * (r2 * wi - wi.dot(x) * x),
            )
        };
        self.gradient_sum(
            at,
            out,
            |i, j, x, g| pair(v[i] - v[j], w[i], w[i] + w[j], x, g),
            |i, b, x, g| {
                let c = pair(v[i], w[i], w[i], x, g);
                CurlPair(vb[b] * c.0, vb[b] * c.1)
            },
            |_, s, sb| {
                CurlPair(
                    scale * (self.volume * s.0 + sb.0),
                    scale * (self.volume * s.1 + sb.1),
                )
            },
        );
    }

    /// ∇s_i = Σ_j V_j (s_j − s_i) ∇W_ij over fluid neighbours only (the difference gradient; boundary
    /// particles carry no s). Vorticity confinement's η = ∇|ω| (Macklin and Müller 2013).
    pub fn difference_gradient(&self, at: At, s: &[f32], out: &mut [Vec3A]) {
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| (s[j] - s[i]) * g,
            |_, _, _, _| Vec3A::ZERO,
            |_, acc, _| self.volume * acc,
        );
    }

    /// Σ_j V_j (u_j − u_i) W_ij over fluid neighbours: the XSPH velocity smoothing sum (Schechter and
    /// Bridson 2012's form, boundary particles left out).
    pub fn xsph_sum(&self, at: At, u: &[Vec3A], out: &mut [Vec3A]) {
        self.gradient_sum(
            at,
            out,
            |i, j, x, _| self.kernel.w(x.length()) * (u[j] - u[i]),
            |_, _, _, _| Vec3A::ZERO,
            |_, acc, _| self.volume * acc,
        );
    }

    /// g_i = Σ_j V_j (s_i + s_j) ∇W_ij + Σ_b V_b s_i ∇W_ib: the symmetric pressure-gradient sum of Eq. 13
    /// (s = κ), Eq. 20 (s = λ) and the WCSPH force (s = p/ρ²). Pairwise antisymmetric, so Σ_i g_i over the
    /// fluid is zero up to boundary terms: momentum is conserved.
    pub fn symmetric_gradient(&self, at: At, s: &[f32], out: &mut [Vec3A]) {
        let vb = &self.boundary.volume;
        self.gradient_sum(
            at,
            out,
            |i, j, _, g| (s[i] + s[j]) * g,
            |_, b, _, g| vb[b] * g,
            |i, acc, accb| self.volume * acc + s[i] * accb,
        );
    }
}

/// Two curls of one pass ([`Pairs::difference_curls`]): (∇×A, ∇×B).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CurlPair(pub Vec3A, pub Vec3A);

impl std::ops::Add for CurlPair {
    type Output = CurlPair;
    #[inline(always)]
    fn add(self, o: CurlPair) -> CurlPair {
        CurlPair(self.0 + o.0, self.1 + o.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::kernel::{CubicSpline, KernelTable};
    use crate::sph::neighbours::{Csr, UniformGrid};
    use crate::sph::particles::Boundary;
    use rand::{Rng, SeedableRng};

    /// Σ_i ω_i · (G v)_i = Σ_i v_i · (Gᵀ ω)_i for random v and ω on a jittered block: the adjoint
    /// micropolar form's exchange does no net work (docs/turbulence.md).
    #[test]
    fn transposed_difference_curl_is_the_transpose_of_the_pair_curl() {
        let (r, h) = (0.025f32, 0.1f32);
        let kernel = CubicSpline::new(h);
        let table = KernelTable::new(&kernel);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(19);
        let mut x = Vec::new();
        for k in 0..6 * 6 * 6 {
            let c = Vec3A::new((k % 6) as f32, ((k / 6) % 6) as f32, (k / 36) as f32);
            let jitter = Vec3A::new(
                rng.gen_range(-0.2..0.2),
                rng.gen_range(-0.2..0.2),
                rng.gen_range(-0.2..0.2),
            );
            x.push(2.0 * r * (c + jitter));
        }
        let mut v3 = || {
            Vec3A::new(
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
            )
        };
        let v: Vec<Vec3A> = (0..x.len()).map(|_| v3()).collect();
        let w: Vec<Vec3A> = (0..x.len()).map(|_| v3()).collect();
        let (mut fluid, mut boundary_lists) = (Csr::default(), Csr::default());
        let mut grid = UniformGrid::new(h);
        grid.build(&x);
        grid.neighbours(&x, h, true, &mut fluid);
        let mut empty = UniformGrid::new(h);
        empty.build(&[]);
        empty.neighbours(&x, h, false, &mut boundary_lists);
        let boundary = Boundary::default();
        let pairs = Pairs::of_lists(
            &kernel,
            &table,
            (2.0 * r).powi(3),
            &fluid,
            &boundary_lists,
            &boundary,
        );
        assert!(fluid.pairs() > 10 * x.len());
        let (mut gv, mut gtw) = (vec![Vec3A::ZERO; x.len()], vec![Vec3A::ZERO; x.len()]);
        pairs.pair_difference_curl(At::Fresh(&x), 1.0, &v, &mut gv);
        pairs.transposed_difference_curl(At::Fresh(&x), 1.0, &w, &mut gtw);
        let dot = |a: &[Vec3A], b: &[Vec3A]| -> (f64, f64) {
            a.iter().zip(b).fold((0.0, 0.0), |(s, m), (p, q)| {
                (s + p.dot(*q) as f64, m + (p.length() * q.length()) as f64)
            })
        };
        let ((torque_power, scale_a), (force_power, scale_b)) = (dot(&w, &gv), dot(&v, &gtw));
        let err = (torque_power - force_power).abs() / scale_a.max(scale_b);
        eprintln!("Σ ω·Gv = {torque_power:.6e}, Σ v·Gᵀω = {force_power:.6e}, relative difference {err:.2e}");
        assert!(torque_power.abs() > 1e-3 * scale_a);
        assert!(err < 1e-5, "relative difference {err:.2e}");
    }
}
