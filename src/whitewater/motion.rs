//! Classification and motion of the diffuse particles (Ihmsen et al. 2012, §4.3), one substep at a time,
//! in the fluid state at the substep's end.
//!
//! A particle's kind follows its fluid neighbour count within the support h: spray below `spray_below`,
//! bubbles above `bubbles_above`, foam between. ṽ_f is the fluid velocity at the particle,
//! Σ v_j W̃(x − x_j) / Σ W̃(x − x_j) (eq. 11). Then, over Δt:
//!
//! - spray: ballistic with linear air drag, v ← v + Δt (g − c_air v), x ← x + Δt v (eq. 12 with drag);
//! - foam: carried by the fluid, v ← ṽ_f, x ← x + Δt ṽ_f (eq. 13); it ages towards its lifetime;
//! - bubbles: buoyancy and drag, v ← v + Δt (−k_b g + k_d (ṽ_f − v)), x ← x + Δt v (eq. 14; the drag
//!   factor k_d Δt is capped at 1 so a long substep cannot overshoot).

use super::particle::{Diffuse, Kind};
use super::potentials::weight;
use super::settings::Settings;
use crate::surface::grid::Around;
use glam::{Vec3, Vec3A};

/// The fluid around a point: its neighbour count within h and ṽ_f (zero with no neighbours), from the
/// fluid particles `around` its cell.
pub fn fluid_at(p: Vec3A, x: &[Vec3A], v: &[Vec3A], around: &Around, h: f32) -> (u32, Vec3A) {
    let (mut count, mut sum_w, mut sum_v) = (0u32, 0.0f32, Vec3A::ZERO);
    around.for_each_within(x, p, h, |j, _, d2| {
        let w = weight(d2.sqrt(), h);
        count += 1;
        sum_w += w;
        sum_v += w * v[j as usize];
    });
    let v_f = if sum_w > 0.0 {
        sum_v / sum_w
    } else {
        Vec3A::ZERO
    };
    (count, v_f)
}

/// The kind for a neighbour count.
pub fn classify(s: &Settings, neighbours: u32) -> Kind {
    if neighbours < s.spray_below {
        Kind::Spray
    } else if neighbours > s.bubbles_above {
        Kind::Bubble
    } else {
        Kind::Foam
    }
}

/// One substep of `d`: classified by the fluid (`neighbours`, `v_f`) at its position, moved, aged.
/// Returns `None` when its foam lifetime is over.
pub fn advance(
    s: &Settings,
    mut d: Diffuse,
    neighbours: u32,
    v_f: Vec3A,
    gravity: Vec3A,
    dt: f32,
) -> Option<Diffuse> {
    d.kind = classify(s, neighbours);
    let (mut x, mut v) = (Vec3A::from(d.x), Vec3A::from(d.v));
    match d.kind {
        Kind::Spray => {
            v += dt * (gravity - s.air_drag as f32 * v);
            x += dt * v;
        }
        Kind::Foam => {
            v = v_f;
            x += dt * v;
            d.life -= dt;
        }
        Kind::Bubble => {
            let drag = (s.bubble_drag as f32 * dt).min(1.0);
            v += -dt * s.buoyancy as f32 * gravity + drag * (v_f - v);
            x += dt * v;
        }
    }
    d.x = Vec3::from(x);
    d.v = Vec3::from(v);
    d.age += dt;
    (d.life > 0.0).then_some(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn particle(kind: Kind) -> Diffuse {
        Diffuse {
            x: Vec3::ZERO,
            v: Vec3::new(1.0, 0.0, 0.0),
            age: 0.0,
            life: 1.0,
            kind,
        }
    }

    const G: Vec3A = Vec3A::new(0.0, -9.81, 0.0);

    #[test]
    fn classification_follows_the_neighbour_count() {
        let s = Settings::default();
        assert_eq!(classify(&s, 0), Kind::Spray);
        assert_eq!(classify(&s, 5), Kind::Spray);
        assert_eq!(classify(&s, 6), Kind::Foam);
        assert_eq!(classify(&s, 20), Kind::Foam);
        assert_eq!(classify(&s, 21), Kind::Bubble);
    }

    #[test]
    fn spray_falls_foam_follows_the_fluid_and_bubbles_rise() {
        let s = Settings {
            air_drag: 0.0,
            ..Settings::default()
        };
        let dt = 0.01;
        let spray = advance(&s, particle(Kind::Foam), 0, Vec3A::ZERO, G, dt).unwrap();
        assert_eq!(spray.kind, Kind::Spray);
        assert!((spray.v.y + 9.81 * dt).abs() < 1e-6 && spray.v.x == 1.0);
        assert_eq!(spray.life, 1.0, "spray does not age towards the lifetime");
        let flow = Vec3A::new(0.0, 0.0, 2.0);
        let foam = advance(&s, particle(Kind::Spray), 10, flow, G, dt).unwrap();
        assert_eq!((foam.kind, Vec3A::from(foam.v)), (Kind::Foam, flow));
        assert!((foam.x.z - 0.02).abs() < 1e-7 && (foam.life - 0.99).abs() < 1e-6);
        let bubble = advance(&s, particle(Kind::Foam), 30, Vec3A::ZERO, G, dt).unwrap();
        assert_eq!(bubble.kind, Kind::Bubble);
        assert!(bubble.v.y > 0.0 && bubble.v.x < 1.0, "{:?}", bubble.v);
        // Foam at the end of its life is gone.
        let old = Diffuse {
            life: 0.005,
            ..particle(Kind::Foam)
        };
        assert!(advance(&s, old, 10, flow, G, dt).is_none());
    }

    #[test]
    fn the_fluid_velocity_is_the_weighted_mean_of_the_neighbours() {
        let x = vec![
            Vec3A::ZERO,
            Vec3A::new(0.02, 0.0, 0.0),
            Vec3A::new(1.0, 0.0, 0.0),
        ];
        let v = vec![Vec3A::X, Vec3A::Y, Vec3A::Z];
        let h = 0.04;
        let grid = crate::surface::grid::Grid::new(&x, h);
        let p = Vec3A::new(0.005, 0.0, 0.0);
        let (n, v_f) = fluid_at(p, &x, &v, &grid.around(grid.cell(p)), h);
        assert_eq!(n, 2);
        // Weights 1 − 0.005/0.04 = 0.875 and 1 − 0.015/0.04 = 0.625.
        let expected = (0.875 * Vec3A::X + 0.625 * Vec3A::Y) / 1.5;
        assert!((v_f - expected).length() < 1e-6, "{v_f}");
    }
}
