//! Atomic file output: write to a temporary name in the same folder, then rename into place, so a reader
//! (or a crash) never sees a half-written file.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary name of `path` while it is written: `<name>.tmp-<pid>` in the same folder.
pub(crate) fn temp_name(path: &Path) -> PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".tmp-{}", std::process::id()));
    path.with_file_name(name)
}

/// Writes the file by calling `fill` on a buffered writer to a temporary file, then renames it to `path`.
pub fn write_with(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<File>) -> io::Result<()>,
) -> io::Result<()> {
    let tmp = temp_name(path);
    let result = (|| {
        let mut w = BufWriter::new(File::create(&tmp)?);
        fill(&mut w)?;
        w.flush()?;
        w.get_ref().sync_data()?;
        Ok(())
    })();
    match result {
        Ok(()) => fs::rename(&tmp, path),
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// The file a temporary name stands for: `Some("frame_0001.ply")` for `frame_0001.ply.tmp-4242`, `None`
/// for a name that is not a temporary.
pub fn temporary_of(name: &str) -> Option<&str> {
    let (target, pid) = name.rsplit_once(".tmp-")?;
    (!pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit())).then_some(target)
}

/// Removes from `dir` the temporaries a killed writer left (`<name>.tmp-<pid>`) of the files `of` accepts
/// by name; returns how many. A folder that does not exist has none.
pub fn remove_temporaries(dir: &Path, of: impl Fn(&str) -> bool) -> io::Result<usize> {
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    let mut removed = 0;
    for e in entries {
        let p = e?.path();
        let name = p.file_name().unwrap_or_default().to_string_lossy();
        if temporary_of(&name).is_some_and(&of) {
            fs::remove_file(&p)?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_with(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporaries_are_named_and_removed_by_their_target() {
        assert_eq!(
            temporary_of("frame_0001.ply.tmp-4242"),
            Some("frame_0001.ply")
        );
        assert_eq!(temporary_of("frame_0001.ply"), None);
        assert_eq!(temporary_of("a.tmp-"), None);
        assert_eq!(temporary_of("a.tmp-12x"), None);
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        for n in ["a.ply.tmp-1", "b.ply.tmp-22", "b.ply", "c.csv.tmp-3"] {
            fs::write(d.join(n), b"x").unwrap();
        }
        assert_eq!(remove_temporaries(d, |t| t.ends_with(".ply")).unwrap(), 2);
        let mut left: Vec<_> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(left, ["b.ply", "c.csv.tmp-3"]);
        assert_eq!(remove_temporaries(&d.join("none"), |_| true).unwrap(), 0);
    }
}
