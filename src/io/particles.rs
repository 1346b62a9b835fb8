//! The import stage's particle files (their names are `pipeline::layout`'s): the fluid's positions and
//! velocities, and the boundary's positions and volumes V_b, little-endian float32 behind a magic and a
//! count.

use super::atomic;
use glam::Vec3A;
use std::io::{self, Write};
use std::path::Path;

/// The particles of the two files, as read.
#[derive(Clone, Debug, PartialEq)]
pub struct Particles {
    pub fluid_x: Vec<Vec3A>,
    pub fluid_v: Vec<Vec3A>,
    pub boundary_x: Vec<Vec3A>,
    /// The boundary particles' volumes V_b (m³).
    pub boundary_volume: Vec<f32>,
}

/// The particles to write, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    pub fluid_x: &'a [Vec3A],
    pub fluid_v: &'a [Vec3A],
    pub boundary_x: &'a [Vec3A],
    /// The boundary particles' volumes V_b (m³).
    pub boundary_volume: &'a [f32],
}

const FLUID: &[u8; 8] = b"HYSPHFL1";
const BOUNDARY: &[u8; 8] = b"HYSPHBD2";

fn write_file(
    path: &Path,
    magic: &[u8; 8],
    n: usize,
    floats: impl Iterator<Item = f32>,
) -> io::Result<()> {
    atomic::write_with(path, |w| {
        w.write_all(magic)?;
        w.write_all(&(n as u64).to_le_bytes())?;
        for f in floats {
            w.write_all(&f.to_le_bytes())?;
        }
        Ok(())
    })
}

/// Writes the fluid file (positions and velocities) and the boundary file (positions and volumes).
pub fn write(fluid_file: &Path, boundary_file: &Path, p: View<'_>) -> io::Result<()> {
    let fluid = p
        .fluid_x
        .iter()
        .zip(p.fluid_v)
        .flat_map(|(x, v)| [x.x, x.y, x.z, v.x, v.y, v.z]);
    write_file(fluid_file, FLUID, p.fluid_x.len(), fluid)?;
    let boundary = (p.boundary_x.iter())
        .zip(p.boundary_volume)
        .flat_map(|(x, v)| [x.x, x.y, x.z, *v]);
    write_file(boundary_file, BOUNDARY, p.boundary_x.len(), boundary)
}

fn read_file(path: &Path, magic: &[u8; 8], per: usize) -> io::Result<Vec<f32>> {
    let bytes = std::fs::read(path)?;
    let bad = |what: String| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {what}", path.display()),
        )
    };
    if bytes.len() < 16 || &bytes[..8] != magic {
        return Err(bad("not a hysph particle file".into()));
    }
    let n = u64::from_le_bytes(bytes[8..16].try_into().unwrap()) as usize;
    // A damaged count must not wrap around into a length that matches.
    let expected = (4 * per).checked_mul(n).and_then(|b| b.checked_add(16));
    if expected != Some(bytes.len()) {
        return Err(bad(format!(
            "{} bytes, expected {} for {n} particles (truncated?)",
            bytes.len(),
            expected.map_or_else(|| "more than can be addressed".into(), |e| e.to_string())
        )));
    }
    Ok(bytes[16..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect())
}

/// Reads what [`write()`] wrote.
pub fn read(fluid_file: &Path, boundary_file: &Path) -> io::Result<Particles> {
    let f = read_file(fluid_file, FLUID, 6)?;
    let b = read_file(boundary_file, BOUNDARY, 4)?;
    Ok(Particles {
        fluid_x: f
            .chunks_exact(6)
            .map(|c| Vec3A::new(c[0], c[1], c[2]))
            .collect(),
        fluid_v: f
            .chunks_exact(6)
            .map(|c| Vec3A::new(c[3], c[4], c[5]))
            .collect(),
        boundary_x: b
            .chunks_exact(4)
            .map(|c| Vec3A::new(c[0], c[1], c[2]))
            .collect(),
        boundary_volume: b.chunks_exact(4).map(|c| c[3]).collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        let tmp = tempfile::tempdir().unwrap();
        let p = Particles {
            fluid_x: vec![Vec3A::new(1.0, 2.0, 3.0)],
            fluid_v: vec![Vec3A::new(-1.0, 0.5, 0.0)],
            boundary_x: vec![Vec3A::ZERO, Vec3A::X],
            boundary_volume: vec![1e-6, 2e-6],
        };
        let view = View {
            fluid_x: &p.fluid_x,
            fluid_v: &p.fluid_v,
            boundary_x: &p.boundary_x,
            boundary_volume: &p.boundary_volume,
        };
        let (fluid, boundary) = (tmp.path().join("f.bin"), tmp.path().join("b.bin"));
        write(&fluid, &boundary, view).unwrap();
        assert_eq!(read(&fluid, &boundary).unwrap(), p);
        std::fs::write(&fluid, b"HYSPHFL1").unwrap();
        assert!(read(&fluid, &boundary).is_err());
    }
}
