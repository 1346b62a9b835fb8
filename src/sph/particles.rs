//! Particle state as structure of arrays (DESIGN.md): fluid particles that move, and static boundary
//! particles with their Akinci et al. 2012 volumes ψ_b / ρ_0.

use glam::Vec3A;

/// Fluid particles. Every per-particle array has the same length and order; `id` maps the current (z-order
/// sorted) slot back to the particle's index in the scene, which is the order frames are written in.
#[derive(Clone, Debug, Default)]
pub struct Fluid {
    pub x: Vec<Vec3A>,
    pub v: Vec<Vec3A>,
    /// ρ_i (Eq. 6) at the start of the step, kg/m³.
    pub density: Vec<f32>,
    /// DFSPH factor α_i (Eq. 12 with the sign taken positive; volumes instead of masses, see docs/solvers.md).
    pub alpha: Vec<f32>,
    /// Warm start of the density solve: last step's summed κ_i (DFSPH), or summed −λ_i / Δt² (HYSPH, the
    /// same quantity: a position correction −λ over Δt²). Checkpointed.
    pub kappa: Vec<f32>,
    /// Warm start of the divergence-free solve: last step's summed κ_i^v.
    pub kappa_v: Vec<f32>,
    pub id: Vec<u32>,
    /// ω_i, the micro-rotation of the micropolar model (Section 3.1), 1/s; zero without it.
    pub omega: Vec<Vec3A>,
}

impl Fluid {
    /// Particles at rest positions `x` with velocities `v`.
    pub fn new(x: Vec<Vec3A>, v: Vec<Vec3A>) -> Self {
        let n = x.len();
        assert_eq!(n, v.len());
        Self {
            x,
            v,
            density: vec![0.0; n],
            alpha: vec![0.0; n],
            kappa: vec![0.0; n],
            kappa_v: vec![0.0; n],
            id: (0..n as u32).collect(),
            omega: vec![Vec3A::ZERO; n],
        }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Reorders every array by `perm` (`perm[new] = old`).
    pub fn permute(&mut self, perm: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, perm: &[u32]) {
            *v = perm.iter().map(|&o| v[o as usize]).collect();
        }
        apply(&mut self.x, perm);
        apply(&mut self.v, perm);
        apply(&mut self.density, perm);
        apply(&mut self.alpha, perm);
        apply(&mut self.kappa, perm);
        apply(&mut self.kappa_v, perm);
        apply(&mut self.id, perm);
        apply(&mut self.omega, perm);
    }

    /// `values` (in slot order) rearranged into scene order, via `id`.
    pub fn in_scene_order<T: Copy + Default>(&self, values: &[T]) -> Vec<T> {
        let mut out = vec![T::default(); values.len()];
        for (slot, &id) in self.id.iter().enumerate() {
            out[id as usize] = values[slot];
        }
        out
    }
}

/// Boundary particles: positions and volumes V_b = ψ_b / ρ_0 (Akinci et al. 2012's ψ; see `boundary` for how
/// walls and meshes get theirs). Static walls come first; the particles of rigid bodies (crate::rigid) follow
/// and move with their body.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Boundary {
    pub x: Vec<Vec3A>,
    pub volume: Vec<f32>,
    /// Velocities v_b, empty while every boundary particle is static.
    pub velocity: Vec<Vec3A>,
}

impl Boundary {
    /// v_i − v_b for a fluid velocity `u` next to boundary particle `b`.
    #[inline(always)]
    pub fn relative(&self, u: Vec3A, b: usize) -> Vec3A {
        if self.velocity.is_empty() {
            u
        } else {
            u - self.velocity[b]
        }
    }
}
