//! The diffuse particle and its kinds.

use glam::Vec3;

/// What a diffuse particle is, by its fluid neighbours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Kind {
    Spray = 0,
    Foam = 1,
    Bubble = 2,
}

impl Kind {
    pub const ALL: [Kind; 3] = [Kind::Spray, Kind::Foam, Kind::Bubble];

    /// The kind stored as `value` (0 spray, 1 foam, 2 bubble).
    pub fn from_u8(value: u8) -> Option<Kind> {
        Kind::ALL.get(value as usize).copied()
    }

    pub fn name(self) -> &'static str {
        match self {
            Kind::Spray => "spray",
            Kind::Foam => "foam",
            Kind::Bubble => "bubbles",
        }
    }
}

/// One diffuse particle: 36 bytes (`the_particle_is_36_bytes`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diffuse {
    pub x: Vec3,
    pub v: Vec3,
    /// Time since it was made, s.
    pub age: f32,
    /// Foam lifetime left, s.
    pub life: f32,
    pub kind: Kind,
}
