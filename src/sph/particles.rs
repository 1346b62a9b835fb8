//! Particle state as structure of arrays: fluid particles that move, and static boundary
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
        permute(&mut self.x, perm);
        permute(&mut self.v, perm);
        permute(&mut self.density, perm);
        permute(&mut self.alpha, perm);
        permute(&mut self.kappa, perm);
        permute(&mut self.kappa_v, perm);
        permute(&mut self.id, perm);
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

/// Reorders one per-particle array by `perm` (`perm[new] = old`), as [`Fluid::permute`] does every array
/// (and force units their own state, crate::sph::forces::Force::permute).
pub fn permute<T: Copy>(values: &mut Vec<T>, perm: &[u32]) {
    *values = perm.iter().map(|&o| values[o as usize]).collect();
}

/// Boundary particles: positions and volumes V_b = ψ_b / ρ_0 (Akinci et al. 2012's ψ; see `boundary` for how
/// walls and meshes get theirs). Static walls come first; the particles of moving solids (crate::sph::coupling) follow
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
