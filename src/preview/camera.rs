//! A pinhole camera: position, look-at target, up direction and vertical field of view.
//!
//! Ready for a scene's `[camera]` table (`position = [x, y, z]`, `target = [..]`, `up = [..]` (default
//! `[0, 1, 0]`), `fov = degrees` (default 40)); [`Camera::framing`] gives a default view of a bounding box.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Default vertical field of view in degrees.
pub const DEFAULT_FOV: f32 = 40.0;
/// The aspect ratio (width / height) [`Camera::framing`] frames for.
pub const DEFAULT_ASPECT: f32 = 16.0 / 9.0;

/// A perspective camera looking from `position` at `target`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    #[serde(with = "vec3_array")]
    pub position: Vec3,
    #[serde(with = "vec3_array")]
    pub target: Vec3,
    #[serde(with = "vec3_array", default = "default_up")]
    pub up: Vec3,
    /// Vertical field of view, degrees.
    #[serde(default = "default_fov")]
    pub fov: f32,
}

fn default_up() -> Vec3 {
    Vec3::Y
}

fn default_fov() -> f32 {
    DEFAULT_FOV
}

/// `Vec3` as a TOML/JSON array `[x, y, z]` (glam's own serde feature is not enabled in this crate).
mod vec3_array {
    use glam::Vec3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &Vec3, s: S) -> Result<S::Ok, S::Error> {
        v.to_array().serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec3, D::Error> {
        <[f32; 3]>::deserialize(d).map(Vec3::from_array)
    }
}

/// The camera's orthonormal frame: `right`, `up` and `forward` (from the camera towards the target).
#[derive(Clone, Copy, Debug)]
pub struct Basis {
    pub right: Vec3,
    pub up: Vec3,
    pub forward: Vec3,
}

/// Why a camera cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    #[error("camera position and target coincide")]
    TargetAtPosition,
    #[error("camera up direction is zero or parallel to the view direction")]
    BadUp,
    #[error("camera fov must be in (0, 180) degrees, got {0}")]
    BadFov(f32),
    #[error("camera has a non-finite coordinate")]
    NotFinite,
}

impl Camera {
    /// The camera's frame, or why it has none.
    pub fn basis(&self) -> Result<Basis, CameraError> {
        if !(self.position.is_finite() && self.target.is_finite() && self.up.is_finite()) {
            return Err(CameraError::NotFinite);
        }
        if !(self.fov > 0.0 && self.fov < 180.0) {
            return Err(CameraError::BadFov(self.fov));
        }
        let forward = (self.target - self.position)
            .try_normalize()
            .ok_or(CameraError::TargetAtPosition)?;
        let right = forward
            .cross(self.up)
            .try_normalize()
            .ok_or(CameraError::BadUp)?;
        let up = right.cross(forward);
        Ok(Basis { right, up, forward })
    }

    /// A camera in front of (+z) and above the box `[min, max]`, looking at its centre from 25° above the
    /// horizontal, just far enough that every corner of the box is inside a 16:9 view with a 5 % margin.
    pub fn framing(aabb_min: Vec3, aabb_max: Vec3) -> Camera {
        Self::framing_with_aspect(aabb_min, aabb_max, DEFAULT_ASPECT)
    }

    /// [`Camera::framing`] for images of aspect ratio `aspect` = width / height.
    pub fn framing_with_aspect(aabb_min: Vec3, aabb_max: Vec3, aspect: f32) -> Camera {
        let (lo, hi) = (aabb_min.min(aabb_max), aabb_min.max(aabb_max));
        let centre = 0.5 * (lo + hi);
        let elevation = 25f32.to_radians();
        let towards_camera = Vec3::new(0.0, elevation.sin(), elevation.cos());
        let fov = DEFAULT_FOV;
        let mut cam = Camera {
            position: centre + towards_camera,
            target: centre,
            up: Vec3::Y,
            fov,
        };
        let b = cam.basis().expect("fixed direction and up are valid");
        let margin = 1.05;
        let tan_y = (0.5 * fov.to_radians()).tan();
        let tan_x = tan_y * aspect.max(1e-3);
        // A corner c (relative to the centre) seen from distance d along -forward has depth d + c·f; it is
        // inside the view when |c·u| ≤ depth·tan_y and |c·r| ≤ depth·tan_x.
        let mut d = 1e-3f32;
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            ) - centre;
            let depth_along = corner.dot(b.forward);
            d = d.max(margin * corner.dot(b.up).abs() / tan_y - depth_along);
            d = d.max(margin * corner.dot(b.right).abs() / tan_x - depth_along);
        }
        // Keep the near side of the box in front of the camera.
        d = d.max(1.01 * (hi - lo).length() * 0.5 + 1e-3);
        cam.position = centre - d * b.forward;
        cam
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_toml_table_with_defaults() {
        #[derive(Deserialize)]
        struct Scene {
            camera: Camera,
        }
        let s: Scene = toml::from_str(
            "[camera]\nposition = [0.0, 2.0, 5.0]\ntarget = [0.0, 0.5, 0.0]\nfov = 35.0\n",
        )
        .unwrap();
        assert_eq!(s.camera.position, Vec3::new(0.0, 2.0, 5.0));
        assert_eq!(s.camera.up, Vec3::Y);
        assert_eq!(s.camera.fov, 35.0);
        let s: Scene =
            toml::from_str("[camera]\nposition = [1, 2, 3]\ntarget = [0, 0, 0]\n").unwrap();
        assert_eq!(s.camera.fov, DEFAULT_FOV);
        assert!(
            toml::from_str::<Scene>("[camera]\nposition = [1, 2]\ntarget = [0, 0, 0]\n").is_err()
        );
        assert!(toml::from_str::<Scene>(
            "[camera]\nposition = [1, 2, 3]\ntarget = [0, 0, 0]\nfocal = 3\n"
        )
        .is_err());
    }

    #[test]
    fn basis_is_orthonormal_and_rejects_degenerate_cameras() {
        let cam = Camera::framing(Vec3::new(-2.0, 0.0, -0.75), Vec3::new(2.0, 3.0, 0.75));
        let b = cam.basis().unwrap();
        assert!(
            (b.right.cross(b.up) + b.forward).length() < 1e-5,
            "right-handed"
        );
        assert!(b.right.dot(b.up).abs() < 1e-6 && (b.up.length() - 1.0).abs() < 1e-6);
        assert!(b.up.y > 0.0 && b.right.x > 0.9);
        let mut bad = cam;
        bad.up = b.forward;
        assert_eq!(bad.basis().unwrap_err(), CameraError::BadUp);
        bad = cam;
        bad.target = bad.position;
        assert_eq!(bad.basis().unwrap_err(), CameraError::TargetAtPosition);
        bad = cam;
        bad.fov = 180.0;
        assert!(bad.basis().is_err());
    }

    #[test]
    fn framing_sees_the_box_from_front_above_with_every_corner_in_view() {
        let (lo, hi) = (Vec3::new(-2.0, 0.0, -0.75), Vec3::new(2.0, 3.0, 0.75));
        let cam = Camera::framing(lo, hi);
        assert_eq!(cam.target, 0.5 * (lo + hi));
        assert!(cam.position.z > hi.z && cam.position.y > cam.target.y);
        let b = cam.basis().unwrap();
        let tan_y = (0.5 * cam.fov.to_radians()).tan();
        let mut widest: f32 = 0.0;
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let v = c - cam.position;
            let z = v.dot(b.forward);
            assert!(z > 0.0);
            let (sx, sy) = (
                v.dot(b.right) / (z * tan_y * DEFAULT_ASPECT),
                v.dot(b.up) / (z * tan_y),
            );
            assert!(
                sx.abs() <= 1.0 && sy.abs() <= 1.0,
                "corner {c} at ({sx}, {sy})"
            );
            widest = widest.max(sx.abs()).max(sy.abs());
        }
        // Tight: some corner reaches the margin.
        assert!(widest > 0.9, "box fills only {widest} of the view");
    }
}
