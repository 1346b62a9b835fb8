//! Whitewater: spray, foam and bubbles made from a cached fluid simulation, after Ihmsen, Akinci, Akinci
//! & Teschner (2012), "Unified spray, foam and bubbles for particle-based fluids" (docs/whitewater.md).
//!
//! Between two saved frames [`advance_frame`] takes `substeps` substeps with the fluid's positions and
//! velocities interpolated linearly (particles keep their index from frame to frame). Each substep:
//! the fluid's potentials ([`potentials`]) at its start make new particles ([`emission`]), the cap
//! removes the oldest, then every diffuse particle is classified and moved in the fluid state at the
//! substep's end ([`motion`]), and those that leave the domain, enter a solid or outlive their foam
//! lifetime are removed. Particles live in one `Vec` in the order they were made, so the oldest come
//! first; every loop writes only its own entries, and new particles are appended in fluid-particle
//! order: the same bytes on any thread count. The state is the `Vec` alone (no generator state), so a
//! frame's particles, stored exactly, are a checkpoint.
//!
//! Physics only: no files, no scene types (the pipeline's `whitewater` stage reads and writes them).

mod cells;
pub mod emission;
pub mod motion;
mod particle;
pub mod potentials;
mod settings;

pub use particle::{Diffuse, Kind};
pub use settings::Settings;

use crate::surface::grid::Grid;
use glam::Vec3A;
use rayon::prelude::*;

/// The fluid in one saved frame: positions and velocities by particle index.
#[derive(Clone, Copy)]
pub struct Fluid<'a> {
    pub x: &'a [Vec3A],
    pub v: &'a [Vec3A],
}

/// Where the diffuse particles may be.
pub struct Domain<'a> {
    /// r, the fluid particles' radius.
    pub radius: f32,
    /// h, the kernel support (4r).
    pub support: f32,
    pub gravity: Vec3A,
    /// The container's box: particles outside it are removed.
    pub bounds: (Vec3A, Vec3A),
    /// Whether a point lies inside a solid (particles there are removed).
    pub solid: &'a (dyn Fn(Vec3A) -> bool + Sync),
}

/// What one frame's substeps did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Report {
    pub generated: usize,
    /// Foam whose lifetime ended.
    pub expired: usize,
    /// Particles that left the container or entered a solid.
    pub left: usize,
    /// Particles removed by the cap, oldest first.
    pub capped: usize,
}

/// The number of particles of each kind, in [`Kind::ALL`] order.
pub fn counts(particles: &[Diffuse]) -> [usize; 3] {
    let mut c = [0; 3];
    for d in particles {
        c[d.kind as usize] += 1;
    }
    c
}

/// `a + s (b − a)` for every particle, into `out`.
fn interpolate(a: &[Vec3A], b: &[Vec3A], s: f32, out: &mut Vec<Vec3A>) {
    out.clear();
    out.par_extend(a.par_iter().zip(b).map(|(a, b)| a.lerp(*b, s)));
}

/// Advances `particles` from one saved frame (`before`) to the next (`after`), `dt_frame` apart; `frame`
/// is the number of the frame being made (it keys the random numbers).
pub fn advance_frame(
    s: &Settings,
    domain: &Domain,
    before: Fluid,
    after: Fluid,
    frame: u32,
    dt_frame: f32,
    particles: &mut Vec<Diffuse>,
) -> Report {
    assert_eq!(
        before.x.len(),
        after.x.len(),
        "the frames hold the same fluid particles"
    );
    let h = domain.support;
    let volume = (2.0 * domain.radius).powi(3);
    let dt = dt_frame / s.substeps as f32;
    let mut report = Report::default();
    let (mut x0, mut v0) = (before.x.to_vec(), before.v.to_vec());
    let mut grid0 = Grid::new(&x0, h);
    let (mut x1, mut v1) = (Vec::new(), Vec::new());
    for k in 0..s.substeps {
        // New particles from the fluid at the substep's start.
        let normals = potentials::normals(&x0, &grid0, h, volume);
        let pots =
            potentials::potentials(&x0, &v0, &normals, &grid0, h, s.kinetic_energy[0] as f32);
        let new: Vec<Diffuse> = (0..x0.len())
            .into_par_iter()
            .with_min_len(1024)
            .flat_map_iter(|i| {
                let key = emission::Key {
                    seed: s.seed,
                    frame,
                    substep: k,
                    particle: i as u32,
                };
                emission::emit(s, key, x0[i], v0[i], pots[i], domain.radius, dt)
            })
            .collect();
        report.generated += new.len();
        particles.extend(new);
        if particles.len() > s.max_particles {
            let excess = particles.len() - s.max_particles;
            particles.drain(..excess);
            report.capped += excess;
        }
        // Motion in the fluid at the substep's end.
        let t1 = (k + 1) as f32 / s.substeps as f32;
        interpolate(before.x, after.x, t1, &mut x1);
        interpolate(before.v, after.v, t1, &mut v1);
        let grid1 = Grid::new(&x1, h);
        let (lo, hi) = domain.bounds;
        let at: Vec<Vec3A> = particles.iter().map(|d| Vec3A::from(d.x)).collect();
        let moved: Vec<Result<Diffuse, bool>> = cells::map_by_cell(&grid1, &at, |i, around| {
            let (n, v_f) = motion::fluid_at(at[i], &x1, &v1, around, h);
            let Some(d) = motion::advance(s, particles[i], n, v_f, domain.gravity, dt) else {
                return Err(true);
            };
            let p = Vec3A::from(d.x);
            let inside = p.cmpge(lo).all() && p.cmple(hi).all() && !(domain.solid)(p);
            if inside {
                Ok(d)
            } else {
                Err(false)
            }
        });
        particles.clear();
        for m in moved {
            match m {
                Ok(d) => particles.push(d),
                Err(true) => report.expired += 1,
                Err(false) => report.left += 1,
            }
        }
        std::mem::swap(&mut x0, &mut x1);
        std::mem::swap(&mut v0, &mut v1);
        grid0 = grid1;
    }
    report
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn the_particle_is_36_bytes() {
        assert_eq!(std::mem::size_of::<Diffuse>(), 36);
    }

    /// A resting pool: 20 × 8 × 20 particles at r = 0.01 with small noise in the velocities.
    fn pool(speed_noise: f32) -> (Vec<Vec3A>, Vec<Vec3A>) {
        let r = 0.01f32;
        let (mut x, mut v) = (Vec::new(), Vec::new());
        for k in 0..20 {
            for j in 0..8 {
                for i in 0..20 {
                    x.push(Vec3A::new(i as f32, j as f32, k as f32) * 2.0 * r + r);
                    let phase = (i * 7 + j * 13 + k * 29) as f32;
                    v.push(speed_noise * Vec3A::new(phase.sin(), phase.cos(), (2.0 * phase).sin()));
                }
            }
        }
        (x, v)
    }

    fn domain(solid: &(dyn Fn(Vec3A) -> bool + Sync)) -> Domain<'_> {
        Domain {
            radius: 0.01,
            support: 0.04,
            gravity: Vec3A::new(0.0, -9.81, 0.0),
            bounds: (Vec3A::splat(-1.0), Vec3A::new(1.4, 1.0, 1.4)),
            solid,
        }
    }

    #[test]
    fn a_resting_pool_makes_nothing() {
        let (x, v) = pool(0.05);
        let fluid = Fluid { x: &x, v: &v };
        let mut particles = Vec::new();
        let none = |_: Vec3A| false;
        for frame in 2..10 {
            let r = advance_frame(
                &Settings::default(),
                &domain(&none),
                fluid,
                fluid,
                frame,
                0.04,
                &mut particles,
            );
            assert_eq!(r.generated, 0);
        }
    }

    /// A pool whose top layers are thrown up and into each other makes particles; the same input gives
    /// the same particles on 1 and 2 threads; the cap keeps the newest.
    #[test]
    fn a_violent_pool_makes_particles_deterministically_within_the_cap() {
        let (x, _) = pool(0.0);
        let v: Vec<Vec3A> = x
            .iter()
            .map(|p| {
                let swirl = (p.x * 40.0).sin() * (p.z * 40.0).cos();
                Vec3A::new(3.0 * swirl, 2.5, -3.0 * swirl)
            })
            .collect();
        let after: Vec<Vec3A> = x.iter().zip(&v).map(|(p, v)| *p + 0.04 * *v).collect();
        let none = |_: Vec3A| false;
        let run = |threads: usize, cap: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let s = Settings {
                    max_particles: cap,
                    ..Settings::default()
                };
                let mut particles = Vec::new();
                let r = advance_frame(
                    &s,
                    &domain(&none),
                    Fluid { x: &x, v: &v },
                    Fluid { x: &after, v: &v },
                    2,
                    0.04,
                    &mut particles,
                );
                (r, particles)
            })
        };
        let (report, one) = run(1, 1_000_000);
        assert!(report.generated > 100, "{report:?}");
        let (_, two) = run(2, 1_000_000);
        assert_eq!(one, two);
        let (capped, few) = run(2, 50);
        assert_eq!(few.len(), 50);
        assert!(capped.capped > 0);
    }

    #[test]
    fn particles_in_a_solid_or_outside_the_container_are_removed() {
        let (x, v) = pool(0.0);
        let fluid = Fluid { x: &x, v: &v };
        let above = |p: Vec3A| p.y > 0.5;
        let d = |y: f32| Diffuse {
            x: Vec3::new(0.2, y, 0.2),
            v: Vec3::ZERO,
            age: 0.0,
            life: 1.0,
            kind: Kind::Spray,
        };
        let mut particles = vec![d(0.3), d(0.6), d(1.5)];
        let r = advance_frame(
            &Settings::default(),
            &domain(&above),
            fluid,
            fluid,
            2,
            0.01,
            &mut particles,
        );
        assert_eq!(r.left, 2);
        assert_eq!(particles.len(), 1);
        assert!(particles[0].y_below(0.3));
    }

    impl Diffuse {
        fn y_below(&self, y: f32) -> bool {
            self.x.y < y
        }
    }
}
