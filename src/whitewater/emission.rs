//! New diffuse particles (Ihmsen et al. 2012, §4.2): how many a fluid particle makes in a substep, and
//! where, from counter-based random numbers.
//!
//! n_d = Φ(E_k) (k_ta Φ(v_diff) + k_wc Φ(κ̃)) Δt (eq. 8), rounded to a whole number stochastically (the
//! fraction is the chance of one more), so a small rate still makes particles on average. Each new
//! particle lies in the cylinder of radius r (the fluid particle's) around its velocity v, of length
//! |v| Δt (eq. 9): with three uniform numbers X_r, X_θ, X_h and θ = 2π X_θ, its offset is
//! r √X_r (cos θ e1 + sin θ e2) + X_h Δt v, e1 ⊥ e2 ⊥ v̂. Its velocity is v plus a radial part
//! [`RADIAL_SPREAD`] |v| √X_r (cos θ e1 + sin θ e2): the paper (eq. 10) adds the offset itself to the
//! velocity, which mixes metres and metres per second; this keeps its spray cone in consistent units.
//!
//! Random numbers: ChaCha8 keyed by (seed, frame, substep, fluid particle) and one stream per k (k = 0 for
//! the rounding, k + 1 for the k-th new particle). No generator state is carried: the same scene gives the
//! same particles on any thread count, and a resumed run the same as an uninterrupted one.

use super::particle::{Diffuse, Kind};
use super::potentials::{clamp, Potentials};
use super::settings::Settings;
use glam::{Vec3, Vec3A};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The radial velocity of a new particle at the cylinder's rim, as a fraction of the fluid particle's speed.
pub const RADIAL_SPREAD: f32 = 0.1;

/// What a new particle is keyed by.
#[derive(Clone, Copy, Debug)]
pub struct Key {
    pub seed: u64,
    pub frame: u32,
    pub substep: u32,
    pub particle: u32,
}

impl Key {
    /// The generator for draw `k` of this key.
    fn rng(self, k: u64) -> ChaCha8Rng {
        let mut bytes = [0u8; 32];
        bytes[..8].copy_from_slice(&self.seed.to_le_bytes());
        bytes[8..12].copy_from_slice(&self.frame.to_le_bytes());
        bytes[12..16].copy_from_slice(&self.substep.to_le_bytes());
        bytes[16..20].copy_from_slice(&self.particle.to_le_bytes());
        bytes[20..24].copy_from_slice(b"wwg1");
        let mut rng = ChaCha8Rng::from_seed(bytes);
        rng.set_stream(k);
        rng
    }
}

/// A uniform number in [0, 1) from 24 random bits.
fn unit(rng: &mut ChaCha8Rng) -> f32 {
    (rng.next_u32() >> 8) as f32 * (1.0 / (1u32 << 24) as f32)
}

/// The expected number of new particles, n_d of eq. 8, for one substep of length `dt`.
pub fn expected(s: &Settings, p: Potentials, dt: f32) -> f32 {
    let range = |r: [f64; 2]| [r[0] as f32, r[1] as f32];
    let energy = clamp(p.kinetic_energy, range(s.kinetic_energy));
    if energy == 0.0 {
        return 0.0;
    }
    let ta = clamp(p.trapped_air, range(s.trapped_air));
    let wc = clamp(p.wave_crest, range(s.wave_crest));
    energy * (s.trapped_air_rate as f32 * ta + s.wave_crest_rate as f32 * wc) * dt
}

/// Two unit vectors perpendicular to `d` (unit) and to each other.
fn basis(d: Vec3A) -> (Vec3A, Vec3A) {
    let helper = if d.x.abs() < 0.9 { Vec3A::X } else { Vec3A::Y };
    let e1 = d.cross(helper).normalize();
    (e1, d.cross(e1))
}

/// The new particles of one fluid particle at `x` moving at `v` over a substep `dt`, with potentials `p`;
/// fluid particle radius `r`. They start as foam (the next classification sorts them).
pub fn emit(
    s: &Settings,
    key: Key,
    x: Vec3A,
    v: Vec3A,
    p: Potentials,
    r: f32,
    dt: f32,
) -> Vec<Diffuse> {
    let n = expected(s, p, dt);
    if n <= 0.0 {
        return Vec::new();
    }
    let whole = n.floor();
    let count = whole as usize + usize::from(unit(&mut key.rng(0)) < n - whole);
    let speed = v.length();
    if count == 0 || speed == 0.0 {
        return Vec::new();
    }
    let along = v / speed;
    let (e1, e2) = basis(along);
    (0..count)
        .map(|k| {
            let mut rng = key.rng(k as u64 + 1);
            let (xr, xt, xh) = (unit(&mut rng), unit(&mut rng), unit(&mut rng));
            let theta = std::f32::consts::TAU * xt;
            let radial = theta.cos() * e1 + theta.sin() * e2;
            let rho = xr.sqrt();
            Diffuse {
                x: Vec3::from(x + r * rho * radial + xh * dt * v),
                v: Vec3::from(v + RADIAL_SPREAD * speed * rho * radial),
                age: 0.0,
                life: s.lifetime as f32,
                kind: Kind::Foam,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(particle: u32) -> Key {
        Key {
            seed: 7,
            frame: 3,
            substep: 1,
            particle,
        }
    }

    fn strong() -> Potentials {
        Potentials {
            trapped_air: 30.0,
            wave_crest: 0.0,
            kinetic_energy: 10.0,
        }
    }

    #[test]
    fn no_energy_or_no_potential_makes_nothing() {
        let s = Settings::default();
        let slow = Potentials {
            kinetic_energy: 0.1,
            ..strong()
        };
        assert_eq!(expected(&s, slow, 0.01), 0.0);
        let calm = Potentials {
            trapped_air: 1.0,
            ..strong()
        };
        assert_eq!(expected(&s, calm, 0.01), 0.0);
        // Full potentials: k_ta Δt.
        assert!((expected(&s, strong(), 0.01) - 0.01 * s.trapped_air_rate as f32).abs() < 1e-5);
    }

    #[test]
    fn new_particles_lie_in_the_cylinder_along_the_velocity_and_repeat_by_key() {
        let s = Settings {
            trapped_air_rate: 10_000.0,
            ..Settings::default()
        };
        let (x, v, r, dt) = (
            Vec3A::new(1.0, 2.0, 3.0),
            Vec3A::new(0.0, 0.0, 4.0),
            0.01,
            0.005,
        );
        let made = emit(&s, key(5), x, v, strong(), r, dt);
        // n_d = 50 exactly: no rounding.
        assert_eq!(made.len(), 50);
        for d in &made {
            let off = Vec3A::from(d.x) - x;
            let radial = Vec3A::new(off.x, off.y, 0.0).length();
            assert!(radial <= r * 1.0001, "{off}");
            assert!(off.z >= 0.0 && off.z <= dt * 4.0 * 1.0001, "{off}");
            assert!(
                (d.v.z - 4.0).abs() < 1e-6 && Vec3A::from(d.v).truncate().length() <= 0.4 * 1.0001
            );
        }
        assert_eq!(made, emit(&s, key(5), x, v, strong(), r, dt));
        assert_ne!(made, emit(&s, key(6), x, v, strong(), r, dt));
    }

    #[test]
    fn stochastic_rounding_keeps_the_mean() {
        let s = Settings::default();
        // n_d = 0.3 per particle.
        let dt = 0.3 / s.trapped_air_rate as f32;
        let total: usize = (0..20_000)
            .map(|i| emit(&s, key(i), Vec3A::ZERO, Vec3A::X, strong(), 0.01, dt).len())
            .sum();
        let mean = total as f32 / 20_000.0;
        // The binomial's standard error is √(0.3·0.7/20000) ≈ 0.0032.
        assert!((mean - 0.3).abs() < 0.015, "{mean}");
    }
}
