//! Meshes as binary little-endian PLY (ply-rs-bw; `vertex` x y z [nx ny nz] float32, `face`
//! vertex_indices as a uchar-counted uint list) and as Wavefront OBJ ([`crate::geometry::obj::write`]).
//! Both written atomically.

use super::atomic;
use crate::geometry::{obj, Mesh};
use ply_rs_bw::ply::{
    Addable, ElementDef, Encoding, Header, PropertyAccess, PropertyDef, PropertyType, ScalarType,
};
use ply_rs_bw::writer::Writer;
use std::io;
use std::path::Path;

#[derive(Clone, Copy, Default)]
struct VertexRecord([f32; 6]);

impl PropertyAccess for VertexRecord {
    fn new() -> Self {
        Self::default()
    }

    fn get_float(&self, name: &str) -> Option<f32> {
        ["x", "y", "z", "nx", "ny", "nz"]
            .iter()
            .position(|p| *p == name)
            .map(|i| self.0[i])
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
    let with_normals = mesh.has_normals();
    let mut header = Header::new();
    header.encoding = Encoding::BinaryLittleEndian;
    header.comments.push(comment.to_string());
    let mut vertex = ElementDef::new("vertex".to_string());
    let names: &[&str] = if with_normals {
        &["x", "y", "z", "nx", "ny", "nz"]
    } else {
        &["x", "y", "z"]
    };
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
            VertexRecord([x.x, x.y, x.z, n.x, n.y, n.z])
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
