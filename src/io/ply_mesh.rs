//! Reading a triangle mesh from any PLY file (ASCII or binary, through ply-rs-bw): `vertex` x y z (float or
//! double) with optional nx ny nz, and a `face` list `vertex_indices` or `vertex_index` of any integer type.
//! Polygons are fanned into triangles from their first corner. Used for meshes made by other tools (the
//! splashsurf CLI in `hysph bench reconstruct`); other properties are ignored.

use crate::geometry::Mesh;
use glam::Vec3A;
use ply_rs_bw::ply::Property;
use std::io;
use std::path::Path;

/// A scalar property as f32, if it is a number.
fn number(p: &Property) -> Option<f32> {
    Some(match *p {
        Property::Float(v) => v,
        Property::Double(v) => v as f32,
        Property::Char(v) => v as f32,
        Property::UChar(v) => v as f32,
        Property::Short(v) => v as f32,
        Property::UShort(v) => v as f32,
        Property::Int(v) => v as f32,
        Property::UInt(v) => v as f32,
        _ => return None,
    })
}

/// An integer list property as u32 indices, if it is one (negative indices are not).
fn indices(p: &Property) -> Option<Vec<u32>> {
    fn all<T: Copy>(v: &[T], f: impl Fn(T) -> Option<u32>) -> Option<Vec<u32>> {
        v.iter().map(|&x| f(x)).collect()
    }
    match p {
        Property::ListUChar(v) => all(v, |x| Some(x as u32)),
        Property::ListChar(v) => all(v, |x| u32::try_from(x).ok()),
        Property::ListUShort(v) => all(v, |x| Some(x as u32)),
        Property::ListShort(v) => all(v, |x| u32::try_from(x).ok()),
        Property::ListUInt(v) => Some(v.clone()),
        Property::ListInt(v) => all(v, |x| u32::try_from(x).ok()),
        _ => None,
    }
}

/// Reads the mesh of a PLY file; normals are kept when every vertex has nx ny nz.
pub fn read_ply_mesh(path: &Path) -> io::Result<Mesh> {
    let bad = |what: String| super::ply::invalid(path, what);
    let ply = super::ply::read_any(path)?;
    let empty = Vec::new();
    let vertex = ply.payload.get("vertex").unwrap_or(&empty);
    let mut vertices = Vec::with_capacity(vertex.len());
    let mut normals = Vec::with_capacity(vertex.len());
    for (i, e) in vertex.iter().enumerate() {
        let get = |name: &str| e.get(name).and_then(number);
        let x = ["x", "y", "z"].map(get);
        let [Some(x), Some(y), Some(z)] = x else {
            return Err(bad(format!("vertex {i} has no numeric x y z")));
        };
        vertices.push(Vec3A::new(x, y, z));
        if let [Some(a), Some(b), Some(c)] = ["nx", "ny", "nz"].map(get) {
            normals.push(Vec3A::new(a, b, c));
        }
    }
    let mut triangles = Vec::new();
    for (k, e) in ply.payload.get("face").unwrap_or(&empty).iter().enumerate() {
        let corners = e
            .get("vertex_indices")
            .or_else(|| e.get("vertex_index"))
            .and_then(indices)
            .ok_or_else(|| bad(format!("face {k} has no integer list vertex_indices")))?;
        if corners.iter().any(|&i| i as usize >= vertices.len()) {
            return Err(bad(format!("face {k} names a vertex past the last")));
        }
        for w in 1..corners.len().saturating_sub(1) {
            triangles.push([corners[0], corners[w], corners[w + 1]]);
        }
    }
    let mut mesh = Mesh::new(vertices, triangles);
    if normals.len() == mesh.vertices.len() {
        mesh.normals = normals;
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn our_binary_meshes_read_back_exactly() {
        let tmp = tempfile::tempdir().unwrap();
        let mut m = Mesh::new(
            vec![Vec3A::ZERO, Vec3A::X, Vec3A::Y, Vec3A::new(0.1, 0.2, 1.3)],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        );
        let path = tmp.path().join("a.ply");
        crate::io::mesh::write_ply(&path, &m, "test").unwrap();
        assert_eq!(read_ply_mesh(&path).unwrap(), m);
        m.compute_normals();
        crate::io::mesh::write_ply(&path, &m, "test").unwrap();
        assert_eq!(read_ply_mesh(&path).unwrap(), m);
    }

    #[test]
    fn ascii_quads_with_int_indices_are_fanned() {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("q.ply");
        let text =
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\n\
                    property double z\nproperty float speed\nelement face 1\n\
                    property list uchar int vertex_index\nend_header\n\
                    0 0 0 1\n1 0 0 1\n1 1 0 1\n0 1 0 1\n4 0 1 2 3\n";
        std::fs::write(&path, text).unwrap();
        let m = read_ply_mesh(&path).unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.vertices[2], Vec3A::new(1.0, 1.0, 0.0));
        assert!(m.normals.is_empty());
        std::fs::write(&path, text.replace("4 0 1 2 3", "3 0 1 9")).unwrap();
        assert!(read_ply_mesh(&path).is_err());
    }
}
