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

/// A particle frame read back: positions, velocities and densities in file order.
pub struct ParticleFrame {
    pub x: Vec<Vec3A>,
    pub v: Vec<Vec3A>,
    pub density: Vec<f32>,
}

/// Reads a particle frame written by [`write_particles`] (any PLY with float x y z vx vy vz density).
pub fn read_particles(path: &Path) -> io::Result<ParticleFrame> {
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};
    let bad = |what: String| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {what}", path.display()),
        )
    };
    let mut f = io::BufReader::new(std::fs::File::open(path)?);
    let ply = Parser::<DefaultElement>::new()
        .read_ply(&mut f)
        .map_err(|e| bad(format!("not a readable PLY file ({e})")))?;
    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| bad("has no vertex element".into()))?;
    let mut frame = ParticleFrame {
        x: Vec::with_capacity(vertices.len()),
        v: Vec::with_capacity(vertices.len()),
        density: Vec::with_capacity(vertices.len()),
    };
    for (i, e) in vertices.iter().enumerate() {
        let mut values = [0.0f32; 7];
        for (value, name) in values.iter_mut().zip(PARTICLE_PROPERTIES) {
            *value = match e.get(name) {
                Some(Property::Float(f)) => *f,
                _ => return Err(bad(format!("vertex {i} has no float property {name}"))),
            };
        }
        frame.x.push(Vec3A::new(values[0], values[1], values[2]));
        frame.v.push(Vec3A::new(values[3], values[4], values[5]));
        frame.density.push(values[6]);
    }
    Ok(frame)
}
