//! Guidance: a guided near field, as Houdini's Guided Ocean Layer keeps a FLIP layer at the ocean's
//! velocities. Every fluid particle's velocity relaxes towards a target sea at the rate w(x, t)/τ,
//!
//! v ← u + e^(−w Δt/τ) (v − u),   u = u_target(x, t),
//!
//! the exact solution over the step of dv/dt = (w/τ)(u − v) with u and w held: the blend does not depend
//! on Δt, and a particle keeps its own velocity where w = 0. Only velocities are guided; the water level
//! follows through the density solve (continuity), as in the relaxation zones.
//!
//! The weight w ∈ [0, 1] lives on a lattice of spacing 2r over the container and is interpolated at the
//! particles (trilinear). At each node it is g_solid · max(g_surface, g_band):
//! - g_solid = s((d − d_free − δ)/d_blend), d the distance to the nearest guided solid (the static ones
//!   given as node distances, the bodies from their boundary particles at the current pose, less the
//!   particles' spacing 2r), s the smoothstep 3t² − 2t³ on [0, 1] and δ the cell's diagonal. Since the
//!   distance changes by at most δ across a cell, every corner of a cell holding a point nearer than
//!   d_free has g_solid = 0: w is 0 within `free_distance` of every solid, exactly, and 1 from
//!   d_free + d_blend + 2δ on.
//! - g_surface = s((η − y − d_depth − δ_y)/d_blend) with η the top of the highest particle in the four
//!   cells around the node's column, when a free depth is asked (1 otherwise): the top layer is left free.
//! - g_band = s(1 − d_band/d_blend), d_band the distance to the nearest relaxation band: w reaches 1 at
//!   the bands' inner edges, so guidance and bands meet without a seam.
//!
//! The target is sampled on its own lattice (spacing 2h across, h up: its cost is per column) at the nodes
//! of cells holding water, every 20 ms and linearly in between ([`Sampled`]). The unit is a function of
//! the positions, velocities, body poses and time only: it has no state to checkpoint, and each particle
//! is written by itself (the same bytes on any thread count). Frames carry the weight as `guide_weight`.

use super::force::{Flow, Force, FrameFields, FrameProperty};
use super::lattice::{Lattice, Sampled};
use super::target::Target;
use crate::sph::neighbours::UniformGrid;
use crate::sph::particles::permute;
use glam::Vec3A;
use rayon::prelude::*;
use std::sync::Arc;

/// The name of the weight's frame property.
pub const WEIGHT: &str = "guide_weight";

/// The guidance of a run, in solver units.
#[derive(Clone)]
pub struct Spec {
    pub target: Arc<dyn Target>,
    /// τ, s.
    pub tau: f32,
    /// The weight lattice (spacing 2r over the container).
    pub weights: Lattice,
    /// Per node of `weights`, the distance to the nearest guided static solid, m (∞ for none).
    pub static_distance: Vec<f32>,
    pub free_distance: f32,
    pub blend_distance: f32,
    /// The free top layer's depth, m; `None`: guided up to the surface.
    pub free_depth: Option<f32>,
    /// The guided bodies (their index among the run's moving solids).
    pub bodies: Vec<u32>,
    /// The spacing of the bodies' boundary particles, m: a surface point is at most this far from one.
    pub body_spacing: f32,
    /// The relaxation bands, as boxes.
    pub bands: Vec<(Vec3A, Vec3A)>,
    /// The target lattice's spacing along x, y and z, m.
    pub target_spacing: Vec3A,
}

impl std::fmt::Debug for Spec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Spec")
            .field("tau", &self.tau)
            .field("weights", &self.weights)
            .field("free_distance", &self.free_distance)
            .field("blend_distance", &self.blend_distance)
            .field("free_depth", &self.free_depth)
            .field("bodies", &self.bodies)
            .finish_non_exhaustive()
    }
}

/// The smoothstep s(t) = 3t² − 2t³ of t clamped to [0, 1].
pub fn smoothstep(t: f32) -> f32 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

impl Spec {
    /// The node weight of a solid at distance `d` (module doc: g_solid).
    pub fn solid_weight(&self, d: f32) -> f32 {
        let delta = self.weights.spacing().length();
        smoothstep((d - self.free_distance - delta) / self.blend_distance)
    }

    /// The distance beyond which g_solid is 1.
    pub fn reach(&self) -> f32 {
        self.free_distance + self.blend_distance + self.weights.spacing().length()
    }

    /// g_band at `x` (module doc).
    fn band_weight(&self, x: Vec3A) -> f32 {
        self.bands
            .iter()
            .map(|&(lo, hi)| {
                let d = (lo - x).max(x - hi).max(Vec3A::ZERO).length();
                smoothstep(1.0 - d / self.blend_distance)
            })
            .fold(0.0, f32::max)
    }
}

/// The guidance unit: its spec, the static part of the node weights, and this step's weights.
pub struct Guide {
    spec: Spec,
    /// g_solid of the static solids, and g_band (with a free depth only), per node.
    static_solid: Vec<f32>,
    band: Vec<f32>,
    /// This step's w per node, and per particle (slot order).
    node_weight: Vec<f32>,
    /// Whether `node_weight` holds the static weights (no body and no free depth moved them).
    fixed: bool,
    weight: Vec<f32>,
    target: Sampled,
}

/// The unit for `spec`, over `particles` fluid particles; none without a spec.
pub fn build(spec: Option<&Spec>, particles: usize) -> Option<Box<dyn Force>> {
    spec.map(|s| Box::new(Guide::new(s.clone(), particles)) as Box<dyn Force>)
}

/// The distance from each node of `lattice` to the nearest of `points`, capped at `cap`.
pub fn nearest_distance(lattice: &Lattice, points: &[Vec3A], cap: f32) -> Vec<f32> {
    let mut grid = UniformGrid::new(cap);
    grid.build(points);
    (0..lattice.len())
        .into_par_iter()
        .map(|n| grid.nearest(lattice.node(lattice.ijk(n)), cap))
        .collect()
}

/// The boundary particles of the moving solids as the step sees them: positions and each one's body
/// (crate::sph::coupling::BodyCoupling::body_of).
#[derive(Clone, Copy)]
pub struct Bodies<'a> {
    pub x: &'a [Vec3A],
    pub body_of: &'a [u32],
}

impl Guide {
    /// The unit for `spec` over `particles` fluid particles: the static solids' and the bands' node
    /// weights computed once.
    pub fn new(spec: Spec, particles: usize) -> Self {
        let l = spec.weights;
        let static_solid = (spec.static_distance.iter())
            .map(|&d| spec.solid_weight(d))
            .collect();
        // g_band only lifts g_surface: without a free depth it never counts.
        let band = match spec.free_depth {
            Some(_) => (0..l.len())
                .map(|i| spec.band_weight(l.node(l.ijk(i))))
                .collect(),
            None => Vec::new(),
        };
        let target = Sampled::new(Lattice::with_spacings(l.min, l.max, spec.target_spacing));
        Guide {
            spec,
            static_solid,
            band,
            node_weight: Vec::new(),
            fixed: false,
            weight: vec![0.0; particles],
            target,
        }
    }

    /// The weight each particle had in the last step (slot order).
    pub fn weights(&self) -> &[f32] {
        &self.weight
    }

    /// This step's node weights (module doc) from the fluid positions `x` and the bodies' particles.
    fn weigh(&mut self, x: &[Vec3A], bodies: Option<Bodies>) {
        let (spec, l) = (&self.spec, self.spec.weights);
        let moving = !spec.bodies.is_empty() && bodies.is_some();
        if !moving && spec.free_depth.is_none() {
            // Static solids only (g_surface = 1, so g_band does not count): the weights do not change
            // from step to step.
            if !self.fixed {
                self.node_weight = self.static_solid.clone();
                self.fixed = true;
            }
            return;
        }
        self.fixed = false;
        let mut solid = self.static_solid.clone();
        if let (false, Some(bodies)) = (spec.bodies.is_empty(), bodies) {
            let points: Vec<Vec3A> = (bodies.x.iter().zip(bodies.body_of))
                .filter(|(_, b)| spec.bodies.contains(b))
                .map(|(&p, _)| p)
                .collect();
            if !points.is_empty() {
                let cap = spec.reach() + spec.body_spacing;
                let d = nearest_distance(&l, &points, cap);
                for (s, d) in solid.iter_mut().zip(d) {
                    *s = s.min(spec.solid_weight(d - spec.body_spacing));
                }
            }
        }
        self.node_weight = match spec.free_depth {
            None => solid,
            Some(depth) => {
                let n = l.nodes;
                let mut top = vec![f32::NEG_INFINITY; n[0] * n[2]];
                for &p in x {
                    let (base, _) = l.cell(p);
                    for (di, dk) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let c = &mut top[(base[0] + di) + n[0] * (base[2] + dk)];
                        *c = c.max(p.y);
                    }
                }
                let dy = l.spacing().y;
                (solid.iter().zip(&self.band).enumerate())
                    .map(|(i, (s, b))| {
                        let ijk = l.ijk(i);
                        let below = top[ijk[0] + n[0] * ijk[2]] - l.node(ijk).y;
                        let surface = smoothstep((below - depth - dy) / spec.blend_distance);
                        s * surface.max(*b)
                    })
                    .collect()
            }
        };
    }

    /// v ← u + e^(−w Δt/τ)(v − u) at the start-of-step positions `x` and `time`, for a step of `dt`
    /// (module doc).
    pub fn guide(
        &mut self,
        x: &[Vec3A],
        bodies: Option<Bodies>,
        v: &mut [Vec3A],
        time: f64,
        dt: f32,
    ) {
        self.weigh(x, bodies);
        let l = self.spec.weights;
        let nodes = &self.node_weight;
        // The target at the nodes of cells that hold water (those of the free zones too: the target is
        // sampled once in Δτ, while a pass over the weights first would cost every step).
        let lattice = self.target.lattice;
        let used = lattice.used_by(x.iter().copied());
        let u = self.target.at(self.spec.target.as_ref(), &used, time);
        let rate = dt / self.spec.tau;
        self.weight.resize(v.len(), 0.0);
        (v.par_iter_mut().zip(self.weight.par_iter_mut()))
            .zip(x.par_iter())
            .for_each(|((v, w), &x)| {
                *w = l.interpolate(nodes, x).clamp(0.0, 1.0);
                if *w > 0.0 {
                    let u = lattice.interpolate(&u, x);
                    *v = u + (-*w * rate).exp() * (*v - u);
                }
            });
    }
}

impl Force for Guide {
    /// [`Guide::guide`] at the start-of-step positions and time, before v += Δt a.
    fn commit(&mut self, flow: &Flow, v: &mut [Vec3A], dt: f32) {
        let bodies = flow.pairs.bodies.map(|b| Bodies {
            x: flow.pairs.boundary_x,
            body_of: &b.body_of,
        });
        self.guide(flow.x, bodies, v, flow.time, dt);
    }

    fn permute(&mut self, perm: &[u32]) {
        permute(&mut self.weight, perm);
    }

    /// `guide_weight`: the w each particle was guided with in the step that ended at the frame.
    fn frame_properties(&self, _frame: &FrameFields, out: &mut Vec<FrameProperty>) {
        out.push(FrameProperty {
            name: WEIGHT,
            values: self.weight.clone(),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// u = (1, 0, 0.5 y) everywhere.
    struct Current;

    impl Target for Current {
        fn velocity(&self, x: Vec3A, _t: f64) -> Vec3A {
            Vec3A::new(1.0, 0.0, 0.5 * x.y)
        }
    }

    /// A 1 m box at spacing 0.05 with a solid at x = 0 (distance x to it), free within 0.2 m.
    fn spec() -> Spec {
        let weights = Lattice::new(Vec3A::ZERO, Vec3A::ONE, 0.05);
        Spec {
            target: Arc::new(Current),
            tau: 0.1,
            static_distance: (0..weights.len())
                .map(|i| weights.node(weights.ijk(i)).x)
                .collect(),
            weights,
            free_distance: 0.2,
            blend_distance: 0.2,
            free_depth: None,
            bodies: Vec::new(),
            body_spacing: 0.05,
            bands: Vec::new(),
            target_spacing: Vec3A::splat(0.1),
        }
    }

    fn unit(spec: &Spec, n: usize) -> Guide {
        Guide::new(spec.clone(), n)
    }

    #[test]
    fn the_blend_does_not_depend_on_the_step() {
        let s = spec();
        let x = vec![Vec3A::new(0.9, 0.3, 0.5), Vec3A::new(0.33, 0.6, 0.2)];
        let v0 = vec![Vec3A::new(-0.4, 0.2, 0.0); 2];
        let run = |steps: usize| {
            let mut g = unit(&s, 2);
            let mut v = v0.clone();
            for k in 0..steps {
                let dt = 0.05 / steps as f32;
                g.guide(&x, None, &mut v, k as f64 * dt as f64, dt);
            }
            (v, g.weight.clone())
        };
        let (one, w) = run(1);
        let (many, _) = run(50);
        for (a, b) in one.iter().zip(&many) {
            assert!(
                (*a - *b).length() < 1e-5,
                "{a} after one step, {b} after 50"
            );
        }
        // Far from the solid, w = 1 and the velocity is u + e^(−Δt/τ)(v − u).
        assert_eq!(w[0], 1.0);
        let u = Current.velocity(x[0], 0.0);
        let want = u + (-0.5f32).exp() * (v0[0] - u);
        assert!((one[0] - want).length() < 1e-5, "{} against {want}", one[0]);
        // The second particle is on the ramp: guided less than the first.
        assert!(w[1] > 0.0 && w[1] < 1.0, "w = {}", w[1]);
    }

    #[test]
    fn water_within_the_free_distance_is_not_guided() {
        let s = spec();
        let n = 400;
        let x: Vec<Vec3A> = (0..n)
            .map(|i| Vec3A::new(i as f32 / n as f32, 0.37, 0.61))
            .collect();
        let v0 = vec![Vec3A::new(0.0, -0.3, 0.1); n];
        let mut v = v0.clone();
        let mut g = unit(&s, n);
        g.guide(&x, None, &mut v, 0.0, 0.01);
        let reach = s.free_distance + s.blend_distance + 2.0 * s.weights.spacing().length();
        for ((p, w), (v, v0)) in x.iter().zip(&g.weight).zip(v.iter().zip(&v0)) {
            if p.x < s.free_distance {
                assert_eq!(*w, 0.0, "w at x = {}", p.x);
                assert_eq!(v, v0, "guided at x = {}", p.x);
            }
            if p.x >= reach {
                assert!(*w >= 1.0 - 1e-6, "w = {w} at x = {}", p.x);
            }
        }
        // The weight rises monotonically in between.
        assert!(g.weight.windows(2).all(|p| p[1] >= p[0] - 1e-6));
    }

    /// A wall of body 1's particles at x = 0.9; body 0's at x = 0.1 is not a guided solid.
    #[test]
    fn bodies_are_free_at_their_current_pose() {
        let mut s = spec();
        s.static_distance = vec![f32::INFINITY; s.weights.len()];
        s.bodies = vec![1];
        let wall = |x: f32| {
            (0..21 * 21).map(move |i| Vec3A::new(x, (i % 21) as f32 / 20.0, (i / 21) as f32 / 20.0))
        };
        let body: Vec<Vec3A> = wall(0.9).chain(wall(0.1)).collect();
        let body_of: Vec<u32> = (0..body.len()).map(|i| (i < 441) as u32).collect();
        let bodies = Bodies {
            x: &body,
            body_of: &body_of,
        };
        let x: Vec<Vec3A> = (0..200)
            .map(|i| Vec3A::new(i as f32 / 200.0, 0.5, 0.5))
            .collect();
        let mut v = vec![Vec3A::ZERO; x.len()];
        let mut g = unit(&s, x.len());
        g.guide(&x, Some(bodies), &mut v, 0.0, 0.01);
        let free = x
            .iter()
            .zip(g.weights())
            .filter(|(p, _)| (p.x - 0.9).abs() < s.free_distance);
        assert!(free.clone().count() > 30);
        for (p, w) in free {
            assert_eq!(*w, 0.0, "w at {p}");
        }
        assert_eq!(
            g.weights()[20],
            1.0,
            "beside body 0, at x = 0.1, the water is guided"
        );
        // Without the bodies' particles (a step that sees none), nothing is free.
        g.guide(&x, None, &mut v, 0.0, 0.01);
        assert!(g.weights().iter().all(|&w| w >= 1.0 - 1e-6));
    }

    /// Water 0.5 m deep in columns at z = 0.5 and in a band at z = 0.95: the top 0.1 m is free outside
    /// the band, guided in it.
    #[test]
    fn the_free_top_layer_is_guided_again_at_the_bands() {
        let mut s = spec();
        s.static_distance = vec![f32::INFINITY; s.weights.len()];
        s.free_depth = Some(0.1);
        s.bands = vec![(Vec3A::new(0.0, 0.0, 0.9), Vec3A::new(1.0, 1.0, 1.0))];
        let column = |z: f32| {
            (0..30 * 21)
                .map(move |i| Vec3A::new(0.3 + (i % 30) as f32 / 50.0, (i / 30) as f32 / 40.0, z))
        };
        let x: Vec<Vec3A> = column(0.5).chain(column(0.95)).collect();
        let mut v = vec![Vec3A::ZERO; x.len()];
        let mut g = unit(&s, x.len());
        g.guide(&x, None, &mut v, 0.0, 0.01);
        let (mut top, mut deep, mut band) = (0, 0, 0);
        for (p, &w) in x.iter().zip(g.weights()) {
            if p.z < 0.9 && p.y > 0.5 - 0.1 {
                assert_eq!(w, 0.0, "the top layer at {p} is guided");
                top += 1;
            }
            if p.z < 0.9 && p.y < 0.5 - 0.1 - 0.2 - 0.1 {
                assert!(w >= 1.0 - 1e-6, "deep water at {p}: w = {w}");
                deep += 1;
            }
            if p.z > 0.9 {
                assert!(w >= 1.0 - 1e-6, "the band's water at {p}: w = {w}");
                band += 1;
            }
        }
        assert!(top > 0 && deep > 0 && band > 0);
    }
}
