//! Meshes as binary little-endian PLY (ply-rs-bw; `vertex` x y z [nx ny nz] float32, then any extra named
//! float32 columns such as the surface's vx vy vz speed; `face` vertex_indices as a uchar-counted uint list)
//! and as Wavefront OBJ ([`crate::geometry::obj::write`], positions and normals only). Both written
//! atomically.

use super::atomic;
use super::ply::{extra, Extras};
use crate::geometry::{obj, Mesh};
use ply_rs_bw::ply::{
    Addable, ElementDef, Encoding, Header, PropertyAccess, PropertyDef, PropertyType, ScalarType,
};
use ply_rs_bw::writer::Writer;
use std::io;
use std::path::Path;

/// The position and normal properties, in file order.
const VERTEX_PROPERTIES: [&str; 6] = ["x", "y", "z", "nx", "ny", "nz"];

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

/// Writes `mesh` as binary PLY; normals are included when the mesh has them.
pub fn write_ply(path: &Path, mesh: &Mesh, comment: &str) -> io::Result<()> {
    write_ply_with(path, mesh, &[], comment)
}

/// Writes `mesh` as binary PLY with the float columns `extras` (each name with one value per vertex) after
/// the positions and normals.
pub fn write_ply_with(path: &Path, mesh: &Mesh, extras: &Extras, comment: &str) -> io::Result<()> {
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
        Writer::<VertexRecord>::new().write_payload_of_element(w, &vertices, &vertex, &header)?;
        Writer::<FaceRecord>::new().write_payload_of_element(w, &faces, &face, &header)?;
        Ok(())
    })
}

/// Writes `mesh` as OBJ (`v`, `vn` when present, `f` with 1-based indices) under a one-line `comment`.
pub fn write_obj(path: &Path, mesh: &Mesh, comment: &str) -> io::Result<()> {
    atomic::write_with(path, |w| obj::write(w, mesh, comment))
}

#[cfg(test)]
mod tests {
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
        assert!(write_ply_with(&short, &mesh, &[("speed", &a[..2])], "t").is_err());
        assert!(!short.exists());
    }
}
