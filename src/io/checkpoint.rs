//! Full-state checkpoints (`sim/checkpoints/checkpoint_0010.bin`): a little-endian binary of
//! [`SimState`] behind a magic and a version, written atomically. Integrity is the manifest's BLAKE3 hash;
//! the reader still checks sizes, so a truncated file is an error, never a silently shorter state.
//! Version 2 appends ω_i (the micropolar model's angular velocities); version 1 files read with ω = 0.
//! Version 3 adds the time step's iteration bound after Δt_prev (crate::sph::step_control); earlier
//! versions read with none.
//! Scenes with rigid bodies end with the length and bytes of rapier's serialised state (crate::rigid).

use super::atomic;
use crate::sph::SimState;
use glam::Vec3A;
use std::io::{self, Write};
use std::path::Path;

const MAGIC: &[u8; 8] = b"HYSPHCK3";
const MAGIC_V2: &[u8; 8] = b"HYSPHCK2";
const MAGIC_V1: &[u8; 8] = b"HYSPHCK1";

/// Writes `state` to `path` atomically.
pub fn write(path: &Path, state: &SimState) -> io::Result<()> {
    atomic::write_with(path, |w| {
        w.write_all(MAGIC)?;
        w.write_all(&state.steps.to_le_bytes())?;
        w.write_all(&state.time.to_le_bytes())?;
        w.write_all(&state.dt_prev.to_le_bytes())?;
        w.write_all(&state.dt_iterations.to_le_bytes())?;
        w.write_all(&(state.x.len() as u64).to_le_bytes())?;
        for v in [&state.x, &state.v] {
            for p in v.iter() {
                for c in p.to_array() {
                    w.write_all(&c.to_le_bytes())?;
                }
            }
        }
        for a in [&state.kappa, &state.kappa_v] {
            for k in a.iter() {
                w.write_all(&k.to_le_bytes())?;
            }
        }
        for i in &state.id {
            w.write_all(&i.to_le_bytes())?;
        }
        for p in &state.omega {
            for c in p.to_array() {
                w.write_all(&c.to_le_bytes())?;
            }
        }
        // Only scenes with rigid bodies have a trailing block: its length, then rapier's state.
        if !state.bodies.is_empty() {
            w.write_all(&(state.bodies.len() as u64).to_le_bytes())?;
            w.write_all(&state.bodies)?;
        }
        Ok(())
    })
}

/// Reads a checkpoint; an error names what is wrong with the file.
pub fn read(path: &Path) -> io::Result<SimState> {
    let bytes = std::fs::read(path)?;
    let bad = |what: &str| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {what}", path.display()),
        )
    };
    let magic = bytes.get(..8);
    let version = [MAGIC_V1, MAGIC_V2, MAGIC]
        .iter()
        .position(|m| magic == Some(&m[..]))
        .map(|k| k + 1);
    // Header: magic, steps, time, Δt_prev, (version 3) the iteration bound, the particle count.
    let head = if version == Some(3) { 40 } else { 36 };
    let Some(version) = version.filter(|_| bytes.len() >= head) else {
        return Err(bad("not a hysph checkpoint"));
    };
    let with_omega = version >= 2;
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let n = u64_at(head - 8) as usize;
    let particles_end = head + n * (12 + 12 + 4 + 4 + 4 + if with_omega { 12 } else { 0 });
    let body_len = if bytes.len() >= particles_end + 8 {
        u64_at(particles_end) as usize
    } else {
        0
    };
    let expected = if body_len > 0 {
        particles_end + 8 + body_len
    } else {
        particles_end
    };
    if bytes.len() != expected {
        return Err(bad(&format!(
            "{} bytes, expected {expected} for {n} particles (truncated?)",
            bytes.len()
        )));
    }
    let vecs = |start: usize| -> Vec<Vec3A> {
        (0..n)
            .map(|i| {
                Vec3A::new(
                    f32_at(start + 12 * i),
                    f32_at(start + 12 * i + 4),
                    f32_at(start + 12 * i + 8),
                )
            })
            .collect()
    };
    let x = vecs(head);
    let v = vecs(head + 12 * n);
    let base = head + 24 * n;
    let kappa = (0..n).map(|i| f32_at(base + 4 * i)).collect();
    let kappa_v = (0..n).map(|i| f32_at(base + 4 * n + 4 * i)).collect();
    let id = (0..n)
        .map(|i| {
            u32::from_le_bytes(
                bytes[base + 8 * n + 4 * i..base + 8 * n + 4 * i + 4]
                    .try_into()
                    .unwrap(),
            )
        })
        .collect();
    let omega = if with_omega {
        vecs(base + 12 * n)
    } else {
        vec![Vec3A::ZERO; n]
    };
    Ok(SimState {
        steps: u64_at(8),
        time: f64::from_le_bytes(bytes[16..24].try_into().unwrap()),
        dt_prev: f32_at(24),
        dt_iterations: if version >= 3 {
            f32_at(28)
        } else {
            f32::INFINITY
        },
        x,
        v,
        kappa,
        kappa_v,
        id,
        omega,
        bodies: if body_len > 0 {
            bytes[particles_end + 8..].to_vec()
        } else {
            Vec::new()
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_truncation() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.bin");
        let state = SimState {
            steps: 42,
            time: 0.125,
            dt_prev: 1e-3,
            dt_iterations: 2.5e-3,
            x: vec![Vec3A::new(1.0, 2.0, 3.0), Vec3A::new(-1.0, 0.5, 0.25)],
            v: vec![Vec3A::new(0.1, 0.2, 0.3), Vec3A::ZERO],
            kappa: vec![0.5, -0.25],
            kappa_v: vec![1.5, 2.5],
            id: vec![1, 0],
            omega: vec![Vec3A::new(0.5, -2.0, 4.0), Vec3A::new(1e-3, 0.0, -7.0)],
            bodies: Vec::new(),
        };
        write(&path, &state).unwrap();
        assert_eq!(read(&path).unwrap(), state);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        assert!(read(&path).unwrap_err().to_string().contains("truncated"));
        let with_bodies = SimState {
            bodies: b"{\"bodies\":[]}".to_vec(),
            ..state
        };
        write(&path, &with_bodies).unwrap();
        assert_eq!(read(&path).unwrap(), with_bodies);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 1]).unwrap();
        assert!(read(&path).unwrap_err().to_string().contains("truncated"));
    }
}
