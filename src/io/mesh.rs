//! Meshes as binary little-endian PLY (ply-rs-bw; `vertex` x y z [nx ny nz] float32, then any extra named
//! float32 columns such as the surface's vx vy vz speed; `face` vertex_indices as a uchar-counted uint list)
//! and as Wavefront OBJ ([`crate::geometry::obj::write`], positions and normals only). Both written
//! atomically.

use super::atomic;
use super::ply::Extras;
use crate::geometry::{obj, Mesh};
use std::io;
use std::path::Path;

/// The position and normal properties, in file order.
const VERTEX_PROPERTIES: [&str; 6] = ["x", "y", "z", "nx", "ny", "nz"];

/// Writes `mesh` as binary PLY; normals are included when the mesh has them.
pub fn write_ply(path: &Path, mesh: &Mesh, comment: &str) -> io::Result<()> {
    write_ply_with(path, mesh, &[], comment)
}

/// Writes `mesh` as binary PLY with the float columns `extras` (each name with one value per vertex) after
/// the positions and normals. The bytes are made here, record by record (what ply-rs-bw's writer makes,
/// tested against it, at a fraction of its time: it looks every property up by name).
pub fn write_ply_with(path: &Path, mesh: &Mesh, extras: &Extras, comment: &str) -> io::Result<()> {
    let n = mesh.vertices.len();
    if let Some((name, _)) = extras.iter().find(|(_, values)| values.len() != n) {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("vertex property {name}: not one value per vertex ({n})"),
        ));
    }
    let with_normals = mesh.has_normals();
    let mut header =
        format!("ply\nformat binary_little_endian 1.0\ncomment {comment}\nelement vertex {n}\n");
    let names = VERTEX_PROPERTIES[..if with_normals { 6 } else { 3 }]
        .iter()
        .chain(extras.iter().map(|(name, _)| name));
    for p in names {
        header.push_str(&format!("property float {p}\n"));
    }
    header.push_str(&format!(
        "element face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.triangles.len()
    ));
    let floats = if with_normals { 6 } else { 3 } + extras.len();
    let mut bytes = Vec::with_capacity(header.len() + n * floats * 4 + mesh.triangles.len() * 13);
    bytes.extend_from_slice(header.as_bytes());
    for i in 0..n {
        let x = mesh.vertices[i];
        for v in [x.x, x.y, x.z] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        if with_normals {
            let nm = mesh.normals[i];
            for v in [nm.x, nm.y, nm.z] {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        for (_, values) in extras {
            bytes.extend_from_slice(&values[i].to_le_bytes());
        }
    }
    for t in &mesh.triangles {
        bytes.push(3);
        for v in t {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    atomic::write_bytes(path, &bytes)
}

/// Writes `mesh` as OBJ (`v`, `vn` when present, `f` with 1-based indices) under a one-line `comment`.
pub fn write_obj(path: &Path, mesh: &Mesh, comment: &str) -> io::Result<()> {
    atomic::write_with(path, |w| obj::write(w, mesh, comment))
}

/// ply-rs-bw's writer of the same format, the reference [`write_ply_with`]'s bytes are tested against.
#[cfg(test)]
mod reference {
    use super::super::ply::{extra, Extras};
    use super::{atomic, Mesh, VERTEX_PROPERTIES};
    use ply_rs_bw::ply::{
        Addable, ElementDef, Encoding, Header, PropertyAccess, PropertyDef, PropertyType,
        ScalarType,
    };
    use ply_rs_bw::writer::Writer;
    use std::io;
    use std::path::Path;

    /// One vertex's record: position and normal, and its index into the extra columns.
    #[derive(Clone, Copy)]
    struct VertexRecord<'a> {
        base: [f32; 6],
        index: usize,
        extras: &'a Extras<'a>,
    }

    impl PropertyAccess for VertexRecord<'_> {
        fn new() -> Self {
            Self {
                base: [0.0; 6],
                index: 0,
                extras: &[],
            }
        }

        fn get_float(&self, name: &str) -> Option<f32> {
            match VERTEX_PROPERTIES.iter().position(|p| *p == name) {
                Some(i) => Some(self.base[i]),
                None => extra(self.extras, name, self.index),
            }
        }
    }

    #[derive(Clone, Default)]
    struct FaceRecord([u32; 3]);

    impl PropertyAccess for FaceRecord {
        fn new() -> Self {
            Self::default()
        }

        fn get_list_uint(&self, name: &str) -> Option<&[u32]> {
            (name == "vertex_indices").then_some(&self.0[..])
        }
    }

    /// [`write_ply_with`] through ply-rs-bw's writer: the reference the hand-made bytes are tested against.
    pub(super) fn write_ply_reference(
        path: &Path,
        mesh: &Mesh,
        extras: &Extras,
        comment: &str,
    ) -> io::Result<()> {
        let n = mesh.vertices.len();
        if let Some((name, _)) = extras.iter().find(|(_, values)| values.len() != n) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("vertex property {name}: not one value per vertex ({n})"),
            ));
        }
        let with_normals = mesh.has_normals();
        let mut header = Header::new();
        header.encoding = Encoding::BinaryLittleEndian;
        header.comments.push(comment.to_string());
        let mut vertex = ElementDef::new("vertex".to_string());
        let names = VERTEX_PROPERTIES[..if with_normals { 6 } else { 3 }]
            .iter()
            .chain(extras.iter().map(|(name, _)| name));
        for p in names {
            vertex.properties.add(PropertyDef::new(
                p.to_string(),
                PropertyType::Scalar(ScalarType::Float),
            ));
        }
        vertex.count = mesh.vertices.len();
        let mut face = ElementDef::new("face".to_string());
        face.properties.add(PropertyDef::new(
            "vertex_indices".to_string(),
            PropertyType::List(ScalarType::UChar, ScalarType::UInt),
        ));
        face.count = mesh.triangles.len();
        header.elements.add(vertex.clone());
        header.elements.add(face.clone());
        let vertices: Vec<VertexRecord> = (0..mesh.vertices.len())
            .map(|i| {
                let (x, n) = (
                    mesh.vertices[i],
                    mesh.normals.get(i).copied().unwrap_or_default(),
                );
                VertexRecord {
                    base: [x.x, x.y, x.z, n.x, n.y, n.z],
                    index: i,
                    extras,
                }
            })
            .collect();
        let faces: Vec<FaceRecord> = mesh.triangles.iter().map(|t| FaceRecord(*t)).collect();
        atomic::write_with(path, |w| {
            Writer::<VertexRecord>::new().write_header(w, &header)?;
            Writer::<VertexRecord>::new()
                .write_payload_of_element(w, &vertices, &vertex, &header)?;
            Writer::<FaceRecord>::new().write_payload_of_element(w, &faces, &face, &header)?;
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::reference::write_ply_reference;
    use super::*;
    use glam::Vec3A;

    /// Extra columns follow x y z in the header, in order, one float per vertex each; a column of the wrong
    /// length is refused before anything is written.
    #[test]
    fn extra_columns_follow_the_positions() {
        let dir = tempfile::tempdir().unwrap();
        let mesh = Mesh::new(vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y], vec![[0, 1, 2]]);
        let path = dir.path().join("m.ply");
        let (a, b) = ([1.0f32, 2.0, 3.0], [0.5f32, -0.5, 4.0]);
        write_ply_with(&path, &mesh, &[("speed", &a), ("vx", &b)], "t").unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let end = bytes
            .windows(11)
            .position(|w| w == b"end_header\n")
            .unwrap()
            + 11;
        let header = String::from_utf8_lossy(&bytes[..end]);
        assert!(
            header.contains("property float z\nproperty float speed\nproperty float vx\n"),
            "{header}"
        );
        // Vertex 1's record: x y z speed vx.
        let record: Vec<f32> = bytes[end + 20..end + 40]
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(record, [1.0, 0.0, 0.0, 2.0, -0.5]);
        // Three records of five floats, then the face: count 3 and its indices.
        assert_eq!(bytes.len(), end + 3 * 20 + 1 + 12);
        assert_eq!(bytes[end + 60], 3);
        let short = dir.path().join("short.ply");
        // The hand-made bytes are ply-rs-bw's, with normals and without, with extras and without.
        let mut normals = mesh.clone();
        normals.normals = vec![Vec3A::Y, Vec3A::X, Vec3A::new(0.6, 0.0, 0.8)];
        for (m, extras) in [
            (&mesh, &[][..]),
            (&normals, &[("speed", &a[..])][..]),
            (&normals, &[("speed", &a[..]), ("vx", &b[..])][..]),
        ] {
            let (ours, theirs) = (dir.path().join("ours.ply"), dir.path().join("theirs.ply"));
            write_ply_with(&ours, m, extras, "a comment").unwrap();
            write_ply_reference(&theirs, m, extras, "a comment").unwrap();
            assert_eq!(
                std::fs::read(&ours).unwrap(),
                std::fs::read(&theirs).unwrap()
            );
        }
        assert!(write_ply_with(&short, &mesh, &[("speed", &a[..2])], "t").is_err());
        assert!(!short.exists());
    }
}
