//! Full-state checkpoints (`sim/checkpoints/checkpoint_0010.bin`): a little-endian binary of
//! [`SimState`] behind a magic and a version, written atomically. Integrity is the manifest's BLAKE3 hash;
//! the reader still checks sizes, so a truncated file is an error, never a silently shorter state.
//!
//! Version 4: the core state (steps, time, Δt_prev, the time step's iteration bound, the particle
//! count; per particle x, v, κ, κ^v, id), then the named sections of the components that keep their own
//! state (the moving solids, the force units: crate::sph::SimState::sections), as a count (u32) and per
//! section its name's length (u32), the name (UTF-8), its length (u64) and its bytes.
//!
//! Earlier versions still read: version 1 is the core state without the iteration bound (read as none),
//! version 2 appends ω_i (read into the micropolar unit's section), version 3 adds the iteration bound
//! after Δt_prev; all three end, in scenes with rigid bodies, with the length and bytes of rapier's state
//! (read into the bodies' section).

use super::atomic;
use crate::sph::forces::TurbulenceKind;
use crate::sph::simulation::BODIES_SECTION;
use crate::sph::{Section, SimState};
use glam::Vec3A;
use std::io::{self, Write};
use std::path::Path;

const MAGIC: &[u8; 8] = b"HYSPHCK4";
/// The magics of versions 1, 2, 3 and 4, in order.
const MAGICS: [&[u8; 8]; 4] = [b"HYSPHCK1", b"HYSPHCK2", b"HYSPHCK3", MAGIC];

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
        w.write_all(&(state.sections.len() as u32).to_le_bytes())?;
        for s in &state.sections {
            w.write_all(&(s.name.len() as u32).to_le_bytes())?;
            w.write_all(s.name.as_bytes())?;
            w.write_all(&(s.bytes.len() as u64).to_le_bytes())?;
            w.write_all(&s.bytes)?;
        }
        Ok(())
    })
}

/// Reads a checkpoint of any version; an error names what is wrong with the file.
pub fn read(path: &Path) -> io::Result<SimState> {
    let bytes = std::fs::read(path)?;
    let bad = |what: &str| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {what}", path.display()),
        )
    };
    let magic = bytes.get(..8);
    let version = MAGICS
        .iter()
        .position(|m| magic == Some(&m[..]))
        .map(|k| k + 1);
    // Header: magic, steps, time, Δt_prev, (versions 3, 4) the iteration bound, the particle count.
    let head = if version >= Some(3) { 40 } else { 36 };
    let Some(version) = version.filter(|_| bytes.len() >= head) else {
        return Err(bad("not a hysph checkpoint"));
    };
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let n = u64_at(head - 8) as usize;
    let truncated = |expected: usize| {
        bad(&format!(
            "{} bytes, expected {expected} for {n} particles (truncated?)",
            bytes.len()
        ))
    };
    let core_end = n
        .checked_mul(12 + 12 + 4 + 4 + 4)
        .and_then(|b| b.checked_add(head))
        .filter(|&e| e <= bytes.len())
        .ok_or_else(|| truncated(head + n.saturating_mul(36)))?;
    let sections = if version == 4 {
        read_sections(&bytes, core_end).map_err(|e| match e {
            SectionError::Truncated(expected) => truncated(expected),
            SectionError::Name => bad("a section name is not UTF-8"),
        })?
    } else {
        old_sections(&bytes, core_end, n, version == 2 || version == 3).map_err(truncated)?
    };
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
    let base = head + 24 * n;
    Ok(SimState {
        steps: u64_at(8),
        time: f64::from_le_bytes(bytes[16..24].try_into().unwrap()),
        dt_prev: f32_at(24),
        dt_iterations: if version >= 3 {
            f32_at(28)
        } else {
            f32::INFINITY
        },
        x: vecs(head),
        v: vecs(head + 12 * n),
        kappa: (0..n).map(|i| f32_at(base + 4 * i)).collect(),
        kappa_v: (0..n).map(|i| f32_at(base + 4 * n + 4 * i)).collect(),
        id: (0..n).map(|i| u32_at(base + 8 * n + 4 * i)).collect(),
        sections,
    })
}

/// What is wrong with a version-4 file's sections.
enum SectionError {
    /// The file ends early: the length it would need (at least).
    Truncated(usize),
    Name,
}

/// The sections of a version-4 file, from `start` to the end of `bytes` exactly.
fn read_sections(bytes: &[u8], start: usize) -> Result<Vec<Section>, SectionError> {
    let take = |at: &mut usize, len: usize| -> Result<&[u8], SectionError> {
        let end = at
            .checked_add(len)
            .ok_or(SectionError::Truncated(usize::MAX))?;
        let b = bytes.get(*at..end).ok_or(SectionError::Truncated(end))?;
        *at = end;
        Ok(b)
    };
    let mut at = start;
    let count = u32::from_le_bytes(take(&mut at, 4)?.try_into().unwrap());
    let mut sections = Vec::new();
    for _ in 0..count {
        let len = u32::from_le_bytes(take(&mut at, 4)?.try_into().unwrap()) as usize;
        let name = std::str::from_utf8(take(&mut at, len)?).map_err(|_| SectionError::Name)?;
        let name = name.to_string();
        let len = u64::from_le_bytes(take(&mut at, 8)?.try_into().unwrap()) as usize;
        let bytes = take(&mut at, len)?.to_vec();
        sections.push(Section { name, bytes });
    }
    if at != bytes.len() {
        return Err(SectionError::Truncated(at));
    }
    Ok(sections)
}

/// The sections of a version 1–3 file after its core state at `start`: rapier's trailing block as the
/// bodies' section and, `with_omega` (versions 2, 3), the ω_i of the `n` particles as the micropolar
/// section (the same bytes: three little-endian f32 a particle). The error is the length expected.
fn old_sections(
    bytes: &[u8],
    start: usize,
    n: usize,
    with_omega: bool,
) -> Result<Vec<Section>, usize> {
    let particles_end = start + if with_omega { 12 * n } else { 0 };
    let body_len = match bytes.get(particles_end..particles_end + 8) {
        Some(b) => u64::from_le_bytes(b.try_into().unwrap()) as usize,
        None => 0,
    };
    let expected = if body_len > 0 {
        particles_end.saturating_add(8).saturating_add(body_len)
    } else {
        particles_end
    };
    if bytes.len() != expected {
        return Err(expected);
    }
    let mut sections = Vec::new();
    if body_len > 0 {
        sections.push(Section {
            name: BODIES_SECTION.into(),
            bytes: bytes[particles_end + 8..].to_vec(),
        });
    }
    if with_omega {
        sections.push(Section {
            name: TurbulenceKind::Micropolar.name().into(),
            bytes: bytes[start..particles_end].to_vec(),
        });
    }
    Ok(sections)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::forces::vectors_to_bytes;

    fn state(sections: Vec<Section>) -> SimState {
        SimState {
            steps: 42,
            time: 0.125,
            dt_prev: 1e-3,
            dt_iterations: 2.5e-3,
            x: vec![Vec3A::new(1.0, 2.0, 3.0), Vec3A::new(-1.0, 0.5, 0.25)],
            v: vec![Vec3A::new(0.1, 0.2, 0.3), Vec3A::ZERO],
            kappa: vec![0.5, -0.25],
            kappa_v: vec![1.5, 2.5],
            id: vec![1, 0],
            sections,
        }
    }

    fn omega() -> Vec<Vec3A> {
        vec![Vec3A::new(0.5, -2.0, 4.0), Vec3A::new(1e-3, 0.0, -7.0)]
    }

    fn truncate(path: &Path, by: usize) {
        let bytes = std::fs::read(path).unwrap();
        std::fs::write(path, &bytes[..bytes.len() - by]).unwrap();
    }

    /// A state with the bodies' and the micropolar unit's sections reads back as written; a file cut
    /// anywhere in its sections is an error.
    #[test]
    fn sections_round_trip_and_truncation_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.bin");
        let plain = state(Vec::new());
        write(&path, &plain).unwrap();
        assert_eq!(read(&path).unwrap(), plain);
        let micropolar = state(vec![
            Section {
                name: BODIES_SECTION.into(),
                bytes: b"{\"bodies\":[]}".to_vec(),
            },
            Section {
                name: "micropolar".into(),
                bytes: vectors_to_bytes(&omega()),
            },
        ]);
        write(&path, &micropolar).unwrap();
        assert_eq!(read(&path).unwrap(), micropolar);
        for by in [1, 12, 30] {
            write(&path, &micropolar).unwrap();
            truncate(&path, by);
            assert!(read(&path).unwrap_err().to_string().contains("truncated"));
        }
    }

    /// A version-3 file (core state, ω_i, rapier's block) reads with its ω as the micropolar section and
    /// its bodies as the bodies' section; a version-1 file reads with neither and no iteration bound.
    #[test]
    fn version_3_and_1_files_still_read() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.bin");
        let s = state(Vec::new());
        let core = |magic: &[u8; 8], bound: bool| {
            let mut b = magic.to_vec();
            b.extend(s.steps.to_le_bytes());
            b.extend(s.time.to_le_bytes());
            b.extend(s.dt_prev.to_le_bytes());
            if bound {
                b.extend(s.dt_iterations.to_le_bytes());
            }
            b.extend((s.x.len() as u64).to_le_bytes());
            b.extend(vectors_to_bytes(&s.x));
            b.extend(vectors_to_bytes(&s.v));
            for k in s.kappa.iter().chain(&s.kappa_v) {
                b.extend(k.to_le_bytes());
            }
            for i in &s.id {
                b.extend(i.to_le_bytes());
            }
            b
        };
        let rapier = b"{\"bodies\":[]}";
        let mut v3 = core(b"HYSPHCK3", true);
        v3.extend(vectors_to_bytes(&omega()));
        v3.extend((rapier.len() as u64).to_le_bytes());
        v3.extend(rapier);
        std::fs::write(&path, &v3).unwrap();
        let read3 = read(&path).unwrap();
        assert_eq!(
            read3,
            state(vec![
                Section {
                    name: BODIES_SECTION.into(),
                    bytes: rapier.to_vec(),
                },
                Section {
                    name: "micropolar".into(),
                    bytes: vectors_to_bytes(&omega()),
                },
            ])
        );
        assert_eq!(
            crate::sph::forces::vectors_from_bytes(read3.section("micropolar").unwrap(), 2)
                .unwrap(),
            omega()
        );
        truncate(&path, 1);
        assert!(read(&path).unwrap_err().to_string().contains("truncated"));
        std::fs::write(&path, core(b"HYSPHCK1", false)).unwrap();
        assert_eq!(
            read(&path).unwrap(),
            SimState {
                dt_iterations: f32::INFINITY,
                ..state(Vec::new())
            }
        );
    }
}
