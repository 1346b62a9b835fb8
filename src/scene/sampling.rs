//! Particle sampling of the scene: fluid blocks on a cubic lattice of spacing 2r (boxes centred in
//! themselves, meshes on the container's lattice), boundary boxes (container, obstacles) on their six faces
//! at the same spacing, hemispheres on concentric shells, mesh boundaries by Poisson-disk sampling
//! ([`super::geometry`]).

use super::error::SceneError;
use super::geometry::SceneMesh;
use super::loaded::LoadedScene;
use super::schema::{BeachSpec, BoxSpec, HemisphereSpec, Scene};
use crate::sph::boundary::WallLayout;
use crate::sph::kernel::CubicSpline;
use glam::{Vec3, Vec3A};
use parry3d::query::PointQuery;
use parry3d::shape::TriMesh;

/// Particles along a side of length `len` at spacing `d`: ⌊len/d⌋ − 1, centred, so a block touching a wall
/// keeps at least one spacing (up to 1.5) from the wall's boundary particles. SPlisHSPlasH's round(len/d) − 1
/// is the same where len/d is whole (the paper's dam breaks) but otherwise comes as close as ¾ spacing:
/// a 1 m block at r = 0.04 then starts 22 % compressed in its corners and blew up in its first step. The
/// 10⁻⁹ keeps a whole len/d that rounding left just below its integer whole. 0 if none fits.
pub fn lattice_count(len: f64, d: f64) -> i64 {
    ((len / d * (1.0 + 1e-9)).floor() as i64 - 1).max(0)
}

/// Lattice positions filling the box `[min, max]`, centred in it.
fn lattice(min: [f64; 3], max: [f64; 3], d: f64) -> Vec<[f64; 3]> {
    let n: Vec<i64> = (0..3).map(|a| lattice_count(max[a] - min[a], d)).collect();
    let first: Vec<f64> = (0..3)
        .map(|a| min[a] + 0.5 * ((max[a] - min[a]) - (n[a] - 1) as f64 * d))
        .collect();
    let mut out = Vec::with_capacity((n[0] * n[1] * n[2]).max(0) as usize);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                out.push([
                    first[0] + i as f64 * d,
                    first[1] + j as f64 * d,
                    first[2] + k as f64 * d,
                ]);
            }
        }
    }
    out
}

/// A scene point (f64) in the simulation's f32.
pub(crate) fn vec3(p: [f64; 3]) -> Vec3A {
    Vec3A::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// Whether `p` lies inside `b` grown by `margin` on every side.
fn inside(b: &BoxSpec, p: [f64; 3], margin: f64) -> bool {
    (0..3).all(|a| p[a] > b.min[a] - margin && p[a] < b.max[a] + margin)
}

/// A placed mesh as parry sees it, for point-inside and distance queries.
pub struct Solid {
    pub trimesh: TriMesh,
    lo: Vec3,
    hi: Vec3,
    /// Whether it bounds a volume (so "inside" means something).
    closed: bool,
}

impl Solid {
    pub fn new(mesh: &crate::geometry::Mesh) -> Self {
        let (lo, hi) = mesh.bounds();
        let closed = crate::geometry::check_closed(mesh).is_ok();
        // Pseudo-normals only where inside means something: an open mesh measures plain distances. The
        // scene's meshes have triangles (obj::load rejects a mesh without), so the TriMesh is built.
        let trimesh = match closed {
            true => mesh.to_trimesh(),
            false => {
                TriMesh::new(mesh.points(), mesh.triangles.clone()).expect("a mesh with triangles")
            }
        };
        Self {
            trimesh,
            lo: lo.into(),
            hi: hi.into(),
            closed,
        }
    }

    /// Whether `p` is inside, or closer than `margin` to the surface.
    pub fn within(&self, p: Vec3, margin: f32) -> bool {
        if p.cmplt(self.lo - margin).any() || p.cmpgt(self.hi + margin).any() {
            return false;
        }
        (self.closed && self.trimesh.contains_local_point(p))
            || self.trimesh.distance_to_local_point(p, false) < margin
    }

    /// The distance from `p` to the solid (0 inside a closed mesh; to the surface for an open one), or
    /// `cap` where it is at least that.
    pub fn distance(&self, p: Vec3, cap: f32) -> f32 {
        if p.cmplt(self.lo - cap).any() || p.cmpgt(self.hi + cap).any() {
            return cap;
        }
        if self.closed && self.trimesh.contains_local_point(p) {
            return 0.0;
        }
        self.trimesh.distance_to_local_point(p, false).min(cap)
    }

    /// Whether `p` is inside (for a closed mesh).
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.lo).all() && p.cmple(self.hi).all() && self.trimesh.contains_local_point(p)
    }
}

/// Lattice points of the container's lattice (container.min + 2r·k, k ≥ 1, at least one spacing inside
/// every wall) inside a closed mesh.
fn mesh_lattice(scene: &Scene, solid: &Solid, d: f64) -> Vec<[f64; 3]> {
    let c = &scene.container;
    let range = |a: usize| {
        let first = (((solid.lo[a] as f64 - c.min[a]) / d).ceil() as i64).max(1);
        let last = (((solid.hi[a] as f64 - c.min[a]) / d).floor() as i64)
            .min(((c.max[a] - c.min[a]) / d - 0.999).floor() as i64);
        first..=last
    };
    let mut out = Vec::new();
    for k in range(2) {
        for j in range(1) {
            for i in range(0) {
                let p = [
                    c.min[0] + i as f64 * d,
                    c.min[1] + j as f64 * d,
                    c.min[2] + k as f64 * d,
                ];
                if solid.contains(vec3(p).into()) {
                    out.push(p);
                }
            }
        }
    }
    out
}

/// Fluid positions and velocities of every block, block by block (boxes, and meshes as `fluid_meshes`
/// gives them), leaving out particles closer than one spacing to an obstacle, a hemisphere or one of
/// `solids` (mesh boundaries and mesh bodies), and those `near_body(p, margin)` puts within `margin` of a
/// box body; and the number of particles of each block.
pub fn fluid_particles(
    scene: &Scene,
    fluid_meshes: &[Option<Solid>],
    solids: &[Solid],
    near_body: impl Fn([f64; 3], f64) -> bool,
) -> (Vec<Vec3A>, Vec<Vec3A>, Vec<usize>) {
    let d = 2.0 * scene.simulation.particle_radius;
    let (mut x, mut v, mut counts) = (Vec::new(), Vec::new(), Vec::new());
    for (n, block) in scene.fluid.iter().enumerate() {
        let before = x.len();
        let points = match (block.as_box(), fluid_meshes.get(n).and_then(|m| m.as_ref())) {
            (Some(b), _) => lattice(b.min, b.max, d),
            (None, Some(solid)) => mesh_lattice(scene, solid, d),
            (None, None) => Vec::new(),
        };
        for p in points {
            if scene.obstacle.iter().any(|o| inside(o, p, 0.999 * d))
                || scene
                    .hemisphere
                    .iter()
                    .any(|h| in_hemisphere(h, p, 0.999 * d))
            {
                continue;
            }
            if solids
                .iter()
                .any(|s| s.within(vec3(p).into(), 0.999 * d as f32))
            {
                continue;
            }
            if scene
                .beach
                .iter()
                .any(|b| Beach::new(scene, b).within(p, 0.999 * d))
            {
                continue;
            }
            // A body's particles lie r inside its box (scene::bodies).
            let r = 0.5 * d;
            if near_body(p, 0.999 * d - r) {
                continue;
            }
            x.push(vec3(p));
            v.push(vec3(block.velocity));
        }
        counts.push(x.len() - before);
    }
    (x, v, counts)
}

/// A fluid block's placed mesh, checked to lie inside the container and clear of the box blocks.
pub fn fluid_solid(ls: &LoadedScene, m: &SceneMesh) -> Result<Solid, SceneError> {
    let solid = Solid::new(&m.placed());
    let c = &ls.scene.container;
    let (lo, hi) = (solid.lo.as_dvec3(), solid.hi.as_dvec3());
    let key = format!("{}.mesh", m.key);
    if (0..3).any(|a| lo[a] < c.min[a] || hi[a] > c.max[a]) {
        return Err(ls.error_at(
            &key,
            format!(
                "the placed mesh spans {lo:.3} .. {hi:.3}, which is not inside the container; \
                 move it with translate or shrink it with scale"
            ),
        ));
    }
    for (i, f) in ls.scene.fluid.iter().enumerate() {
        if let Some(b) = f.as_box() {
            if (0..3).all(|a| lo[a] < b.max[a] && b.min[a] < hi[a]) {
                return Err(ls.error_at(
                    &key,
                    format!(
                        "the placed mesh overlaps the box of fluid[{i}]; blocks must be disjoint"
                    ),
                ));
            }
        }
    }
    Ok(solid)
}

/// A box's boundary shell on the fluid lattice: its faces plus `layers − 1` more lattice layers outside it
/// (`outward`, a container holding fluid) or inside it (an obstacle surrounded by fluid). Spacing is adjusted
/// per axis to fit the side exactly. Returns the points and the volume of the lattice cell each stands for.
pub fn box_shell(b: &BoxSpec, d: f64, layers: i64, outward: bool) -> (Vec<Vec3A>, f32) {
    let n: Vec<i64> = (0..3)
        .map(|a| (((b.max[a] - b.min[a]) / d).round() as i64).max(1))
        .collect();
    let step: Vec<f64> = (0..3)
        .map(|a| (b.max[a] - b.min[a]) / n[a] as f64)
        .collect();
    let (lo, hi): (Vec<i64>, Vec<i64>) = if outward {
        (
            vec![1 - layers; 3],
            (0..3).map(|a| n[a] + layers - 1).collect(),
        )
    } else {
        (vec![0; 3], n.clone())
    };
    let keep = |idx: [i64; 3]| {
        if outward {
            (0..3).any(|a| idx[a] <= 0 || idx[a] >= n[a])
        } else {
            (0..3).any(|a| idx[a].min(n[a] - idx[a]) < layers)
        }
    };
    let mut out = Vec::new();
    for k in lo[2]..=hi[2] {
        for j in lo[1]..=hi[1] {
            for i in lo[0]..=hi[0] {
                if keep([i, j, k]) {
                    out.push(Vec3A::new(
                        (b.min[0] + i as f64 * step[0]) as f32,
                        (b.min[1] + j as f64 * step[1]) as f32,
                        (b.min[2] + k as f64 * step[2]) as f32,
                    ));
                }
            }
        }
    }
    (out, (step[0] * step[1] * step[2]) as f32)
}

/// Whether `p` lies inside the hemisphere `h` grown by `margin` (a half ball above its base plane, the
/// base plane itself moved down by `margin`).
fn in_hemisphere(h: &HemisphereSpec, p: [f64; 3], margin: f64) -> bool {
    let r2: f64 = (0..3).map(|a| (p[a] - h.center[a]).powi(2)).sum();
    p[1] > h.center[1] - margin && r2 < (h.radius + margin).powi(2)
}

/// A hemisphere's boundary particles on the wall layout `w`: `w.layers` concentric half shells at radii
/// R + o, R + o − s, … (the first `w.offset` out of the solid, then inside it), each covered by rings of
/// constant polar angle at spacing ≈ s along both angles, plus the pole. The flat base stands on the floor,
/// whose particles close it. Returns the points and the cell volume s³ each stands for.
pub fn hemisphere_shell(h: &HemisphereSpec, w: &WallLayout) -> (Vec<Vec3A>, f32) {
    let (s, o) = (w.spacing as f64, w.offset as f64);
    let mut out = Vec::new();
    for k in 0..w.layers {
        let r = h.radius + o - k as f64 * s;
        if r < 0.5 * s {
            out.push(vec3(h.center));
            break;
        }
        // Polar angle θ from the pole (0) to the equator (π/2), rings ≈ s apart along the arc.
        let rings = ((0.5 * std::f64::consts::PI * r / s).round() as i64).max(1);
        out.push(vec3([h.center[0], h.center[1] + r, h.center[2]]));
        for q in 1..=rings {
            let theta = 0.5 * std::f64::consts::PI * q as f64 / rings as f64;
            let ring_r = r * theta.sin();
            let count = ((2.0 * std::f64::consts::PI * ring_r / s).round() as i64).max(1);
            for m in 0..count {
                let phi =
                    2.0 * std::f64::consts::PI * (m as f64 + 0.5 * (q % 2) as f64) / count as f64;
                out.push(vec3([
                    h.center[0] + ring_r * phi.cos(),
                    h.center[1] + r * theta.cos(),
                    h.center[2] + ring_r * phi.sin(),
                ]));
            }
        }
    }
    (out, (s * s * s) as f32)
}

/// A `[[beach]]` in its own coordinates: u along the rising axis (u = sign · coordinate, so the beach
/// rises with u), the solid below y_b(u) = floor + slope (u − u_toe) and below `top`.
pub struct Beach {
    /// 0 (x) or 2 (z): the rising axis; the other horizontal axis is across.
    pub axis: usize,
    pub sign: f64,
    pub slope: f64,
    /// u of the toe, of the crest (where the plane reaches `top`) and of the container wall it rises to.
    pub toe: f64,
    pub crest: f64,
    pub wall: f64,
    pub floor: f64,
    pub top: f64,
}

impl Beach {
    pub fn new(scene: &Scene, b: &BeachSpec) -> Self {
        let c = &scene.container;
        let (axis, sign) = b.rising.axis_sign();
        let floor = c.min[1];
        let toe = sign * b.toe;
        let wall = if sign > 0.0 {
            c.max[axis]
        } else {
            -c.min[axis]
        };
        // A plane that meets the wall below `top` ends there.
        let top = b
            .top
            .unwrap_or(c.max[1])
            .min(floor + b.slope * (wall - toe));
        Self {
            axis,
            sign,
            slope: b.slope,
            toe,
            crest: (toe + (top - floor) / b.slope).min(wall),
            wall,
            floor,
            top,
        }
    }

    /// The beach's surface height at u.
    pub fn height(&self, u: f64) -> f64 {
        (self.floor + self.slope * (u - self.toe).max(0.0)).min(self.top)
    }

    /// Whether `p` is in the solid or within `margin` of its surface (the slope or the shelf at `top`).
    pub fn within(&self, p: [f64; 3], margin: f64) -> bool {
        let u = self.sign * p[self.axis];
        if u <= self.toe {
            return false;
        }
        let cos = 1.0 / (1.0 + self.slope * self.slope).sqrt();
        let to_plane = (p[1] - self.floor - self.slope * (u - self.toe)) * cos;
        let to_shelf = if u >= self.crest {
            p[1] - self.top
        } else {
            (p[1] - self.top).hypot(u - self.crest)
        };
        p[1] < self.height(u) || to_plane.min(to_shelf) < margin
    }

    fn point(&self, u: f64, y: f64, across: usize, w: f64) -> Vec3A {
        let mut p = [0.0; 3];
        p[self.axis] = self.sign * u;
        p[1] = y;
        p[across] = w;
        vec3(p)
    }

    /// Boundary particles on the wall layout `w`: `w.layers` layers s apart on the slope (s apart along it;
    /// the first `w.offset` out of the solid, then along its inward normal) and on the shelf at `top`,
    /// across the container at its wall-to-wall spacing, left out within s/2 of the floor's or the rising
    /// wall's own particles. Cell volume s³.
    pub fn shell(&self, scene: &Scene, w: &WallLayout) -> (Vec<Vec3A>, f32) {
        let (d, o) = (w.spacing as f64, w.offset as f64);
        let c = &scene.container;
        let across = 2 - self.axis;
        let len = c.max[across] - c.min[across];
        let n = ((len / d).round() as i64).max(1);
        let step = len / n as f64;
        let (cos, sin) = {
            let h = (1.0 + self.slope * self.slope).sqrt();
            (1.0 / h, self.slope / h)
        };
        let keep = |u: f64, y: f64| y > self.floor + o + 0.5 * d && u < self.wall - o - 0.5 * d;
        let mut plane = Vec::new();
        let length = (self.crest - self.toe) / cos;
        let count = (length / d).floor() as i64;
        for l in 0..w.layers {
            let off = l as f64 * d - o;
            for j in 0..=count {
                let s = j as f64 * d;
                let (u, y) = (
                    self.toe + s * cos + off * sin,
                    self.floor + s * sin - off * cos,
                );
                if keep(u, y) && y <= self.top - off - 0.5 * d {
                    plane.push((u, y));
                }
            }
            // The shelf from the crest to the wall.
            let mut u = self.crest;
            while u < self.wall {
                let y = self.top - off;
                if keep(u, y) {
                    plane.push((u, y));
                }
                u += d;
            }
        }
        let mut out = Vec::with_capacity(plane.len() * (n + 1) as usize);
        for i in 0..=n {
            let w = c.min[across] + i as f64 * step;
            out.extend(plane.iter().map(|&(u, y)| self.point(u, y, across, w)));
        }
        (out, (d * d * d) as f32)
    }

    /// The solid as a closed prism (for the fluid's non-penetration test and the bodies' contacts):
    /// the cross-section toe–crest–wall–floor, grown by `out` beyond the container's walls and floor.
    pub fn mesh(&self, scene: &Scene, out: f64) -> crate::geometry::Mesh {
        let c = &scene.container;
        let across = 2 - self.axis;
        let section = [
            (self.toe, self.floor - out),
            (self.toe, self.floor),
            (self.crest, self.top),
            (self.wall + out, self.top),
            (self.wall + out, self.floor - out),
        ];
        let mut vertices = Vec::new();
        for w in [c.min[across] - out, c.max[across] + out] {
            vertices.extend(section.iter().map(|&(u, y)| self.point(u, y, across, w)));
        }
        let m = section.len() as u32;
        let mut triangles = Vec::new();
        for i in 0..m {
            let j = (i + 1) % m;
            triangles.push([i, j, m + j]);
            triangles.push([i, m + j, m + i]);
        }
        for i in 1..m - 1 {
            triangles.push([0, i, i + 1]);
            triangles.push([m, m + i + 1, m + i]);
        }
        // Orient every triangle outward from the centroid (the section is convex).
        let centre = vertices.iter().copied().sum::<Vec3A>() / vertices.len() as f32;
        for t in &mut triangles {
            let [a, b, cc] = t.map(|i| vertices[i as usize]);
            if (b - a).cross(cc - a).dot(a - centre) < 0.0 {
                t.swap(1, 2);
            }
        }
        crate::geometry::Mesh::new(vertices, triangles)
    }
}

/// The layout of the scene's lattice-sampled walls: spacing `simulation.wall_spacing` · 2r, the first
/// layer's offset and the layers ([`WallLayout::new`]).
pub fn wall_layout(scene: &Scene) -> WallLayout {
    let sim = &scene.simulation;
    let d = 2.0 * sim.particle_radius;
    let kernel = CubicSpline::new((sim.support_factor * sim.particle_radius) as f32);
    WallLayout::new(&kernel, d as f32, (sim.wall_spacing * d) as f32)
}

/// `b` grown by `by` on every side (shrunk for `by` < 0).
pub fn grown(b: &BoxSpec, by: f64) -> BoxSpec {
    BoxSpec {
        min: b.min.map(|v| v - by),
        max: b.max.map(|v| v + by),
    }
}

/// Boundary particles of the container, every box obstacle, hemisphere and beach on the wall layout, with
/// the cell volume each stands for.
pub fn boundary_particles(scene: &Scene) -> (Vec<Vec3A>, Vec<f32>) {
    let w = wall_layout(scene);
    let (s, o) = (w.spacing as f64, w.offset as f64);
    let (mut x, cell) = box_shell(&grown(&scene.container, -o), s, w.layers, true);
    let mut volume = vec![cell; x.len()];
    for b in &scene.obstacle {
        let (ox, cell) = box_shell(&grown(b, o), s, w.layers, false);
        volume.extend(std::iter::repeat_n(cell, ox.len()));
        x.extend(ox);
    }
    for h in &scene.hemisphere {
        let (hx, cell) = hemisphere_shell(h, &w);
        volume.extend(std::iter::repeat_n(cell, hx.len()));
        x.extend(hx);
    }
    for b in &scene.beach {
        let (bx, cell) = Beach::new(scene, b).shell(scene, &w);
        volume.extend(std::iter::repeat_n(cell, bx.len()));
        x.extend(bx);
    }
    (x, volume)
}

/// The settle's temporary walls (docs/validation.md, "The settled start"): for every fluid box, its shell on
/// the wall layout (as the container's, outward), without the parts on or beyond the container's walls
/// (they hold the water already) and without its top (the free surface). A dam break's column stands in
/// them while it settles; a block that fills the tank gets none. Returns the points and their cell volumes.
pub fn holding_walls(scene: &Scene) -> (Vec<Vec3A>, Vec<f32>) {
    let w = wall_layout(scene);
    let (s, o) = (w.spacing as f64, w.offset as f64);
    let c = &scene.container;
    let (mut x, mut volume) = (Vec::new(), Vec::new());
    for b in scene.fluid.iter().filter_map(|f| f.as_box()) {
        let (shell, cell) = box_shell(&grown(&b, -o), s, w.layers, true);
        let keep = |p: &Vec3A| {
            let p = [p.x as f64, p.y as f64, p.z as f64];
            let inside_tank =
                (0..3).all(|a| p[a] > c.min[a] + 0.5 * s && p[a] < c.max[a] - 0.5 * s);
            let over_block = [0, 2].iter().all(|&a| p[a] > b.min[a] && p[a] < b.max[a]);
            inside_tank && p[1] < b.max[1] + 0.5 * s && !(over_block && p[1] > b.max[1] - s)
        };
        for p in shell.into_iter().filter(keep) {
            x.push(p);
            volume.push(cell);
        }
    }
    (x, volume)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dam_break_counts_match_splishsplash() {
        for (r, n) in [(1.0 / 48.0, 23), (0.0125, 39), (1.0 / 120.0, 59)] {
            assert_eq!(lattice_count(1.0, 2.0 * r), n);
            let pts = lattice([-1.95, 0.05, -0.5], [-0.95, 1.05, 0.5], 2.0 * r);
            assert_eq!(pts.len(), n as usize * n as usize * n as usize);
            assert!((pts[0][0] - (-1.95 + 2.0 * r)).abs() < 1e-9);
        }
    }

    #[test]
    fn a_block_keeps_a_spacing_from_its_faces_whatever_its_size() {
        let d = 0.08;
        for len in [0.8, 0.84, 0.9, 0.96, 0.99, 1.0, 1.03] {
            let n = lattice_count(len, d);
            let pts = lattice([0.0; 3], [len, len, len], d);
            assert_eq!(pts.len(), (n * n * n) as usize);
            let gap = pts[0][0];
            assert!(
                gap >= d * (1.0 - 1e-9) && gap < 1.5 * d,
                "side {len}: first particle {gap} from the face (spacing {d})"
            );
        }
    }

    #[test]
    fn hemisphere_shells_cover_the_dome_at_the_spacing() {
        let h = HemisphereSpec {
            center: [0.0, 0.0, 0.0],
            radius: 0.5,
        };
        let d = 0.05;
        let w = WallLayout {
            spacing: d as f32,
            offset: 0.0,
            layers: 2,
        };
        let (pts, cell) = hemisphere_shell(&h, &w);
        assert!((cell - 1.25e-4).abs() < 1e-9);
        // Points lie on the two shells, above the base.
        for p in &pts {
            let r = p.length() as f64;
            assert!((r - 0.5).abs() < 1e-5 || (r - 0.45).abs() < 1e-5, "{p}");
            assert!(p.y >= -1e-6);
        }
        // About one point per d² of each half shell's area 2πR².
        let area = 2.0 * std::f64::consts::PI * (0.5f64.powi(2) + 0.45f64.powi(2));
        let expected = area / (d * d);
        let ratio = pts.len() as f64 / expected;
        assert!(
            (0.85..1.15).contains(&ratio),
            "{} points, {expected:.0} expected",
            pts.len()
        );
    }

    #[test]
    fn box_shells_have_the_right_layers() {
        let b = BoxSpec {
            min: [0.0, 0.0, 0.0],
            max: [1.0, 0.5, 0.25],
        };
        let (nx, ny, nz) = (21usize, 11usize, 6usize);
        // Container: faces plus one layer outside.
        let (pts, cell) = box_shell(&b, 0.05, 2, true);
        assert_eq!(
            pts.len(),
            (nx + 2) * (ny + 2) * (nz + 2) - (nx - 2) * (ny - 2) * (nz - 2)
        );
        assert!((cell - 0.05f32.powi(3)).abs() < 1e-9);
        for p in &pts {
            let inside = p.x > 1e-6
                && p.x < 1.0 - 1e-6
                && p.y > 1e-6
                && p.y < 0.5 - 1e-6
                && p.z > 1e-6
                && p.z < 0.25 - 1e-6;
            assert!(!inside, "{p} is inside the container");
        }
        // Obstacle: faces plus one layer inside; a box two layers thick is solid.
        let (pts, _) = box_shell(&b, 0.05, 2, false);
        assert_eq!(pts.len(), nx * ny * nz - (nx - 4) * (ny - 4) * (nz - 4));
        let thin = BoxSpec {
            min: [0.0, 0.0, 0.0],
            max: [0.05, 0.5, 0.5],
        };
        assert_eq!(box_shell(&thin, 0.05, 2, false).0.len(), 2 * 11 * 11);
    }
}
