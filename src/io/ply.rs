//! Particle frames as binary little-endian PLY (DESIGN.md): one `vertex` element with float32 properties
//! x y z vx vy vz density, written through ply-rs-bw.

use super::atomic;
use glam::Vec3A;
use ply_rs_bw::ply::{
    Addable, ElementDef, Encoding, Header, PropertyAccess, PropertyDef, PropertyType, ScalarType,
};
use ply_rs_bw::writer::Writer;
use std::io;
use std::path::Path;

/// The frame properties, in file order.
pub const PARTICLE_PROPERTIES: [&str; 7] = ["x", "y", "z", "vx", "vy", "vz", "density"];

/// One particle's record: the values of [`PARTICLE_PROPERTIES`].
#[derive(Clone, Copy, Default)]
struct ParticleRecord([f32; 7]);

impl PropertyAccess for ParticleRecord {
    fn new() -> Self {
        Self::default()
    }

    fn get_float(&self, name: &str) -> Option<f32> {
        PARTICLE_PROPERTIES
            .iter()
            .position(|p| *p == name)
            .map(|i| self.0[i])
    }
}

/// Writes a particle frame to `path` (atomically). Slices are in scene order and of equal length.
pub fn write_particles(
    path: &Path,
    x: &[Vec3A],
    v: &[Vec3A],
    density: &[f32],
    comment: &str,
) -> io::Result<()> {
    let mut header = Header::new();
    header.encoding = Encoding::BinaryLittleEndian;
    header.comments.push(comment.to_string());
    let mut vertex = ElementDef::new("vertex".to_string());
    for p in PARTICLE_PROPERTIES {
        vertex.properties.add(PropertyDef::new(
            p.to_string(),
            PropertyType::Scalar(ScalarType::Float),
        ));
    }
    vertex.count = x.len();
    header.elements.add(vertex.clone());
    let records: Vec<ParticleRecord> = (0..x.len())
        .map(|i| ParticleRecord([x[i].x, x[i].y, x[i].z, v[i].x, v[i].y, v[i].z, density[i]]))
        .collect();
    let writer = Writer::<ParticleRecord>::new();
    atomic::write_with(path, |w| {
        writer.write_header(w, &header)?;
        writer.write_payload_of_element(w, &records, &vertex, &header)?;
        Ok(())
    })
}
