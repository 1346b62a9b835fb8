//! Volume fields for the VDB export, sampled at voxel centres (world multiples of the voxel size, the same
//! lattice every frame) from the particles with the cubic spline of the surface's smoothing length, in one
//! pass over the blocks of [`super::density_map`]:
//!
//! - `density`: the colour field φ = Σ V_j W (the water volume fraction, 1 inside, ½ at the surface);
//! - `surface`: a narrow-band signed distance to the iso surface φ = iso, estimated to first order as
//!   (iso − φ)/|∇φ| with the analytic ∇φ = Σ V_j ∇W (negative inside, as OpenVDB level sets);
//! - `velocity`: the Shepard-normalised v(x) = Σ V_j W v_j / φ;
//! - `vorticity`: |∇×v| by the difference curl (1/m) Σ V_j ∇W × (v_j − v(x)) = (C − ∇φ × v)/m with
//!   C = Σ V_j ∇W × v_j — the difference form of the turbulence model's Eq. 29, which has no spurious
//!   vorticity where φ falls off at the surface. m = −⅓ Σ V_j W'(r_j) r_j is the discrete first moment of
//!   ∇W (1 for the continuous kernel), so a linear velocity field's curl comes out right even at voxel
//!   centres between particles, where the lattice samples ∇W unevenly (without it: 4 % off in the test).
//!
//! Each block owns its points with local indices 0..16 (the 17th layer belongs to the next block), so every
//! voxel is written once; voxels are listed in block order, then z, y, x — deterministic.

use super::density_map::{sample_blocks, splat, Span, BLOCK, POINTS};
use super::kernels::{spline_and_derivative, Kernels};
use glam::Vec3A;

/// Voxels of the four grids, as (ijk, value).
#[derive(Default)]
pub struct VolumeFields {
    pub surface: Vec<([i32; 3], f32)>,
    pub density: Vec<([i32; 3], f32)>,
    pub velocity: Vec<([i32; 3], [f32; 3])>,
    pub vorticity: Vec<([i32; 3], f32)>,
}

/// Where the fields are sampled and which voxels are kept.
pub struct VolumeSettings {
    /// Voxel edge, m.
    pub voxel_size: f32,
    /// φ of the surface.
    pub iso: f32,
    /// Narrow band of the level set, in voxels on each side.
    pub half_width: f32,
    /// Fog voxels with φ below this are left out (background 0).
    pub min_density: f32,
}

/// Per point: φ, ∇φ, Σ V W v, C, and m = −⅓ Σ V W'(r) r.
const PER_POINT: usize = 11;

/// Samples the fields of particles with kernels `kernels` and velocities `v`.
pub fn sample(kernels: &Kernels, v: &[Vec3A], s: &VolumeSettings) -> VolumeFields {
    let c = s.voxel_size;
    let blocks = sample_blocks(kernels, c, |coord, members| {
        let mut acc = vec![0.0f32; POINTS * POINTS * POINTS * PER_POINT];
        let row = |row: &mut [f32], span: &Span| {
            let j = span.particle as usize;
            let (vj, scale) = (v[j], kernels.scales[j]);
            for n in 0..span.x1 - span.x0 {
                let dx = (span.base + n as i32) as f32 * c - span.centre.x;
                let q = ((span.a_xx * dx + 2.0 * span.b) * dx + span.c)
                    .max(0.0)
                    .sqrt();
                let (p, dp) = spline_and_derivative(q);
                let w = scale * p;
                // ∇(V W) = k P'(q) ∇q with ∇q = A d / q; the moment −⅓ ∇(V W)·d = −⅓ k P'(q) q.
                let d = Vec3A::new(dx, span.dy, span.dz);
                let grad = if q > 0.0 {
                    (scale * dp / q) * kernels.form_times(j, d)
                } else {
                    Vec3A::ZERO
                };
                let curl = grad.cross(vj);
                let a = &mut row[(span.x0 + n) * PER_POINT..][..PER_POINT];
                let moment = -scale * dp * q / 3.0;
                let add = [
                    w,
                    grad.x,
                    grad.y,
                    grad.z,
                    w * vj.x,
                    w * vj.y,
                    w * vj.z,
                    curl.x,
                    curl.y,
                    curl.z,
                    moment,
                ];
                for (a, b) in a.iter_mut().zip(add) {
                    *a += b;
                }
            }
        };
        splat(coord, members, kernels, c, row, &mut acc);
        fields_of_block(coord, &acc, s)
    });
    let mut out = VolumeFields::default();
    for b in blocks {
        out.surface.extend(b.surface);
        out.density.extend(b.density);
        out.velocity.extend(b.velocity);
        out.vorticity.extend(b.vorticity);
    }
    out
}

/// The voxels a block owns, from its accumulated sums.
fn fields_of_block(coord: [i32; 3], acc: &[f32], s: &VolumeSettings) -> VolumeFields {
    let mut f = VolumeFields::default();
    let o = coord.map(|c| c * BLOCK);
    let band = s.half_width * s.voxel_size;
    let n = BLOCK as usize;
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let a = &acc[((k * POINTS + j) * POINTS + i) * PER_POINT..][..PER_POINT];
                let phi = a[0];
                if phi <= 0.0 {
                    continue;
                }
                let ijk = [o[0] + i as i32, o[1] + j as i32, o[2] + k as i32];
                let grad = Vec3A::new(a[1], a[2], a[3]);
                let g = grad.length();
                if g > 0.0 {
                    let distance = (s.iso - phi) / g;
                    if distance.abs() < band {
                        f.surface.push((ijk, distance));
                    }
                }
                if phi >= s.min_density {
                    f.density.push((ijk, phi));
                    let vel = Vec3A::new(a[4], a[5], a[6]) / phi;
                    let curl = (Vec3A::new(a[7], a[8], a[9]) - grad.cross(vel)) / a[10].max(1e-6);
                    f.velocity.push((ijk, vel.to_array()));
                    f.vorticity.push((ijk, curl.length()));
                }
            }
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lattice ball of particles in rigid rotation v = Ω × x: inside, the sampled velocity is Ω × x and the
    /// vorticity |∇×v| = 2|Ω|; the level set is negative inside, positive outside, and about zero at the
    /// ball's radius.
    #[test]
    fn rigid_rotation_gives_twice_omega_and_a_signed_band() {
        let r = 0.01f32;
        let d = 2.0 * r;
        let omega = Vec3A::new(0.0, 2.0, 0.0);
        let radius = 0.2f32;
        let mut x = Vec::new();
        let m = (radius / d) as i32 + 1;
        for k in -m..=m {
            for j in -m..=m {
                for i in -m..=m {
                    let p = Vec3A::new(i as f32, j as f32, k as f32) * d;
                    if p.length() < radius {
                        x.push(p);
                    }
                }
            }
        }
        let v: Vec<Vec3A> = x.iter().map(|p| omega.cross(*p)).collect();
        let s = VolumeSettings {
            voxel_size: r,
            iso: 0.5,
            half_width: 3.0,
            min_density: 0.01,
        };
        let f = sample(&Kernels::isotropic(&x, 4.0 * r, d * d * d), &v, &s);
        let at =
            |list: &[([i32; 3], f32)], ijk: [i32; 3]| list.iter().find(|e| e.0 == ijk).map(|e| e.1);
        // Interior voxels (the kernel's support inside the ball): 2|Ω| within 2 %.
        let mut checked = 0;
        let mut worst = 0.0f32;
        for (ijk, w) in &f.vorticity {
            let p = Vec3A::new(ijk[0] as f32, ijk[1] as f32, ijk[2] as f32) * r;
            if p.length() < radius - 5.0 * r {
                worst = worst.max((w / 4.0 - 1.0).abs());
                checked += 1;
            }
        }
        eprintln!("vorticity: worst relative error {worst} over {checked} voxels");
        assert!(worst < 0.02 && checked > 1000, "worst {worst}");
        let vel = f.velocity.iter().find(|e| e.0 == [5, 0, 0]).unwrap().1;
        let expect = omega.cross(Vec3A::new(5.0 * r, 0.0, 0.0));
        assert!((Vec3A::from(vel) - expect).length() < 0.02 * expect.length());
        // The band: at the centre nothing (deep inside); just inside the edge negative, just outside positive.
        assert_eq!(at(&f.surface, [0, 0, 0]), None);
        // The particles' volume (lattice points within R) is a ball of about R: the zero crossing lies near
        // index 20 on the +x axis.
        let band: Vec<(i32, f32)> = (17..26)
            .filter_map(|i| at(&f.surface, [i, 0, 0]).map(|d| (i, d)))
            .collect();
        eprintln!("band along +x: {band:?}");
        let inside = at(&f.surface, [19, 0, 0]).unwrap();
        let outside = at(&f.surface, [21, 0, 0]).unwrap();
        assert!(inside < 0.0 && outside > 0.0, "{inside} {outside}");
        assert!((at(&f.surface, [20, 0, 0]).unwrap()).abs() < 0.5 * r);
        // Each voxel once.
        let mut ijks: Vec<_> = f.density.iter().map(|e| e.0).collect();
        let n = ijks.len();
        ijks.sort();
        ijks.dedup();
        assert_eq!(ijks.len(), n);
    }
}
