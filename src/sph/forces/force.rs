//! The interface of a non-pressure force unit ([`Force`]), what it reads of a step ([`Flow`]) and of a
//! frame ([`FrameFields`]), and gravity, which starts every step's acceleration (crate::sph::forces).

use crate::sph::fields::{At, Pairs};
use glam::Vec3A;

/// a_i = g for every particle.
pub fn gravity(g: Vec3A, acc: &mut [Vec3A]) {
    acc.iter_mut().for_each(|a| *a = g);
}

/// What a unit reads of the step: the neighbour sums and the fields at the start-of-step positions.
#[derive(Clone, Copy)]
pub struct Flow<'a> {
    pub pairs: Pairs<'a>,
    /// The start-of-step positions, with the gradient cache where `pairs` has one.
    pub at: At<'a>,
    pub x: &'a [Vec3A],
    /// ρ_i at the start of the step.
    pub density: &'a [f32],
    /// 1/m_0, the difference curl's lattice calibration (crate::sph::boundary::lattice_first_moment).
    pub curl_scale: f32,
    /// Time at the start of the step, s.
    pub time: f64,
}

/// What a frame offers the units for their properties (slot order).
pub struct FrameFields<'a> {
    /// The vorticity ∇×v_i (difference curl, Eq. 29) at the frame's positions.
    pub curl: &'a [Vec3A],
}

/// A named per-particle float property of a frame.
pub struct FrameProperty {
    pub name: &'static str,
    pub values: Vec<f32>,
}

/// The name of the |∇×v| frame property.
pub const VORTICITY: &str = "vorticity";

/// The `vorticity` frame property, |∇×v|_i, which both turbulence models write.
pub fn vorticity_property(frame: &FrameFields) -> FrameProperty {
    FrameProperty {
        name: VORTICITY,
        values: frame.curl.iter().map(|c| c.length()).collect(),
    }
}

/// One non-pressure force model. Every phase has a default that does nothing, so a unit implements only
/// what it takes part in (module doc for the order).
pub trait Force: Send {
    /// Filters the velocities `v` in place (XSPH smoothing).
    fn filter_velocity(&mut self, _flow: &Flow, _v: &mut [Vec3A]) {}

    /// Adds the unit's acceleration at velocities `v` to `acc`.
    fn accelerate(&mut self, _flow: &Flow, _v: &[Vec3A], _acc: &mut [Vec3A]) {}

    /// An upper bound on Δt besides CFL (the conservative micropolar form's explicit friction).
    fn max_time_step(&self) -> Option<f32> {
        None
    }

    /// Commits the step of length `dt`. `v` are the velocities before v += Δt a, which a unit may also
    /// change (a relaxation zone blending them towards a target).
    fn commit(&mut self, _flow: &Flow, _v: &mut [Vec3A], _dt: f32) {}

    /// Reorders the per-particle state by `perm` (`perm[new] = old`), as the fluid's re-sort does.
    fn permute(&mut self, _perm: &[u32]) {}

    /// The micro-rotation ω_i the unit carries (slot order), for the energies and angular momentum.
    fn angular_velocity(&self) -> Option<&[Vec3A]> {
        None
    }

    /// Appends the unit's frame properties, in slot order, in the order they are written.
    fn frame_properties(&self, _frame: &FrameFields, _out: &mut Vec<FrameProperty>) {}

    /// The unit's checkpoint section (`None`: no state to keep).
    fn save(&self) -> Option<Vec<u8>> {
        None
    }

    /// Continues from the section [`Self::save`] wrote; an error says what does not fit.
    fn load(&mut self, _bytes: &[u8]) -> Result<(), String> {
        Ok(())
    }
}

/// Per-particle vectors as a checkpoint section: three little-endian f32 a vector.
pub fn vectors_to_bytes(v: &[Vec3A]) -> Vec<u8> {
    v.iter()
        .flat_map(|p| p.to_array())
        .flat_map(f32::to_le_bytes)
        .collect()
}

/// Reads [`vectors_to_bytes`]' section of `n` vectors.
pub fn vectors_from_bytes(bytes: &[u8], n: usize) -> Result<Vec<Vec3A>, String> {
    if bytes.len() != 12 * n {
        return Err(format!(
            "{} bytes, expected {} for {n} particles",
            bytes.len(),
            12 * n
        ));
    }
    let f = |c: &[u8]| f32::from_le_bytes(c.try_into().expect("four bytes"));
    Ok(bytes
        .chunks_exact(12)
        .map(|c| Vec3A::new(f(&c[..4]), f(&c[4..8]), f(&c[8..])))
        .collect())
}
