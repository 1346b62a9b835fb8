//! Wavefront OBJ in and out. Reading goes through tobj (triangulating polygons); tobj's errors carry no
//! line number, so the reader counts the lines tobj has consumed and, for errors tobj only notices at the
//! end of an object (a face index past the vertices), finds the face line itself. Non-finite coordinates,
//! which tobj accepts, are rejected with their line.

use super::mesh::Mesh;
use glam::Vec3A;
use std::io::{self, BufRead, Write};
use std::path::{Path, PathBuf};

/// A mesh file that cannot be used, with the file and, where it points into the file, the line.
#[derive(Debug, thiserror::Error)]
pub enum ObjError {
    #[error("{}: cannot read the mesh file: {message}", file.display())]
    Read { file: PathBuf, message: String },
    #[error("{}:{line}: {message}", file.display())]
    Line {
        file: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{}: {message}", file.display())]
    File { file: PathBuf, message: String },
}

/// A mesh read from an OBJ file: every object and group of the file in one mesh, identical vertices
/// merged, degenerate triangles left out (and counted, for a warning).
#[derive(Clone, Debug)]
pub struct LoadedObj {
    pub mesh: Mesh,
    pub degenerate: usize,
    /// BLAKE3 of the file's bytes, for cache keys.
    pub digest: blake3::Hash,
}

/// A `BufRead` that counts the line ends handed out, so an error from the parser has a line.
struct Counting<'a> {
    inner: &'a [u8],
    lines: usize,
}

impl io::Read for Counting<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.len().min(buf.len());
        buf[..n].copy_from_slice(&self.inner[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Counting<'_> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        Ok(self.inner)
    }
    fn consume(&mut self, n: usize) {
        self.lines += self.inner[..n].iter().filter(|&&b| b == b'\n').count();
        self.inner = &self.inner[n..];
    }
}

/// What a tobj error means, in words.
fn describe(e: &tobj::LoadError) -> String {
    use tobj::LoadError::*;
    match e {
        PositionParseError => "a vertex (`v`) needs three numbers x y z".into(),
        NormalParseError => "a normal (`vn`) needs three numbers".into(),
        TexcoordParseError => "a texture coordinate (`vt`) needs two numbers".into(),
        FaceParseError => {
            "a face (`f`) needs vertex indices like `f 1 2 3` or `f 1/1/1 2/2/2 3/3/3`".into()
        }
        ScalingByZeroError => "a vertex has the weight w = 0".into(),
        ColorParseError => "a vertex has a colour with other than three components".into(),
        ReadError => "the line is not UTF-8 text".into(),
        InvalidPolygon => "a face has fewer than three vertices".into(),
        other => other.to_string(),
    }
}

/// The 1-based line of the first face that refers to a vertex the file does not have (0 if none).
fn face_out_of_bounds(text: &str) -> Option<(usize, String)> {
    let count = text
        .lines()
        .filter(|l| l.split_whitespace().next() == Some("v"))
        .count() as i64;
    let mut seen = 0i64;
    for (n, l) in text.lines().enumerate() {
        let mut words = l.split_whitespace();
        match words.next() {
            Some("v") => seen += 1,
            Some("f") => {
                for w in words {
                    let Ok(i) = w.split('/').next().unwrap_or("").parse::<i64>() else {
                        continue;
                    };
                    let resolved = if i < 0 { seen + i + 1 } else { i };
                    if resolved < 1 || resolved > count {
                        return Some((
                            n + 1,
                            format!(
                                "the face refers to vertex {i}, but the file has {count} vertices (`v` lines)"
                            ),
                        ));
                    }
                }
            }
            _ => {}
        }
    }
    None
}

/// The line of the first vertex with a coordinate that is not a finite number.
fn non_finite_vertex(text: &str) -> Option<(usize, String)> {
    text.lines().enumerate().find_map(|(n, l)| {
        let mut words = l.split_whitespace();
        (words.next() == Some("v")).then_some(())?;
        let bad = words
            .take(3)
            .any(|w| w.parse::<f32>().is_ok_and(|x| !x.is_finite()));
        bad.then(|| {
            (
                n + 1,
                format!(
                    "vertex `{}` has a coordinate that is not a finite number",
                    l.trim()
                ),
            )
        })
    })
}

/// Reads an OBJ file into one mesh.
pub fn load(path: &Path) -> Result<LoadedObj, ObjError> {
    let bytes = std::fs::read(path).map_err(|e| ObjError::Read {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    parse(&bytes, path)
}

/// [`load`] from the file's bytes (`path` names it in errors).
pub fn parse(bytes: &[u8], path: &Path) -> Result<LoadedObj, ObjError> {
    let at = |line: usize, message: String| ObjError::Line {
        file: path.to_path_buf(),
        line,
        message,
    };
    let text = String::from_utf8_lossy(bytes);
    let options = tobj::LoadOptions {
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let mut reader = Counting {
        inner: bytes,
        lines: 0,
    };
    let models = match tobj::load_obj_buf(&mut reader, &options, |_| {
        // Materials do not matter for geometry.
        Ok((Vec::new(), Default::default()))
    }) {
        Ok((models, _)) => models,
        Err(tobj::LoadError::FaceVertexOutOfBounds) => {
            let (line, message) = face_out_of_bounds(&text)
                .unwrap_or((reader.lines, "a face refers to a missing vertex".into()));
            return Err(at(line, message));
        }
        Err(e) => {
            // The failing line was consumed with its line end, unless it is the file's last line and
            // has none.
            let unterminated = reader.inner.is_empty() && !bytes.ends_with(b"\n");
            let line = (reader.lines + unterminated as usize).max(1);
            return Err(at(line, describe(&e)));
        }
    };
    if let Some((line, message)) = non_finite_vertex(&text) {
        return Err(at(line, message));
    }
    let mut mesh = Mesh::default();
    for m in &models {
        let base = mesh.vertices.len() as u32;
        mesh.vertices.extend(
            m.mesh
                .positions
                .chunks_exact(3)
                .map(|p| Vec3A::new(p[0], p[1], p[2])),
        );
        mesh.triangles.extend(
            m.mesh
                .indices
                .chunks_exact(3)
                .map(|t| [base + t[0], base + t[1], base + t[2]]),
        );
    }
    if mesh.triangles.is_empty() {
        return Err(ObjError::File {
            file: path.to_path_buf(),
            message: "the mesh has no faces (`f` lines); a boundary or fluid mesh needs triangles"
                .into(),
        });
    }
    let (mesh, degenerate) = mesh.welded().without_degenerate();
    if mesh.triangles.is_empty() {
        return Err(ObjError::File {
            file: path.to_path_buf(),
            message: format!("all {degenerate} triangles of the mesh are degenerate (zero area)"),
        });
    }
    Ok(LoadedObj {
        mesh,
        degenerate,
        digest: blake3::hash(bytes),
    })
}

/// Writes `mesh` as OBJ text headed by `comment` lines: `v` lines, `vn` lines when the mesh has normals,
/// and `f` lines with 1-based indices (`f a//a b//b c//c` with normals).
pub fn write(w: &mut impl Write, mesh: &Mesh, comment: &str) -> io::Result<()> {
    for line in comment.lines() {
        writeln!(w, "# {line}")?;
    }
    for v in &mesh.vertices {
        writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
    }
    let with_normals = mesh.has_normals();
    if with_normals {
        for n in &mesh.normals {
            writeln!(w, "vn {} {} {}", n.x, n.y, n.z)?;
        }
    }
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| i + 1);
        if with_normals {
            writeln!(w, "f {a}//{a} {b}//{b} {c}//{c}")?;
        } else {
            writeln!(w, "f {a} {b} {c}")?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse(text.as_bytes(), Path::new("m.obj"))
            .unwrap_err()
            .to_string()
    }

    const TETRA: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

    #[test]
    fn a_tetrahedron_reads_closed() {
        let m = parse(TETRA.as_bytes(), Path::new("t.obj")).unwrap();
        assert_eq!((m.mesh.vertices.len(), m.mesh.triangles.len()), (4, 4));
        assert_eq!(super::super::check_closed(&m.mesh), Ok(()));
        assert_eq!(m.degenerate, 0);
    }

    #[test]
    fn errors_name_the_line() {
        assert_eq!(
            err("v 0 0 0\nv 1 x 0\nf 1 2 3\n"),
            "m.obj:2: a vertex (`v`) needs three numbers x y z"
        );
        assert_eq!(
            err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 7\n"),
            "m.obj:5: the face refers to vertex 7, but the file has 3 vertices (`v` lines)"
        );
        assert_eq!(
            err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 three"),
            "m.obj:4: a face (`f`) needs vertex indices like `f 1 2 3` or `f 1/1/1 2/2/2 3/3/3`"
        );
        assert_eq!(
            err("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"),
            "m.obj:2: vertex `v nan 0 0` has a coordinate that is not a finite number"
        );
        assert!(err("# nothing\nv 0 0 0\n").contains("m.obj: the mesh has no faces"));
        assert!(err("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n").contains("all 1 triangles"));
    }

    #[test]
    fn degenerate_triangles_are_counted() {
        let text = format!("{TETRA}f 1 1 2\nf 1 2 2\n");
        let m = parse(text.as_bytes(), Path::new("t.obj")).unwrap();
        assert_eq!((m.mesh.triangles.len(), m.degenerate), (4, 2));
    }

    #[test]
    fn write_then_read_is_the_same_mesh() {
        let m = parse(TETRA.as_bytes(), Path::new("t.obj")).unwrap().mesh;
        let mut out = Vec::new();
        write(&mut out, &m, "a tetrahedron").unwrap();
        let back = parse(&out, Path::new("t.obj")).unwrap().mesh;
        assert_eq!(back, m);
    }
}
