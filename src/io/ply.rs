//! Particle frames as binary little-endian PLY: one `vertex` element with float32 properties
//! x y z vx vy vz density, then the extra properties a run's force units name (omega_x omega_y omega_z
//! and vorticity with the micropolar model, vorticity with vorticity confinement; crate::sph::forces),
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

/// Extra float properties of a frame after [`PARTICLE_PROPERTIES`], in file order: each name with its
/// values (scene order, as long as the positions).
pub type Extras<'a> = [(&'a str, &'a [f32])];

/// One particle's record: the values of [`PARTICLE_PROPERTIES`], and its index into the extras.
#[derive(Clone, Copy)]
struct ParticleRecord<'a> {
    base: [f32; 7],
    index: usize,
    extras: &'a Extras<'a>,
}

impl PropertyAccess for ParticleRecord<'_> {
    fn new() -> Self {
        Self {
            base: [0.0; 7],
            index: 0,
            extras: &[],
        }
    }

    fn get_float(&self, name: &str) -> Option<f32> {
        match PARTICLE_PROPERTIES.iter().position(|p| *p == name) {
            Some(k) => Some(self.base[k]),
            None => extra(self.extras, name, self.index),
        }
    }
}

/// The value of the extra property `name` for record `index`, if `extras` has it.
pub(super) fn extra(extras: &Extras, name: &str, index: usize) -> Option<f32> {
    extras
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, values)| values[index])
}

/// Writes a particle frame to `path` (atomically). Slices are in scene order and of equal length.
pub fn write_particles(
    path: &Path,
    x: &[Vec3A],
    v: &[Vec3A],
    density: &[f32],
    extras: &Extras,
    comment: &str,
) -> io::Result<()> {
    let mut header = Header::new();
    header.encoding = Encoding::BinaryLittleEndian;
    header.comments.push(comment.to_string());
    let mut vertex = ElementDef::new("vertex".to_string());
    let names = PARTICLE_PROPERTIES
        .iter()
        .copied()
        .chain(extras.iter().map(|(n, _)| *n));
    for p in names {
        vertex.properties.add(PropertyDef::new(
            p.to_string(),
            PropertyType::Scalar(ScalarType::Float),
        ));
    }
    vertex.count = x.len();
    header.elements.add(vertex.clone());
    let records: Vec<ParticleRecord> = (0..x.len())
        .map(|i| ParticleRecord {
            base: [x[i].x, x[i].y, x[i].z, v[i].x, v[i].y, v[i].z, density[i]],
            index: i,
            extras,
        })
        .collect();
    let writer = Writer::<ParticleRecord>::new();
    atomic::write_with(path, |w| {
        writer.write_header(w, &header)?;
        writer.write_payload_of_element(w, &records, &vertex, &header)?;
        Ok(())
    })
}

/// A particle frame read back: positions, velocities and densities in file order, and the frame's other
/// float properties (`omega_x`, `vorticity`, `guide_weight`, …) by name, in file order.
pub struct ParticleFrame {
    pub x: Vec<Vec3A>,
    pub v: Vec<Vec3A>,
    pub density: Vec<f32>,
    pub extras: Vec<(String, Vec<f32>)>,
}

impl ParticleFrame {
    /// The values of the extra property `name`, if the frame has it.
    pub fn property(&self, name: &str) -> Option<&[f32]> {
        (self.extras.iter())
            .find(|(n, _)| n == name)
            .map(|(_, v)| &v[..])
    }
}

/// The error for a PLY file at `path` that is not what was asked for.
pub(super) fn invalid(path: &Path, what: String) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!("{}: {what}", path.display()),
    )
}

/// Any PLY file (ASCII or binary), parsed into ply-rs-bw's generic elements.
pub(super) fn read_any(
    path: &Path,
) -> io::Result<ply_rs_bw::ply::Ply<ply_rs_bw::ply::DefaultElement>> {
    let mut f = io::BufReader::new(std::fs::File::open(path)?);
    ply_rs_bw::parser::Parser::<ply_rs_bw::ply::DefaultElement>::new()
        .read_ply(&mut f)
        .map_err(|e| invalid(path, format!("not a readable PLY file ({e})")))
}

/// A frame as [`write_particles`] writes it, read directly: binary little-endian, one `vertex` element of
/// float properties only, starting with [`PARTICLE_PROPERTIES`]. `None` for any other layout (the general
/// parser reads those).
fn read_own_frame(bytes: &[u8]) -> Option<ParticleFrame> {
    let end = b"end_header\n";
    let header_end = bytes.windows(end.len()).position(|w| w == end)? + end.len();
    let header = std::str::from_utf8(&bytes[..header_end]).ok()?;
    let mut lines = header.lines();
    if lines.next()? != "ply" || lines.next()? != "format binary_little_endian 1.0" {
        return None;
    }
    let (mut count, mut names) = (None, Vec::new());
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["comment", ..] | ["end_header"] => {}
            ["element", "vertex", n] if count.is_none() => count = Some(n.parse::<usize>().ok()?),
            ["property", "float", name] if count.is_some() => names.push(*name),
            _ => return None,
        }
    }
    if names.len() < PARTICLE_PROPERTIES.len()
        || names[..PARTICLE_PROPERTIES.len()] != PARTICLE_PROPERTIES
    {
        return None;
    }
    let (count, per) = (count?, 4 * names.len());
    let body = &bytes[header_end..];
    if Some(body.len()) != count.checked_mul(per) {
        return None;
    }
    let f = |c: &[u8], k: usize| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap());
    let first = PARTICLE_PROPERTIES.len();
    let mut frame = ParticleFrame {
        x: Vec::with_capacity(count),
        v: Vec::with_capacity(count),
        density: Vec::with_capacity(count),
        extras: (names[first..].iter())
            .map(|n| (n.to_string(), Vec::with_capacity(count)))
            .collect(),
    };
    for c in body.chunks_exact(per) {
        frame.x.push(Vec3A::new(f(c, 0), f(c, 1), f(c, 2)));
        frame.v.push(Vec3A::new(f(c, 3), f(c, 4), f(c, 5)));
        frame.density.push(f(c, 6));
        for (k, (_, values)) in frame.extras.iter_mut().enumerate() {
            values.push(f(c, first + k));
        }
    }
    Some(frame)
}

/// Reads a particle frame written by [`write_particles`] (any PLY with float x y z vx vy vz density).
pub fn read_particles(path: &Path) -> io::Result<ParticleFrame> {
    if let Some(frame) = read_own_frame(&std::fs::read(path)?) {
        return Ok(frame);
    }
    read_particles_generally(path)
}

/// [`read_particles`] through ply-rs-bw's general parser (ASCII, other property orders and types).
fn read_particles_generally(path: &Path) -> io::Result<ParticleFrame> {
    use ply_rs_bw::ply::Property;
    let bad = |what: String| invalid(path, what);
    let ply = read_any(path)?;
    let vertices = ply
        .payload
        .get("vertex")
        .ok_or_else(|| bad("has no vertex element".into()))?;
    // The other float properties, in the header's order.
    let extra_names: Vec<String> = (ply.header.elements.get("vertex"))
        .map(|e| {
            (e.properties.iter())
                .filter(|(n, p)| {
                    !PARTICLE_PROPERTIES.contains(&n.as_str())
                        && p.data_type
                            == ply_rs_bw::ply::PropertyType::Scalar(
                                ply_rs_bw::ply::ScalarType::Float,
                            )
                })
                .map(|(n, _)| n.clone())
                .collect()
        })
        .unwrap_or_default();
    let mut frame = ParticleFrame {
        x: Vec::with_capacity(vertices.len()),
        v: Vec::with_capacity(vertices.len()),
        density: Vec::with_capacity(vertices.len()),
        extras: extra_names.into_iter().map(|n| (n, Vec::new())).collect(),
    };
    for (i, e) in vertices.iter().enumerate() {
        for (name, values) in frame.extras.iter_mut() {
            values.push(match e.get(name.as_str()) {
                Some(Property::Float(f)) => *f,
                _ => return Err(bad(format!("vertex {i} has no float property {name}"))),
            });
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The direct reader and the general parser read a written frame (with extra properties) alike.
    #[test]
    fn the_direct_reader_agrees_with_the_general_parser() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("f.ply");
        let x: Vec<Vec3A> = (0..50)
            .map(|i| Vec3A::new(i as f32, -0.5 * i as f32, 1e-3))
            .collect();
        let v: Vec<Vec3A> = x.iter().map(|p| *p * 0.25 + Vec3A::Y).collect();
        let density: Vec<f32> = (0..50).map(|i| 1000.0 + i as f32).collect();
        let omega: Vec<f32> = (0..50).map(|i| i as f32 * 0.1).collect();
        write_particles(&path, &x, &v, &density, &[("vorticity", &omega)], "test").unwrap();
        let direct = read_own_frame(&std::fs::read(&path).unwrap()).expect("our own layout");
        let general = read_particles_generally(&path).unwrap();
        assert_eq!(
            (&direct.x, &direct.v, &direct.density, &direct.extras),
            (&general.x, &general.v, &general.density, &general.extras)
        );
        assert_eq!(direct.x, x);
        assert_eq!(direct.property("vorticity"), Some(&omega[..]));
        // A truncated file is not read directly (and the general parser says why).
        let bytes = std::fs::read(&path).unwrap();
        assert!(read_own_frame(&bytes[..bytes.len() - 4]).is_none());
        std::fs::write(&path, &bytes[..bytes.len() - 4]).unwrap();
        assert!(read_particles(&path).is_err());
    }
}
