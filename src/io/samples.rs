//! Cached boundary samples of a mesh (`OUT/<scene>/meshes/<key>.bin`): a magic, the sampling's cache key,
//! a count, then x y z V_b per sample as little-endian float32, closed by the BLAKE3 of everything before
//! it. A file whose key or checksum does not match is not used.

use super::atomic;
use glam::Vec3A;
use std::io::{self, Write};
use std::path::Path;

const MAGIC: &[u8; 8] = b"HYSPHMS1";

/// Writes samples `x` with volumes `volume` under `key` (64 hex digits).
pub fn write(path: &Path, key: &str, x: &[Vec3A], volume: &[f32]) -> io::Result<()> {
    let mut bytes = Vec::with_capacity(80 + 16 * x.len() + 32);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(key.as_bytes());
    bytes.extend_from_slice(&(x.len() as u64).to_le_bytes());
    for (p, v) in x.iter().zip(volume) {
        for f in [p.x, p.y, p.z, *v] {
            bytes.extend_from_slice(&f.to_le_bytes());
        }
    }
    let sum = blake3::hash(&bytes);
    atomic::write_with(path, |w| {
        w.write_all(&bytes)?;
        w.write_all(sum.as_bytes())
    })
}

/// Reads what [`write()`] wrote, if it was written under `key` and is intact.
pub fn read(path: &Path, key: &str) -> io::Result<(Vec<Vec3A>, Vec<f32>)> {
    let bytes = std::fs::read(path)?;
    let bad = |what: &str| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: {what}", path.display()),
        )
    };
    let head = 8 + key.len() + 8;
    if bytes.len() < head + 32 || &bytes[..8] != MAGIC || &bytes[8..8 + key.len()] != key.as_bytes()
    {
        return Err(bad("not the samples of this mesh and sampling"));
    }
    let n = u64::from_le_bytes(bytes[head - 8..head].try_into().unwrap()) as usize;
    let end = head + 16 * n;
    if bytes.len() != end + 32 || blake3::hash(&bytes[..end]).as_bytes() != &bytes[end..] {
        return Err(bad("truncated or damaged"));
    }
    let f: Vec<f32> = bytes[head..end]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    Ok((
        f.chunks_exact(4)
            .map(|c| Vec3A::new(c[0], c[1], c[2]))
            .collect(),
        f.chunks_exact(4).map(|c| c[3]).collect(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_damage() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("s.bin");
        let key = "ab".repeat(32);
        let x = vec![Vec3A::new(1.0, 2.0, 3.0), Vec3A::new(-1.0, 0.5, 0.0)];
        let v = vec![1e-5, 2e-5];
        write(&path, &key, &x, &v).unwrap();
        assert_eq!(read(&path, &key).unwrap(), (x, v));
        assert!(read(&path, &"cd".repeat(32)).is_err());
        let mut bytes = std::fs::read(&path).unwrap();
        bytes[90] ^= 1;
        std::fs::write(&path, &bytes).unwrap();
        assert!(read(&path, &key).is_err());
    }
}
