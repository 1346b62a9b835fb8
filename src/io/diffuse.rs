//! Whitewater frames (`whitewater/whitewater_NNNN.ply`): binary little-endian PLY, one `vertex` element
//! with float x y z vx vy vz, uchar type (0 spray, 1 foam, 2 bubble), float age (s since it was made) and
//! float life (foam lifetime left, s). The floats are the state's own, so a frame read back is the exact
//! state to resume from.

use super::atomic;
use crate::whitewater::{Diffuse, Kind};
use glam::Vec3;
use std::io::{self, Write};
use std::path::Path;

const PROPERTIES: &str = "property float x\nproperty float y\nproperty float z\n\
property float vx\nproperty float vy\nproperty float vz\nproperty uchar type\n\
property float age\nproperty float life\nend_header\n";

/// Bytes per particle in the file.
const RECORD: usize = 6 * 4 + 1 + 2 * 4;

/// Writes `particles` to `path` (atomically), with `comment` in the header.
pub fn write(path: &Path, particles: &[Diffuse], comment: &str) -> io::Result<()> {
    let mut bytes = Vec::with_capacity(256 + RECORD * particles.len());
    write!(
        bytes,
        "ply\nformat binary_little_endian 1.0\ncomment {comment}\nelement vertex {}\n{PROPERTIES}",
        particles.len()
    )?;
    for d in particles {
        for f in [d.x.x, d.x.y, d.x.z, d.v.x, d.v.y, d.v.z] {
            bytes.extend_from_slice(&f.to_le_bytes());
        }
        bytes.push(d.kind as u8);
        bytes.extend_from_slice(&d.age.to_le_bytes());
        bytes.extend_from_slice(&d.life.to_le_bytes());
    }
    atomic::write_bytes(path, &bytes)
}

/// Reads what [`write`] wrote.
pub fn read(path: &Path) -> io::Result<Vec<Diffuse>> {
    let bytes = std::fs::read(path)?;
    let bad = |what: &str| super::ply::invalid(path, what.to_string());
    let end = b"end_header\n";
    let header_end = bytes
        .windows(end.len())
        .position(|w| w == end)
        .ok_or_else(|| bad("not a PLY file (no end_header)"))?
        + end.len();
    let header = std::str::from_utf8(&bytes[..header_end]).map_err(|_| bad("bad header"))?;
    if !header.starts_with("ply\nformat binary_little_endian 1.0\n")
        || !header.ends_with(PROPERTIES)
    {
        return Err(bad("not a hysph whitewater frame (its properties differ)"));
    }
    let count: usize = header
        .lines()
        .find_map(|l| l.strip_prefix("element vertex "))
        .and_then(|n| n.trim().parse().ok())
        .ok_or_else(|| bad("no vertex count"))?;
    let body = &bytes[header_end..];
    if Some(body.len()) != count.checked_mul(RECORD) {
        return Err(bad(&format!(
            "{} bytes of particles, expected {} for {count} (truncated?)",
            body.len(),
            count.saturating_mul(RECORD)
        )));
    }
    let f = |c: &[u8], k: usize| f32::from_le_bytes(c[4 * k..4 * k + 4].try_into().unwrap());
    body.chunks_exact(RECORD)
        .map(|c| {
            let kind =
                Kind::from_u8(c[24]).ok_or_else(|| bad("a particle type is not 0, 1 or 2"))?;
            Ok(Diffuse {
                x: Vec3::new(f(c, 0), f(c, 1), f(c, 2)),
                v: Vec3::new(f(c, 3), f(c, 4), f(c, 5)),
                kind,
                age: f32::from_le_bytes(c[25..29].try_into().unwrap()),
                life: f32::from_le_bytes(c[29..33].try_into().unwrap()),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_exact_and_damage_is_an_error() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("w.ply");
        let particles = vec![
            Diffuse {
                x: Vec3::new(0.1, 0.2, 0.3),
                v: Vec3::new(-1.0, 2.5, 1e-7),
                age: 0.25,
                life: 1.75,
                kind: Kind::Bubble,
            },
            Diffuse {
                x: Vec3::new(1.0, f32::MIN_POSITIVE, -3.0),
                v: Vec3::ZERO,
                age: 0.0,
                life: 2.0,
                kind: Kind::Spray,
            },
        ];
        write(&path, &particles, "test").unwrap();
        assert_eq!(read(&path).unwrap(), particles);
        write(&path, &[], "empty").unwrap();
        assert!(read(&path).unwrap().is_empty());
        write(&path, &particles, "test").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        assert!(read(&path).is_err());
    }
}
