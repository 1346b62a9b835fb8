//! The scene's waves in the solver: the `[[relaxation_zone]]` bands as crate::sph::forces::relaxation
//! zones, each with its target sea (still water, a regular or JONSWAP wave, or the `[ocean]`'s strongest
//! waves, scene::ocean::kinematics) as linear kinematics over the still level. An "ocean" zone ignores
//! `direction` (the ocean's waves have their own).

use super::error::SceneError;
use super::loaded::LoadedScene;
use super::schema::{RelaxationZoneSpec, Side, WaveSpec};
use crate::ocean::wavemaker::{jonswap, regular};
use crate::ocean::Kinematics;
use crate::sph::forces::relaxation::{Target, Zone};
use glam::Vec3A;
use std::sync::Arc;

/// The half-cosine ramp from 0 at `start` to 1 at `start + ramp` (0 before, 1 after): the paddles' ramp,
/// ocean::wavemaker::ramp, in absolute time.
pub fn ramp_factor(t: f64, start: f64, ramp: f64) -> f64 {
    crate::ocean::wavemaker::ramp(t - start, ramp).0
}

/// A sea of linear waves over still water at y = `level`, switched on by the ramp: the target of a wave
/// zone. Above the still level the velocity profiles are evaluated with Wheeler stretching, y' =
/// (y − η) d/(d + η), which maps the water column [−d, η] onto linear theory's [−d, 0]; a point above
/// the crest takes the crest's velocity.
///
/// A closed tank has no net mass flux, while these waves carry one forward: with the stretched profile
/// the column [−d, η] holds (1 + η/d) times linear theory's flux c η, whose period mean is
/// M = Σ c_i a_i²/(2d) per unit width (c_i = ω_i/k_i; the cross terms of different waves average out).
/// The target therefore adds the uniform return current U_r = −M/d along each wave (scaled like M by
/// the ramp squared), the Eulerian current a closed flume has; without it a generating zone pumps water
/// out of itself (measured: the still level in a one-wavelength band fell by 0.1 H over 4 periods). In
/// deep water M = 0.
pub struct Sea {
    kinematics: Kinematics,
    /// The components' time-independent profile terms, computed once.
    profiles: Vec<crate::ocean::kinematics::Profile>,
    level: f64,
    start: f64,
    ramp: f64,
    /// U_r, (x, z), m/s.
    current: [f64; 2],
}

impl Sea {
    /// The sea of `kinematics` over still water at y = `level`, ramped in from `start` over `ramp`.
    pub fn new(kinematics: Kinematics, level: f64, start: f64, ramp: f64) -> Self {
        let d = kinematics.depth;
        let mut current = [0.0; 2];
        if d.is_finite() {
            for c in &kinematics.components {
                let k2 = c.k[0] * c.k[0] + c.k[1] * c.k[1];
                let f = -c.omega * c.amplitude * c.amplitude / (2.0 * k2 * d * d);
                current[0] += f * c.k[0];
                current[1] += f * c.k[1];
            }
        }
        Sea {
            profiles: kinematics.profiles(),
            kinematics,
            level,
            start,
            ramp,
            current,
        }
    }

    /// The return current U_r at full strength, (x, z), m/s.
    pub fn current(&self) -> [f64; 2] {
        self.current
    }
}

impl Target for Sea {
    fn velocity(&self, x: Vec3A, t: f64) -> Vec3A {
        let mut out = [Vec3A::ZERO];
        self.column(x.x, x.z, &[x.y], t, &mut out);
        out[0]
    }

    /// The ramped sea's velocity at each height: η and the phases once for the column, then Wheeler's
    /// stretching y' = (y − η) d/(d + η) (y clamped at the crest) at each height, the heights of a
    /// lattice column in one pass (ocean::kinematics::Column::velocities).
    fn column(&self, x: f32, z: f32, ys: &[f32], t: f64, out: &mut [Vec3A]) {
        let s = ramp_factor(t, self.start, self.ramp);
        if s == 0.0 {
            out.iter_mut().for_each(|o| *o = Vec3A::ZERO);
            return;
        }
        let column = (self.kinematics).column_with(&self.profiles, x as f64, z as f64, t);
        let eta = s * column.elevation;
        let d = self.kinematics.depth;
        let stretched: Vec<f64> = (ys.iter())
            .map(|&y| {
                let y = (y as f64 - self.level).min(eta);
                match d.is_finite() {
                    true => (y - eta) * d / (d + eta),
                    false => y - eta,
                }
            })
            .collect();
        let mut velocities = vec![[0.0; 3]; ys.len()];
        column.velocities(&stretched, &mut velocities);
        for (o, u) in out.iter_mut().zip(velocities) {
            let (ux, uz) = (
                s * u[0] + s * s * self.current[0],
                s * u[2] + s * s * self.current[1],
            );
            *o = Vec3A::new(ux as f32, (s * u[1]) as f32, uz as f32);
        }
    }
}

/// Still water: a numerical beach.
pub struct Still;

impl Target for Still {
    fn velocity(&self, _x: Vec3A, _t: f64) -> Vec3A {
        Vec3A::ZERO
    }
}

/// The direction (radians, in the x–z plane from +x towards +z) that waves made at `wall` travel: away
/// from it.
pub fn away_from(wall: Side) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    match wall {
        Side::MinusX => 0.0,
        Side::PlusX => PI,
        Side::MinusZ => FRAC_PI_2,
        Side::PlusZ => -FRAC_PI_2,
    }
}

/// The target `spec` over still water at `level` travelling towards `direction` (radians; regular and
/// JONSWAP waves), ramped in from `start` over `ramp`: still water, or a sea. `key` names the target in
/// errors.
pub fn sea(
    ls: &LoadedScene,
    key: &str,
    spec: &WaveSpec,
    level: f64,
    direction: f64,
    (start, ramp): (f64, f64),
) -> Result<Arc<dyn Target>, SceneError> {
    let depth = level - ls.scene.container.min[1];
    let kinematics = match spec {
        WaveSpec::Still => return Ok(Arc::new(Still)),
        WaveSpec::Regular {
            height,
            period,
            phase,
        } => regular(*height, *period, depth, direction, phase.to_radians()),
        WaveSpec::Jonswap {
            hs,
            tp,
            gamma,
            seed,
            components,
        } => jonswap(
            *hs,
            *tp,
            *gamma,
            *seed,
            *components as usize,
            depth,
            direction,
        ),
        WaveSpec::Ocean => match &ls.scene.ocean {
            Some(o) => super::ocean::kinematics(o),
            None => {
                return Err(ls.error_at(
                    &format!("{key}.type"),
                    "an \"ocean\" target needs an [ocean] section".into(),
                ))
            }
        },
    };
    Ok(Arc::new(Sea::new(kinematics, level, start, ramp)))
}

/// Zone `k`'s target: still water, or a sea over its level.
fn target(
    ls: &LoadedScene,
    k: usize,
    z: &RelaxationZoneSpec,
) -> Result<Arc<dyn Target>, SceneError> {
    let direction = z
        .direction
        .map(f64::to_radians)
        .unwrap_or_else(|| away_from(z.wall));
    sea(
        ls,
        &format!("relaxation_zone[{k}].target"),
        &z.target,
        z.level,
        direction,
        (z.start, z.ramp),
    )
}

/// The scene's relaxation zones, their targets sampled on a lattice of the kernel support h.
pub fn zones(ls: &LoadedScene) -> Result<Vec<Zone>, SceneError> {
    let s = &ls.scene;
    let h = (s.simulation.support_factor * s.simulation.particle_radius) as f32;
    s.relaxation_zone
        .iter()
        .enumerate()
        .map(|(k, z)| {
            let (axis, sign) = z.wall.axis_sign();
            let v = |a: [f64; 3]| Vec3A::new(a[0] as f32, a[1] as f32, a[2] as f32);
            Ok(Zone {
                min: v(z.cuboid.min),
                max: v(z.cuboid.max),
                axis,
                sign: sign as f32,
                target: target(ls, k, z)?,
                spacing: h,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_is_a_smooth_half_cosine() {
        assert_eq!(ramp_factor(0.5, 1.0, 2.0), 0.0);
        assert_eq!(ramp_factor(3.5, 1.0, 2.0), 1.0);
        assert!((ramp_factor(2.0, 1.0, 2.0) - 0.5).abs() < 1e-12);
        assert_eq!(ramp_factor(1.0, 1.0, 0.0), 0.0);
        assert_eq!(ramp_factor(1.0 + 1e-9, 1.0, 0.0), 1.0);
    }

    /// Under the still level (η small) the target is linear theory's velocity; at the crest the
    /// stretched profile gives the still surface's (y' = 0) velocity, where plain extrapolation would
    /// give e^{kη} times more.
    #[test]
    fn wheeler_stretching_maps_the_crest_onto_the_still_level() {
        let kin = regular(0.1, 1.2, 0.5, 0.0, 0.0);
        let sea = Sea::new(kin.clone(), 0.3, -10.0, 0.0);
        let u_r = sea.current()[0];
        // t = 0, x = 0: the crest (η = a = 0.05) is above x = 0.
        let eta = kin.elevation(0.0, 0.0, 0.0);
        assert!((eta - 0.05).abs() < 1e-12);
        let at_crest = sea.velocity(Vec3A::new(0.0, 0.3 + 0.05, 0.0), 0.0);
        let surface = kin.sample([0.0, 0.0, 0.0], 0.0).velocity;
        assert!((at_crest.x as f64 - surface[0] - u_r).abs() < 1e-6 * surface[0].abs().max(1.0));
        // Above the crest: the crest's value.
        let above = sea.velocity(Vec3A::new(0.0, 0.5, 0.0), 0.0);
        assert_eq!(above, at_crest);
        // At the bed the stretching does nothing: y' = −d.
        let bed = sea.velocity(Vec3A::new(0.0, 0.3 - 0.5, 0.0), 0.0);
        let linear = kin.sample([0.0, -0.5, 0.0], 0.0).velocity;
        assert!((bed.x as f64 - linear[0] - u_r).abs() < 1e-6);
    }

    /// The return current cancels the waves' mass flux: the depth-integrated mean of the target's
    /// horizontal velocity, ∫_{−d}^{η} u dy averaged over a period, is zero (to the quadrature's error),
    /// where the stretched waves alone carry M = c a²/(2d).
    #[test]
    fn the_return_current_cancels_the_mass_flux() {
        let (h, period, d) = (0.1, 1.2, 0.5);
        let kin = regular(h, period, d, 0.0, 0.0);
        let sea = Sea::new(kin.clone(), 0.0, -10.0, 0.0);
        let c = kin.components[0].omega / kin.components[0].k[0];
        let m = c * (h / 2.0) * (h / 2.0) / (2.0 * d);
        let (nt, ny) = (400, 800);
        let mut flux = 0.0;
        for it in 0..nt {
            let t = period * it as f64 / nt as f64;
            let eta = kin.elevation(0.0, 0.0, t);
            let dy = (d + eta) / ny as f64;
            for iy in 0..ny {
                let y = -d + (iy as f64 + 0.5) * dy;
                flux += sea.velocity(Vec3A::new(0.0, y as f32, 0.0), t).x as f64 * dy;
            }
        }
        flux /= nt as f64;
        assert!(sea.current()[0] < 0.0);
        assert!(flux.abs() < 0.01 * m, "net flux {flux:e} against M = {m:e}");
        // Without the current the same sum is M.
        let waves_alone = flux - sea.current()[0] * d;
        assert!(
            (waves_alone - m).abs() < 0.02 * m,
            "{waves_alone:e} against {m:e}"
        );
    }

    #[test]
    fn a_zone_makes_waves_that_travel_away_from_its_wall() {
        for (wall, dir) in [
            (Side::MinusX, [1.0, 0.0]),
            (Side::PlusX, [-1.0, 0.0]),
            (Side::MinusZ, [0.0, 1.0]),
            (Side::PlusZ, [0.0, -1.0]),
        ] {
            let k = regular(0.1, 1.0, 1.0, away_from(wall), 0.0).components[0].k;
            let norm = (k[0] * k[0] + k[1] * k[1]).sqrt();
            assert!((k[0] / norm - dir[0]).abs() < 1e-12 && (k[1] / norm - dir[1]).abs() < 1e-12);
        }
    }
}
