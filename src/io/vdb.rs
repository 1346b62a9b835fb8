//! VDB volumes through the system OpenVDB library (`openvdb-sys`): float level sets and fog volumes, Vec3
//! grids, level sets rasterised from particles, written as one `.vdb` file.
//!
//! ```no_run
//! # use hysph::io::vdb::{Compression, VdbFile};
//! # fn demo(x: &[glam::Vec3A]) -> Result<(), hysph::io::vdb::VdbError> {
//! let mut vdb = VdbFile::new(0.01);
//! vdb.level_set_from_particles("surface", x, 0.02, 3.0)?
//!     .fog("density", &[([0, 0, 0], 1000.0)])?
//!     .vec3("velocity", &[([0, 0, 0], [0.0, -1.0, 0.0])])?;
//! vdb.write("fluid_0001.vdb".as_ref(), Compression::Blosc)?;
//! # Ok(()) }
//! ```
//!
//! All grids of a file share one transform: a uniform voxel size and the world position of voxel (0, 0, 0)
//! ([`VdbFile::with_origin`]), so voxel `ijk` is centred at `origin + ijk * voxel_size`.
//!
//! # Determinism
//! OpenVDB writes a random UUID (boost `random_generator`) into every file header, so two writes of the same
//! grids differ in those 36 bytes and nowhere else (checked with `cmp -l`; the grid metadata OpenVDB adds —
//! bounding box, voxel count, memory size, compression — depends only on the grids). [`VdbFile::write`]
//! replaces the UUID with one derived from the content: the BLAKE3 hash of the file without the UUID field,
//! its first 16 bytes formatted as an RFC 9562 version-8 UUID. Same grids ⇒ same bytes, and files with
//! different content still get different UUIDs (readers such as Houdini use it to tell files apart). The
//! particle rasteriser runs on TBB with at most `rayon::current_num_threads()` threads; its result does not
//! depend on the thread count (its per-thread grids are merged by a CSG union, a minimum), which the `vdb`
//! test checks at 1 and 2 threads.

use super::atomic;
use glam::Vec3A;
use openvdb_sys as sys;
use std::ffi::{CStr, CString};
use std::fs::{self, OpenOptions};
use std::io::{self, Read, Seek, SeekFrom, Write};
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::ptr::NonNull;

/// Compression of the grid data in a file (the active-voxel mask is always compressed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Compression {
    None,
    Zip,
    /// OpenVDB's default, fast to read; Blender and Houdini read it.
    #[default]
    Blosc,
}

/// What can go wrong when making or writing a VDB file.
#[derive(Debug, thiserror::Error)]
pub enum VdbError {
    #[error("VDB grid `{grid}`: {reason}")]
    Invalid { grid: String, reason: String },
    #[error("OpenVDB failed to {action}: {message}")]
    OpenVdb { action: String, message: String },
    #[error("{0}")]
    Library(String),
    #[error("VDB file {path}: {source}")]
    Io { path: PathBuf, source: io::Error },
    #[error("VDB file {path}: unexpected header ({reason})")]
    Header { path: PathBuf, reason: String },
}

/// One grid owned on the C++ side.
struct Grid {
    name: String,
    ptr: NonNull<sys::hvdb_grid>,
}

impl Drop for Grid {
    fn drop(&mut self) {
        // SAFETY: `ptr` came from an `hvdb_*_grid` constructor and is freed only here.
        unsafe { loaded().hvdb_grid_free(self.ptr.as_ptr()) }
    }
}

// SAFETY: a grid is owned by exactly one `Grid`; the shim keeps no reference to it.
unsafe impl Send for Grid {}

/// A set of grids with one transform, to be written as one `.vdb` file.
pub struct VdbFile {
    transform: sys::hvdb_transform,
    grids: Vec<Grid>,
}

impl std::fmt::Debug for VdbFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VdbFile")
            .field("voxel_size", &self.transform.voxel_size)
            .field("origin", &self.transform.origin)
            .field("grids", &self.grid_names().collect::<Vec<_>>())
            .finish()
    }
}

impl VdbFile {
    /// An empty file whose grids have voxels of `voxel_size` (world units), voxel (0, 0, 0) at the origin.
    pub fn new(voxel_size: f64) -> Self {
        Self {
            transform: sys::hvdb_transform {
                voxel_size,
                origin: [0.0; 3],
            },
            grids: Vec::new(),
        }
    }

    /// Moves voxel (0, 0, 0) of every grid to `origin` (world units).
    pub fn with_origin(mut self, origin: [f64; 3]) -> Self {
        self.transform.origin = origin;
        self
    }

    /// The voxel size in world units.
    pub fn voxel_size(&self) -> f64 {
        self.transform.voxel_size
    }

    /// The names of the grids added so far, in file order.
    pub fn grid_names(&self) -> impl Iterator<Item = &str> {
        self.grids.iter().map(|g| g.name.as_str())
    }

    /// The number of active voxels of the grid `name`, if there is one.
    pub fn active_voxels(&self, name: &str) -> Option<u64> {
        let grid = self.grids.iter().find(|g| g.name == name)?;
        // SAFETY: the pointer is a live grid owned by `self`.
        Some(unsafe { loaded().hvdb_grid_active_voxels(grid.ptr.as_ptr()) })
    }

    /// Adds a narrow-band level set (background `half_width` voxels, in world units) from its band voxels
    /// (signed distances in world units, negative inside); the inside is filled by a signed flood fill.
    pub fn level_set(
        &mut self,
        name: &str,
        half_width: f32,
        voxels: &[([i32; 3], f32)],
    ) -> Result<&mut Self, VdbError> {
        check_positive(name, "half width", half_width.into())?;
        self.float_grid(name, sys::HVDB_LEVEL_SET, half_width, voxels)
    }

    /// Adds a fog volume (background 0) with the given active voxels.
    pub fn fog(&mut self, name: &str, voxels: &[([i32; 3], f32)]) -> Result<&mut Self, VdbError> {
        self.float_grid(name, sys::HVDB_FOG_VOLUME, 0.0, voxels)
    }

    /// Adds a Vec3 float grid (class unknown, background 0) with the given active voxels.
    pub fn vec3(
        &mut self,
        name: &str,
        voxels: &[([i32; 3], [f32; 3])],
    ) -> Result<&mut Self, VdbError> {
        let cname = self.check_name(name)?;
        if let Some((ijk, _)) = voxels
            .iter()
            .find(|(_, v)| !v.iter().all(|c| c.is_finite()))
        {
            return Err(invalid(name, format!("value at {ijk:?} is not finite")));
        }
        let ijk: Vec<i32> = voxels.iter().flat_map(|(c, _)| *c).collect();
        let values: Vec<f32> = voxels.iter().flat_map(|(_, v)| *v).collect();
        // SAFETY: both arrays hold 3 * voxels.len() elements; the strings outlive the call.
        let ptr = unsafe {
            shim()?.hvdb_vec3_grid(
                cname.as_ptr(),
                &self.transform,
                ijk.as_ptr(),
                values.as_ptr(),
                voxels.len(),
            )
        };
        self.push(name, ptr)
    }

    /// Adds a narrow-band level set (`half_width` in voxels) of the union of spheres of `radius` (world
    /// units, at least 1.5 voxels) around `positions`, by OpenVDB's `tools::ParticlesToLevelSet`.
    pub fn level_set_from_particles(
        &mut self,
        name: &str,
        positions: &[Vec3A],
        radius: f64,
        half_width: f32,
    ) -> Result<&mut Self, VdbError> {
        let cname = self.check_name(name)?;
        check_positive(name, "half width", half_width.into())?;
        check_positive(name, "radius", radius)?;
        if let Some(p) = positions.iter().find(|p| !p.is_finite()) {
            return Err(invalid(
                name,
                format!("particle position {p} is not finite"),
            ));
        }
        let xyz: Vec<f32> = positions.iter().flat_map(|p| p.to_array()).collect();
        let threads = i32::try_from(rayon::current_num_threads()).unwrap_or(i32::MAX);
        // SAFETY: `xyz` holds 3 * positions.len() floats; the strings outlive the call.
        let ptr = unsafe {
            shim()?.hvdb_level_set_from_particles(
                cname.as_ptr(),
                &self.transform,
                xyz.as_ptr(),
                positions.len(),
                radius,
                half_width,
                threads,
            )
        };
        self.push(name, ptr)
    }

    /// Writes all grids to `path`: to `<name>.tmp-<pid>` in the same folder, with a content-derived UUID
    /// (see the module doc), then renamed into place.
    pub fn write(&self, path: &Path, compression: Compression) -> Result<(), VdbError> {
        let tmp = atomic::temp_name(path);
        let result = self.write_unnamed(&tmp, compression);
        match result {
            Ok(()) => fs::rename(&tmp, path).map_err(|source| VdbError::Io {
                path: path.to_path_buf(),
                source,
            }),
            Err(e) => {
                let _ = fs::remove_file(&tmp);
                Err(match e {
                    VdbError::Io { source, .. } => VdbError::Io {
                        path: path.to_path_buf(),
                        source,
                    },
                    other => other,
                })
            }
        }
    }

    fn write_unnamed(&self, tmp: &Path, compression: Compression) -> Result<(), VdbError> {
        let cpath = CString::new(tmp.as_os_str().as_bytes()).map_err(|_| VdbError::Io {
            path: tmp.to_path_buf(),
            source: io::Error::new(io::ErrorKind::InvalidInput, "path contains a NUL byte"),
        })?;
        let grids: Vec<*const sys::hvdb_grid> = self
            .grids
            .iter()
            .map(|g| g.ptr.as_ptr().cast_const())
            .collect();
        let c = match compression {
            Compression::None => sys::HVDB_COMPRESS_NONE,
            Compression::Zip => sys::HVDB_COMPRESS_ZIP,
            Compression::Blosc => sys::HVDB_COMPRESS_BLOSC,
        };
        // SAFETY: `grids` holds live grids owned by `self`; the path string outlives the call.
        let rc =
            unsafe { shim()?.hvdb_write(cpath.as_ptr(), grids.as_ptr(), grids.len(), c as i32) };
        if rc != 0 {
            return Err(openvdb_error(format!("write {}", tmp.display())));
        }
        set_content_uuid(tmp)
    }

    fn float_grid(
        &mut self,
        name: &str,
        class: u32,
        half_width: f32,
        voxels: &[([i32; 3], f32)],
    ) -> Result<&mut Self, VdbError> {
        let cname = self.check_name(name)?;
        if let Some((ijk, v)) = voxels.iter().find(|(_, v)| !v.is_finite()) {
            return Err(invalid(name, format!("value {v} at {ijk:?} is not finite")));
        }
        let ijk: Vec<i32> = voxels.iter().flat_map(|(c, _)| *c).collect();
        let values: Vec<f32> = voxels.iter().map(|(_, v)| *v).collect();
        // SAFETY: `ijk` holds 3 * voxels.len() and `values` voxels.len() elements; the strings outlive the call.
        let ptr = unsafe {
            shim()?.hvdb_float_grid(
                cname.as_ptr(),
                class as i32,
                &self.transform,
                half_width,
                ijk.as_ptr(),
                values.as_ptr(),
                voxels.len(),
            )
        };
        self.push(name, ptr)
    }

    fn check_name(&self, name: &str) -> Result<CString, VdbError> {
        if name.is_empty() {
            return Err(invalid(name, "the name is empty".into()));
        }
        if self.grids.iter().any(|g| g.name == name) {
            return Err(invalid(
                name,
                "a grid of that name is already in the file".into(),
            ));
        }
        CString::new(name).map_err(|_| invalid(name, "the name contains a NUL byte".into()))
    }

    fn push(&mut self, name: &str, ptr: *mut sys::hvdb_grid) -> Result<&mut Self, VdbError> {
        let ptr = NonNull::new(ptr).ok_or_else(|| openvdb_error(format!("make grid `{name}`")))?;
        self.grids.push(Grid {
            name: name.to_string(),
            ptr,
        });
        Ok(self)
    }
}

fn invalid(grid: &str, reason: String) -> VdbError {
    VdbError::Invalid {
        grid: grid.to_string(),
        reason,
    }
}

fn check_positive(grid: &str, what: &str, value: f64) -> Result<(), VdbError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            grid,
            format!("{what} {value} is not a positive number"),
        ))
    }
}

/// The OpenVDB shim, loaded on first use (see `openvdb_sys::library`).
fn shim() -> Result<&'static sys::Shim, VdbError> {
    sys::library().map_err(|message| VdbError::Library(message.to_string()))
}

/// The shim, for calls on objects it made (so it is loaded).
fn loaded() -> &'static sys::Shim {
    sys::library().expect("the OpenVDB shim made this object, so it is loaded")
}

/// The shim's error message for the last failed call on this thread.
fn openvdb_error(action: String) -> VdbError {
    // SAFETY: the shim returns a NUL-terminated string that lives until its next call on this thread.
    let message = unsafe { CStr::from_ptr(loaded().hvdb_last_error()) }
        .to_string_lossy()
        .into_owned();
    VdbError::OpenVdb { action, message }
}

/// The version of the OpenVDB library linked in, e.g. "10.0.1".
pub fn library_version() -> Result<String, VdbError> {
    // SAFETY: a static NUL-terminated string.
    Ok(unsafe { CStr::from_ptr(shim()?.hvdb_library_version()) }
        .to_string_lossy()
        .into_owned())
}

/// Byte range of the UUID in an OpenVDB file header: magic (8 bytes), file version (4), library major and
/// minor version (4 + 4), "has grid offsets" (1), then the UUID as 36 ASCII characters.
const UUID_RANGE: std::ops::Range<usize> = 21..57;
const MAGIC: [u8; 8] = [0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0];

/// Replaces the random UUID in the header of the file at `path` by one derived from the rest of the file.
fn set_content_uuid(path: &Path) -> Result<(), VdbError> {
    let io_err = |source| VdbError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .open(path)
        .map_err(io_err)?;
    let mut bytes = Vec::new();
    file.read_to_end(&mut bytes).map_err(io_err)?;
    let uuid = content_uuid(&bytes).map_err(|reason| VdbError::Header {
        path: path.to_path_buf(),
        reason,
    })?;
    file.seek(SeekFrom::Start(UUID_RANGE.start as u64))
        .map_err(io_err)?;
    file.write_all(uuid.as_bytes()).map_err(io_err)?;
    file.sync_data().map_err(io_err)
}

/// The UUID text for a VDB file's bytes: BLAKE3 of everything but the UUID field, as a version-8 UUID.
fn content_uuid(bytes: &[u8]) -> Result<String, String> {
    if bytes.len() < UUID_RANGE.end || bytes[..8] != MAGIC {
        return Err("not an OpenVDB file".into());
    }
    let old = &bytes[UUID_RANGE];
    let dashes = [8, 13, 18, 23];
    let looks_like_uuid = old.iter().enumerate().all(|(i, &b)| {
        if dashes.contains(&i) {
            b == b'-'
        } else {
            b.is_ascii_hexdigit()
        }
    });
    if !looks_like_uuid {
        return Err(format!(
            "no UUID at bytes {}..{}",
            UUID_RANGE.start, UUID_RANGE.end
        ));
    }
    let mut hasher = blake3::Hasher::new();
    hasher.update(&bytes[..UUID_RANGE.start]);
    hasher.update(&bytes[UUID_RANGE.end..]);
    let mut h: [u8; 16] = hasher.finalize().as_bytes()[..16].try_into().unwrap();
    h[6] = (h[6] & 0x0f) | 0x80; // version 8
    h[8] = (h[8] & 0x3f) | 0x80; // RFC 9562 variant
    let hex: String = h.iter().map(|b| format!("{b:02x}")).collect();
    Ok(format!(
        "{}-{}-{}-{}-{}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_uuid_ignores_the_old_uuid() {
        let mut a = MAGIC.to_vec();
        a.extend_from_slice(&[0; 13]);
        a.extend_from_slice(b"0f8fad5b-d9cb-469f-a165-70867728950e");
        a.extend_from_slice(b"grid data");
        let mut b = a.clone();
        b[UUID_RANGE].copy_from_slice(b"7c9e6679-7425-40de-944b-e07fc1f90ae7");
        let u = content_uuid(&a).unwrap();
        assert_eq!(u, content_uuid(&b).unwrap());
        assert_eq!(u.len(), 36);
        assert_eq!(&u[14..15], "8");
        *a.last_mut().unwrap() = b'A';
        assert_ne!(u, content_uuid(&a).unwrap());
        assert!(content_uuid(b"not a vdb file at all, not at all, no, no, no, no, no").is_err());
    }
}
