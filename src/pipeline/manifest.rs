//! Stage manifests (`<stage>/manifest.json`, `docs/architecture.md`): the stage's cache key and, per output
//! file, its name, size and BLAKE3 hash, so a cached file is verified before it is trusted. Written
//! atomically after the files it lists. Every file of a stage folder is listed: frame files, checkpoints,
//! body poses and the tables the stage appends to (`stats.csv`, `frames.csv`, `counts.csv`).

use crate::io::atomic;
use serde::{Deserialize, Serialize};
use std::io;
use std::path::{Path, PathBuf};

/// One output file as the manifest records it.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct FileEntry {
    /// Frame number (1 = t 0) the file belongs to.
    pub frame: usize,
    /// Path relative to the stage folder.
    pub file: String,
    pub bytes: u64,
    pub blake3: String,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Manifest {
    pub stage: String,
    /// BLAKE3 of the stage's parameters, its upstream key and the tool version (hex).
    pub key: String,
    pub tool_version: String,
    /// Frames the stage makes in all.
    pub frames_total: usize,
    /// Whether every frame is written.
    pub complete: bool,
    /// Frame files written so far, in frame order.
    pub frames: Vec<FileEntry>,
    /// Full-state checkpoints, in frame order.
    pub checkpoints: Vec<FileEntry>,
    /// The simulation's rigid-body poses (`bodies_NNNN.json`), one per frame, in frame order; only scenes
    /// with rigid bodies have them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<FileEntry>,
    /// The tables the stage appends a row to per step or frame (`stats.csv`, `frames.csv`, `counts.csv`),
    /// as they were when the manifest was saved: `bytes` and `blake3` cover the file's first `bytes`
    /// bytes. A run killed after writing a table and before saving the manifest leaves rows past them,
    /// which a resume drops ([`Manifest::table_text`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tables: Vec<FileEntry>,
    /// BLAKE3 of the manifest's own JSON with this field empty, so a changed byte anywhere in the
    /// manifest (its key, a hash, a size) is caught too: a manifest that does not match is not read.
    #[serde(default)]
    pub checksum: String,
}

pub const FILE: &str = "manifest.json";

/// Size and BLAKE3 (hex) of a file.
pub fn hash_file(path: &Path) -> io::Result<(u64, String)> {
    let bytes = std::fs::read(path)?;
    Ok((
        bytes.len() as u64,
        blake3::hash(&bytes).to_hex().to_string(),
    ))
}

/// A file that does not match its manifest entry.
#[derive(Clone, Debug, PartialEq)]
pub struct BadFile {
    pub path: PathBuf,
    pub problem: String,
}

impl FileEntry {
    /// An entry for `file` (relative to `dir`) as it is on disk now.
    pub fn of(dir: &Path, frame: usize, file: &str) -> io::Result<Self> {
        let (bytes, blake3) = hash_file(&dir.join(file))?;
        Ok(Self {
            frame,
            file: file.to_string(),
            bytes,
            blake3,
        })
    }

    /// None if the file on disk matches, else what is wrong.
    pub fn check(&self, dir: &Path) -> Option<BadFile> {
        let path = dir.join(&self.file);
        let problem = match hash_file(&path) {
            Err(e) => format!("cannot be read: {e}"),
            Ok((bytes, _)) if bytes != self.bytes => {
                format!("has {bytes} bytes, the manifest says {}", self.bytes)
            }
            Ok((_, hash)) if hash != self.blake3 => {
                "content hash differs from the manifest (corrupted)".to_string()
            }
            Ok(_) => return None,
        };
        Some(BadFile { path, problem })
    }

    /// None if the bytes `b` of a table hold what the entry recorded as their first `bytes` bytes (and,
    /// for a `complete` stage, nothing more), else what is wrong.
    fn table_problem(&self, b: &[u8], complete: bool) -> Option<String> {
        let len = b.len() as u64;
        if len < self.bytes {
            Some(format!(
                "has {len} bytes, the manifest says {} (truncated)",
                self.bytes
            ))
        } else if complete && len != self.bytes {
            Some(format!("has {len} bytes, the manifest says {}", self.bytes))
        } else if blake3::hash(&b[..self.bytes as usize]).to_hex().as_str() != self.blake3 {
            Some("content hash differs from the manifest (corrupted)".to_string())
        } else {
            None
        }
    }

    /// None if the table on disk holds what the manifest recorded (and, for a `complete` stage, nothing
    /// more), else what is wrong.
    pub fn check_table(&self, dir: &Path, complete: bool) -> Option<BadFile> {
        let path = dir.join(&self.file);
        let problem = match std::fs::read(&path) {
            Err(e) => Some(format!("cannot be read: {e}")),
            Ok(b) => self.table_problem(&b, complete),
        }?;
        Some(BadFile { path, problem })
    }
}

impl Manifest {
    /// A manifest of `stage` made with `key` for `frames_total` frames, with nothing written yet.
    pub fn new(stage: &str, key: &str, frames_total: usize) -> Manifest {
        Manifest {
            stage: stage.into(),
            key: key.to_string(),
            tool_version: env!("CARGO_PKG_VERSION").into(),
            frames_total,
            complete: false,
            frames: Vec::new(),
            checkpoints: Vec::new(),
            bodies: Vec::new(),
            tables: Vec::new(),
            checksum: String::new(),
        }
    }

    /// The entry of table `name`, if the manifest has one.
    pub fn table(&self, name: &str) -> Option<&FileEntry> {
        self.tables.iter().find(|e| e.file == name)
    }

    /// Records table `name` in `dir` as it is on disk now (replacing its earlier entry).
    pub fn record_table(&mut self, dir: &Path, name: &str) -> io::Result<()> {
        let entry = FileEntry::of(dir, 0, name)?;
        match self.tables.iter_mut().find(|e| e.file == name) {
            Some(e) => *e = entry,
            None => self.tables.push(entry),
        }
        Ok(())
    }

    /// The text of table `name` as this manifest recorded it: the file's first `bytes` bytes, if they
    /// hash right (in a complete stage the file must hold nothing more).
    pub fn table_text(&self, dir: &Path, name: &str) -> Option<String> {
        let e = self.table(name)?;
        let mut b = std::fs::read(dir.join(&e.file)).ok()?;
        if e.table_problem(&b, self.complete).is_some() {
            return None;
        }
        b.truncate(e.bytes as usize);
        String::from_utf8(b).ok()
    }

    /// How many files the manifest lists.
    pub fn file_count(&self) -> usize {
        self.frames.len() + self.checkpoints.len() + self.bodies.len() + self.tables.len()
    }

    /// The manifest in `dir`, if there is a readable one whose checksum matches.
    pub fn load(dir: &Path) -> Option<Manifest> {
        let text = std::fs::read_to_string(dir.join(FILE)).ok()?;
        let m: Manifest = serde_json::from_str(&text).ok()?;
        (m.sealed() == text).then_some(m)
    }

    /// The manifest's JSON with its checksum filled in.
    fn sealed(&self) -> String {
        let open = Manifest {
            checksum: String::new(),
            ..self.clone()
        };
        let text = serde_json::to_string_pretty(&open).expect("manifest serialises");
        let sealed = Manifest {
            checksum: blake3::hash(text.as_bytes()).to_hex().to_string(),
            ..open
        };
        serde_json::to_string_pretty(&sealed).expect("manifest serialises")
    }

    pub fn save(&self, dir: &Path) -> io::Result<()> {
        atomic::write_bytes(&dir.join(FILE), self.sealed().as_bytes())
    }

    /// Every listed file that does not match.
    pub fn verify(&self, dir: &Path) -> Vec<BadFile> {
        self.frames
            .iter()
            .chain(&self.checkpoints)
            .chain(&self.bodies)
            .filter_map(|e| e.check(dir))
            .chain((self.tables.iter()).filter_map(|e| e.check_table(dir, self.complete)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verify_names_changed_truncated_and_missing_files() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        for (i, name) in ["a.ply", "b.ply", "c.ply"].iter().enumerate() {
            std::fs::write(d.join(name), vec![i as u8; 100]).unwrap();
        }
        let frames = ["a.ply", "b.ply", "c.ply"]
            .iter()
            .enumerate()
            .map(|(i, n)| FileEntry::of(d, i + 1, n).unwrap())
            .collect();
        let m = Manifest {
            stage: "sim".into(),
            key: "k".into(),
            tool_version: "0".into(),
            frames_total: 3,
            complete: true,
            frames,
            checkpoints: vec![],
            bodies: vec![],
            tables: vec![],
            checksum: String::new(),
        };
        m.save(d).unwrap();
        let loaded = Manifest::load(d).unwrap();
        assert_eq!(loaded.checksum.len(), 64);
        assert_eq!(
            Manifest {
                checksum: String::new(),
                ..loaded
            },
            m
        );
        // Any changed byte of the manifest itself makes it unreadable: here one of its key.
        let text = std::fs::read_to_string(d.join(FILE)).unwrap();
        std::fs::write(
            d.join(FILE),
            text.replace("\"key\": \"k\"", "\"key\": \"j\""),
        )
        .unwrap();
        assert!(Manifest::load(d).is_none());
        m.save(d).unwrap();
        assert!(m.verify(d).is_empty());
        let mut b = std::fs::read(d.join("b.ply")).unwrap();
        b[50] ^= 1;
        std::fs::write(d.join("b.ply"), &b).unwrap();
        std::fs::write(d.join("c.ply"), [2u8; 10]).unwrap();
        let bad = m.verify(d);
        assert_eq!(bad.len(), 2);
        assert!(bad[0].path.ends_with("b.ply") && bad[0].problem.contains("corrupted"));
        assert!(bad[1].path.ends_with("c.ply") && bad[1].problem.contains("10 bytes"));
        std::fs::remove_file(d.join("a.ply")).unwrap();
        assert!(m.verify(d)[0].problem.contains("cannot be read"));
    }

    /// A table grown past its entry (a killed run's extra rows) still verifies in a partial stage and
    /// gives back the recorded text; a flipped byte in the recorded part, a cut or extra rows in a
    /// complete stage are named.
    #[test]
    fn tables_verify_their_recorded_prefix() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        std::fs::write(d.join("t.csv"), "k,v\n1,2\n").unwrap();
        let mut m = Manifest::new("sim", "k", 2);
        m.record_table(d, "t.csv").unwrap();
        std::fs::write(d.join("t.csv"), "k,v\n1,2\n2,3\n").unwrap();
        assert!(m.verify(d).is_empty());
        assert_eq!(m.table_text(d, "t.csv").unwrap(), "k,v\n1,2\n");
        m.complete = true;
        assert!(m.verify(d)[0].problem.contains("the manifest says 8"));
        m.complete = false;
        std::fs::write(d.join("t.csv"), "k,v\n1,3\n2,3\n").unwrap();
        assert!(m.verify(d)[0].problem.contains("corrupted"));
        assert!(m.table_text(d, "t.csv").is_none());
        std::fs::write(d.join("t.csv"), "k,v\n1").unwrap();
        assert!(m.verify(d)[0].problem.contains("truncated"));
        std::fs::remove_file(d.join("t.csv")).unwrap();
        assert!(m.verify(d)[0].problem.contains("cannot be read"));
    }
}
