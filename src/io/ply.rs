//! Particle frames as binary little-endian PLY (DESIGN.md): one `vertex` element with float32 properties
//! x y z vx vy vz density (+ omega_x omega_y omega_z and vorticity where a turbulence model has them),
//! written through ply-rs-bw.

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

/// The optional properties, after [`PARTICLE_PROPERTIES`]: the micropolar ω_i, then |∇×v|.
pub const TURBULENCE_PROPERTIES: [&str; 4] = ["omega_x", "omega_y", "omega_z", "vorticity"];

/// Per-particle fields some runs add to a frame (scene order, same length as the positions).
#[derive(Clone, Copy, Default)]
pub struct FrameExtras<'a> {
    /// ω_i (micropolar model).
    pub omega: Option<&'a [Vec3A]>,
    /// |∇×v|_i (turbulence models).
    pub vorticity: Option<&'a [f32]>,
}

/// One particle's record: the values of [`PARTICLE_PROPERTIES`] then [`TURBULENCE_PROPERTIES`].
#[derive(Clone, Copy, Default)]
struct ParticleRecord([f32; 11]);

impl PropertyAccess for ParticleRecord {
    fn new() -> Self {
        Self::default()
    }

    fn get_float(&self, name: &str) -> Option<f32> {
        PARTICLE_PROPERTIES
            .iter()
            .chain(&TURBULENCE_PROPERTIES)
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
    extras: FrameExtras,
    comment: &str,
) -> io::Result<()> {
    let mut header = Header::new();
    header.encoding = Encoding::BinaryLittleEndian;
    header.comments.push(comment.to_string());
    let mut vertex = ElementDef::new("vertex".to_string());
    let mut names: Vec<&str> = PARTICLE_PROPERTIES.to_vec();
    if extras.omega.is_some() {
        names.extend(&TURBULENCE_PROPERTIES[..3]);
    }
    if extras.vorticity.is_some() {
        names.push(TURBULENCE_PROPERTIES[3]);
    }
    for p in names {
        vertex.properties.add(PropertyDef::new(
            p.to_string(),
            PropertyType::Scalar(ScalarType::Float),
        ));
    }
    vertex.count = x.len();
    header.elements.add(vertex.clone());
    let records: Vec<ParticleRecord> = (0..x.len())
        .map(|i| {
            let w = extras.omega.map_or(Vec3A::ZERO, |w| w[i]);
            let c = extras.vorticity.map_or(0.0, |c| c[i]);
            ParticleRecord([
                x[i].x, x[i].y, x[i].z, v[i].x, v[i].y, v[i].z, density[i], w.x, w.y, w.z, c,
            ])
        })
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
