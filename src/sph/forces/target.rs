//! What a relaxation zone or the guidance blends the velocities towards: a velocity field of space and
//! time ([`Target`]), which the scene implements for its seas (scene::waves) so that `sph` never sees
//! `ocean`.

use glam::Vec3A;

/// The velocity a zone or the guidance blends towards, at a point and a time.
pub trait Target: Send + Sync {
    /// u_target(x, t), m/s.
    fn velocity(&self, x: Vec3A, t: f64) -> Vec3A;

    /// u_target at the heights `ys` of the vertical line through (x, z), into `out`: for targets whose
    /// points on one vertical share work (a sea's phases). Default: [`Target::velocity`] at each.
    fn column(&self, x: f32, z: f32, ys: &[f32], t: f64, out: &mut [Vec3A]) {
        for (o, &y) in out.iter_mut().zip(ys) {
            *o = self.velocity(Vec3A::new(x, y, z), t);
        }
    }
}
