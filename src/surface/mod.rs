//! Surface reconstruction: particles → colour field on a sparse block grid ([`density_map`]) → marching
//! cubes per block ([`marching_cubes`]) → one indexed [`Mesh`], optionally smoothed, with normals.
//!
//! Entry point: [`reconstruct`]. Deterministic: blocks are sampled and triangulated independently, vertices
//! are keyed by the grid edge they lie on and merged in key order, so the same particles give the same
//! mesh bytes on any thread count. The grid is aligned to world multiples of the cube size, so frames of a
//! sequence share one lattice.

pub mod anisotropy;
pub mod attributes;
pub mod density_map;
pub mod grid;
pub mod kernels;
pub mod marching_cubes;
pub mod quality;
pub mod smoothing;
pub mod volume;

use crate::geometry::Mesh;

use density_map::{Block, BLOCK, POINTS};
use glam::Vec3A;
use kernels::Kernels;
use marching_cubes::{corner_offset, triangle_table, EDGE_CORNERS};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The particles' kernels of the colour field.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Each particle's kernel stretched along its neighbourhood's principal axes (Yu & Turk 2013).
    #[default]
    Anisotropic,
    /// The same round kernel for every particle.
    Isotropic,
}

/// Reconstruction parameters (scene section `[surface]`); lengths are multiples of the particle radius.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Parameters {
    /// The kernels: anisotropic (Yu & Turk 2013) or isotropic.
    pub method: Method,
    /// Marching-cubes cell edge, × particle radius.
    pub cube_size: f32,
    /// Iso value of the colour field φ = Σ V_j W; 0.5 puts a flat surface where the particles' volume ends.
    pub iso: f32,
    /// Smoothing length l, × particle radius: the field's kernel has compact support 2l (as splashsurf's -l).
    pub smoothing_length: f32,
    /// Anisotropic kernels: R, the neighbourhood whose covariance shapes a kernel, × particle radius.
    pub anisotropy_radius: f32,
    /// Anisotropic kernels: k_r, the largest ratio of a kernel's longest to its shortest axis.
    pub max_anisotropy: f32,
    /// Anisotropic kernels: N_ε, the fewest neighbours within R for a stretched kernel; sparser particles
    /// get a round kernel of `sparse_scale` × the support.
    pub min_neighbours: u32,
    /// Anisotropic kernels: k_n, the support of a sparse particle's round kernel, × the support 2l.
    pub sparse_scale: f32,
    /// Anisotropic kernels: λ, how far each kernel's centre moves to its neighbourhood's weighted mean.
    pub centre_smoothing: f32,
    /// Smoothing iterations on the mesh (0 = none).
    pub smoothing_iterations: usize,
    /// Feature-aware smoothing ([`smoothing`]): Laplacian steps weighted by the particles' neighbour
    /// counts, volume kept. Off: Taubin's λ|μ pairs everywhere alike.
    pub smoothing_weights: bool,
    /// Feature-aware smoothing: the neighbour count (within the support) below which a vertex is not
    /// moved (splashes, sheets, crests).
    pub splash_neighbours: f32,
    /// Feature-aware smoothing: the neighbour count above which a vertex is smoothed fully (calm water).
    pub calm_neighbours: f32,
    /// Write vertex normals.
    pub normals: bool,
    /// Write per-vertex velocity `vx vy vz` and `speed` to the PLY ([`attributes`]).
    pub velocity: bool,
    /// Also write `surface_NNNN.obj` beside the PLY.
    pub obj: bool,
}

impl Default for Parameters {
    fn default() -> Self {
        Self {
            method: Method::Anisotropic,
            anisotropy_radius: 8.0,
            max_anisotropy: 4.0,
            min_neighbours: 15,
            sparse_scale: 1.0,
            centre_smoothing: 0.0,
            cube_size: 0.5,
            iso: 0.5,
            smoothing_length: 2.0,
            smoothing_iterations: 50,
            smoothing_weights: true,
            splash_neighbours: 10.0,
            calm_neighbours: 18.0,
            normals: true,
            velocity: true,
            obj: false,
        }
    }
}

impl Parameters {
    /// What is wrong with the parameters, if anything: (key, message).
    pub fn problem(&self) -> Option<(&'static str, String)> {
        let positive = |v: f32| v.is_finite() && v > 0.0;
        if !positive(self.cube_size) {
            return Some(("cube_size", "must be a positive number".into()));
        }
        if !(self.iso.is_finite() && self.iso > 0.0 && self.iso < 1.0) {
            return Some(("iso", "must lie strictly between 0 and 1".into()));
        }
        if !positive(self.smoothing_length) {
            return Some(("smoothing_length", "must be a positive number".into()));
        }
        if !(self.splash_neighbours.is_finite() && self.splash_neighbours >= 0.0) {
            return Some(("splash_neighbours", "must be a number of at least 0".into()));
        }
        if !(self.calm_neighbours.is_finite() && self.calm_neighbours > self.splash_neighbours) {
            return Some((
                "calm_neighbours",
                "must be a number greater than splash_neighbours".into(),
            ));
        }
        if !positive(self.anisotropy_radius) {
            return Some(("anisotropy_radius", "must be a positive number".into()));
        }
        if !(self.max_anisotropy.is_finite() && self.max_anisotropy >= 1.0) {
            return Some(("max_anisotropy", "must be a number of at least 1".into()));
        }
        if !(positive(self.sparse_scale) && self.sparse_scale <= 1.0) {
            return Some(("sparse_scale", "must lie in (0, 1]".into()));
        }
        if !(self.centre_smoothing.is_finite() && (0.0..=1.0).contains(&self.centre_smoothing)) {
            return Some(("centre_smoothing", "must lie in [0, 1]".into()));
        }
        None
    }

    /// The keys that shape the kernels (and so the VDB grids as well as the mesh), as TOML: the ones
    /// every method reads, and the anisotropy keys when the method is anisotropic.
    pub fn kernel_text(&self) -> String {
        const SHARED: [&str; 3] = ["method", "smoothing_length", "iso"];
        const ANISOTROPIC: [&str; 5] = [
            "anisotropy_radius",
            "max_anisotropy",
            "min_neighbours",
            "sparse_scale",
            "centre_smoothing",
        ];
        let toml::Value::Table(mut keys) =
            toml::Value::try_from(self).expect("parameters serialise")
        else {
            unreachable!("a struct serialises to a table")
        };
        let anisotropic = self.method == Method::Anisotropic;
        keys.retain(|k, _| SHARED.contains(&k) || (anisotropic && ANISOTROPIC.contains(&k)));
        toml::to_string(&keys).expect("parameters serialise")
    }
}

/// The kernels of particles of radius `radius` at `positions` for the method of `p`: support 2l, volume
/// (2r)³ each.
pub fn kernels(positions: &[Vec3A], radius: f32, p: &Parameters) -> Kernels {
    let h = 2.0 * p.smoothing_length * radius;
    let volume = (2.0 * radius).powi(3);
    match p.method {
        Method::Isotropic => Kernels::isotropic(positions, h, volume),
        Method::Anisotropic => anisotropy::kernels(
            positions,
            h,
            volume,
            &anisotropy::Anisotropy {
                radius: p.anisotropy_radius * radius,
                max_ratio: p.max_anisotropy,
                min_neighbours: p.min_neighbours,
                sparse_scale: p.sparse_scale,
                centre_smoothing: p.centre_smoothing,
            },
        ),
    }
}

/// A grid edge: its lower end point (global grid indices, z, y, x) and axis.
type EdgeKey = (i32, i32, i32, u8);

/// One block's marching-cubes output: triangles as indices into its own vertex list, and that list (each
/// edge crossing once, with its key).
type BlockSurface = (Vec<[u32; 3]>, Vec<(EdgeKey, Vec3A)>);

/// Wall time of each step of [`reconstruct_timed`], ms.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Timings {
    pub kernels: f64,
    pub density_map: f64,
    pub marching_cubes: f64,
    pub merge: f64,
    /// The feature-aware smoothing's vertex weights.
    pub smoothing_weights: f64,
    pub smoothing_and_normals: f64,
    /// Blocks of the sparse grid.
    pub blocks: usize,
}

/// The water surface of particles of radius `radius` at `positions`.
pub fn reconstruct(positions: &[Vec3A], radius: f32, p: &Parameters) -> Mesh {
    reconstruct_timed(positions, radius, p).0
}

/// [`reconstruct`], with the time each step took.
pub fn reconstruct_timed(positions: &[Vec3A], radius: f32, p: &Parameters) -> (Mesh, Timings) {
    let t = std::time::Instant::now();
    let kernels = kernels(positions, radius, p);
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let (mesh, timings) = reconstruct_from(&kernels, positions, radius, p);
    (
        mesh,
        Timings {
            kernels: ms,
            ..timings
        },
    )
}

/// The surface of the particles at `positions` from their kernels `kernels` (of [`kernels`]), for callers
/// that sample more with the same kernels (the stage's vertex velocities); `Timings::kernels` is 0.
pub fn reconstruct_from(
    kernels: &Kernels,
    positions: &[Vec3A],
    radius: f32,
    p: &Parameters,
) -> (Mesh, Timings) {
    let ms = |t: std::time::Instant| t.elapsed().as_secs_f64() * 1e3;
    let mut timings = Timings::default();
    let t = std::time::Instant::now();
    let map = density_map::sample(kernels, p.cube_size * radius);
    timings.density_map = ms(t);
    timings.blocks = map.blocks.len();
    let t = std::time::Instant::now();
    let c = map.cube_size;
    let per_block: Vec<BlockSurface> = map
        .blocks
        .par_iter()
        .map(|b| triangulate(b, p.iso, c))
        .collect();
    drop(map);
    timings.marching_cubes = ms(t);
    let t = std::time::Instant::now();
    // Vertices on block borders come from both blocks: merge them by edge key. Sorting (key, block, local)
    // triples, all distinct, gives one order whatever the thread count; the first copy's position is kept
    // (all copies are equal bit for bit anyway).
    let mut offsets = Vec::with_capacity(per_block.len() + 1);
    offsets.push(0usize);
    for (_, v) in &per_block {
        offsets.push(offsets.last().unwrap() + v.len());
    }
    let mut entries: Vec<(EdgeKey, u32, u32)> = per_block
        .par_iter()
        .enumerate()
        .flat_map_iter(|(b, (_, v))| {
            v.iter()
                .enumerate()
                .map(move |(l, &(key, _))| (key, b as u32, l as u32))
        })
        .collect();
    entries.par_sort_unstable();
    let mut global = vec![0u32; *offsets.last().unwrap()];
    let mut vertices: Vec<Vec3A> = Vec::new();
    for (k, &(key, b, l)) in entries.iter().enumerate() {
        if k == 0 || entries[k - 1].0 != key {
            vertices.push(per_block[b as usize].1[l as usize].1);
        }
        global[offsets[b as usize] + l as usize] = vertices.len() as u32 - 1;
    }
    drop(entries);
    let triangles: Vec<[u32; 3]> = per_block
        .par_iter()
        .enumerate()
        .flat_map_iter(|(b, (t, _))| {
            let map = &global[offsets[b]..offsets[b + 1]];
            t.iter().map(move |t| t.map(|l| map[l as usize]))
        })
        .collect();
    let mut mesh = Mesh::new(vertices, triangles);
    drop(per_block);
    timings.merge = ms(t);
    let t = std::time::Instant::now();
    if p.smoothing_weights {
        let s = smoothing::Weights {
            support: 2.0 * p.smoothing_length * radius,
            splash: p.splash_neighbours,
            calm: p.calm_neighbours,
        };
        let w = smoothing::weights(&mesh, positions, &s);
        timings.smoothing_weights = ms(t);
        smoothing::smooth(&mut mesh, &w, p.smoothing_iterations, 0.5);
    } else {
        mesh.smooth(p.smoothing_iterations);
    }
    mesh.normals.clear();
    if p.normals {
        mesh.compute_normals();
    }
    timings.smoothing_and_normals = ms(t) - timings.smoothing_weights;
    (mesh, timings)
}

/// Marching cubes over one block's cells.
fn triangulate(b: &Block, iso: f32, c: f32) -> BlockSurface {
    // A block wholly inside or outside has no surface.
    let (lo, hi) = b
        .values
        .iter()
        .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if hi <= iso || lo > iso {
        return (Vec::new(), Vec::new());
    }
    let table = triangle_table();
    let o = b.origin();
    let mut tris = Vec::new();
    let mut verts = Vec::new();
    // Local vertex index of each (point, axis) edge of the block, or MAX.
    let mut local = vec![u32::MAX; POINTS * POINTS * POINTS * 3];
    let n = BLOCK as usize;
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let value = |corner: usize| {
                    let d = corner_offset(corner);
                    b.value(i + d[0] as usize, j + d[1] as usize, k + d[2] as usize)
                };
                let mut case = 0;
                for corner in 0..8 {
                    if value(corner) > iso {
                        case |= 1 << corner;
                    }
                }
                if case == 0 || case == 255 {
                    continue;
                }
                let mut vertex = |e: u8| -> u32 {
                    let (a, bc) = EDGE_CORNERS[e as usize];
                    let da = corner_offset(a);
                    let (li, lj, lk) = (i + da[0] as usize, j + da[1] as usize, k + da[2] as usize);
                    let axis = (e / 4) as usize;
                    let slot = ((lk * POINTS + lj) * POINTS + li) * 3 + axis;
                    if local[slot] == u32::MAX {
                        let g = [o[0] + li as i32, o[1] + lj as i32, o[2] + lk as i32];
                        let (fa, fb) = (value(a), value(bc));
                        let t = (iso - fa) / (fb - fa);
                        let mut x = Vec3A::new(g[0] as f32, g[1] as f32, g[2] as f32) * c;
                        x[axis] += t * c;
                        local[slot] = verts.len() as u32;
                        verts.push(((g[2], g[1], g[0], axis as u8), x));
                    }
                    local[slot]
                };
                for tri in &table[case] {
                    tris.push([vertex(tri[0]), vertex(tri[1]), vertex(tri[2])]);
                }
            }
        }
    }
    (tris, verts)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Particles on a lattice of spacing 2r inside a ball of radius `radius`.
    pub fn ball(centre: Vec3A, radius: f32, r: f32) -> Vec<Vec3A> {
        let d = 2.0 * r;
        let n = (radius / d).ceil() as i32 + 1;
        let mut x = Vec::new();
        for k in -n..=n {
            for j in -n..=n {
                for i in -n..=n {
                    let p = Vec3A::new(i as f32, j as f32, k as f32) * d;
                    if p.length() < radius {
                        x.push(centre + p);
                    }
                }
            }
        }
        x
    }

    #[test]
    fn a_ball_of_particles_gives_a_closed_mesh_of_its_volume() {
        let r = 0.01;
        let x = ball(Vec3A::new(0.13, -0.2, 0.05), 0.2, r);
        let volume = x.len() as f64 * (2.0 * r as f64).powi(3);
        // Both kernels, each with the feature-aware smoothing (the default), Taubin's, and none.
        for method in [Method::Isotropic, Method::Anisotropic] {
            for (weights, iterations) in [(true, 50), (false, 5), (false, 0)] {
                let p = Parameters {
                    method,
                    smoothing_weights: weights,
                    smoothing_iterations: iterations,
                    ..Default::default()
                };
                let mesh = reconstruct(&x, r, &p);
                assert_eq!(crate::geometry::check_closed(&mesh), Ok(()));
                let ratio = mesh.signed_volume() / volume;
                eprintln!("{method:?}, weights {weights}, {iterations} iterations: volume / particles' {ratio}");
                assert!(
                    (ratio - 1.0).abs() < 0.02,
                    "{method:?}, weights {weights}, {iterations} iterations: volume / particles' {ratio}"
                );
            }
        }
    }

    /// The VDB's cache key holds the kernel keys only: the anisotropy keys with that method, never the
    /// mesh's own (cube size, smoothing).
    #[test]
    fn kernel_text_names_the_kernel_keys_only() {
        let a = Parameters::default().kernel_text();
        let i = Parameters {
            method: Method::Isotropic,
            ..Default::default()
        }
        .kernel_text();
        assert!(a.contains("method = \"anisotropic\"") && a.contains("anisotropy_radius = 8.0"));
        assert!(i.contains("method = \"isotropic\"") && i.contains("iso = 0.5"));
        assert!(!i.contains("anisotropy_radius") && !i.contains("min_neighbours"));
        for text in [&a, &i] {
            assert!(text.contains("smoothing_length = 2.0"), "{text}");
            assert!(!text.contains("cube_size") && !text.contains("smoothing_iterations"));
        }
    }

    /// A sheet one particle thick, its particles 1.5 spacings (3r) apart and jittered by up to 0.3 r off
    /// its plane: the anisotropic kernels keep it one piece; the isotropic ones, whose field peaks below
    /// the iso value there, lose it.
    #[test]
    fn a_sheet_one_particle_thick_stays_one_piece() {
        let r = 0.01f32;
        let s = 3.0 * r;
        let mut x = Vec::new();
        for i in 0..20 {
            for k in 0..20 {
                let (fi, fk) = (i as f32, k as f32);
                let jitter = Vec3A::new(
                    0.15 * (fi * 1.7 + fk * 0.3).sin(),
                    0.3 * (fi * 0.9 + fk * 2.1).sin(),
                    0.15 * (fi * 2.3 + fk * 0.7).cos(),
                ) * r;
                x.push(Vec3A::new(fi * s, 0.3, fk * s) + jitter);
            }
        }
        let components = |method| {
            let p = Parameters {
                method,
                ..Default::default()
            };
            reconstruct(&x, r, &p).connected_components()
        };
        assert_eq!(components(Method::Anisotropic), 1);
        assert_eq!(components(Method::Isotropic), 0);
    }

    /// On a block of particles the middle of the top face is calm (weight 1) and its edges are not; a sheet
    /// one particle thick is a splash everywhere (weight 0).
    #[test]
    fn calm_faces_are_smoothed_and_sheets_are_not() {
        let r = 0.01f32;
        let d = 2.0 * r;
        let lattice = |ni: i32, nj: i32, nk: i32| -> Vec<Vec3A> {
            let mut x = Vec::new();
            for k in 0..nk {
                for j in 0..nj {
                    for i in 0..ni {
                        x.push(Vec3A::new(i as f32, j as f32, k as f32) * d);
                    }
                }
            }
            x
        };
        let raw = Parameters {
            method: Method::Isotropic,
            smoothing_iterations: 0,
            ..Default::default()
        };
        let s = smoothing::Weights {
            support: 4.0 * r,
            splash: raw.splash_neighbours,
            calm: raw.calm_neighbours,
        };
        let block = lattice(20, 10, 20);
        let mesh = reconstruct(&block, r, &raw);
        let w = smoothing::weights(&mesh, &block, &s);
        let top = 9.0 * d + r;
        let (mut middle, mut edge) = (Vec::new(), Vec::new());
        for (v, &w) in mesh.vertices.iter().zip(&w) {
            let inset = v.x.min(v.z).min(19.0 * d - v.x).min(19.0 * d - v.z);
            if (v.y - top).abs() < 0.2 * r && inset > 4.0 * r {
                middle.push(w);
            } else if v.y > top - 2.0 * r && inset < 0.0 {
                // The rounded edges of the top face, outside the outermost particles.
                edge.push(w);
            }
        }
        assert!(!middle.is_empty() && middle.iter().all(|&w| w == 1.0));
        let edge_max = edge.iter().fold(0.0f32, |m, &w| m.max(w));
        assert!(
            !edge.is_empty() && edge_max < 1.0,
            "edge weights up to {edge_max}"
        );
        // (Spaced 2.1 r, so that no pair sits exactly on the support's edge at 4 r.)
        let sheet: Vec<Vec3A> = lattice(20, 1, 20).iter().map(|p| *p * 1.05).collect();
        let mesh = reconstruct(&sheet, r, &raw);
        assert!(!mesh.vertices.is_empty());
        let w = smoothing::weights(&mesh, &sheet, &s);
        let most = w.iter().fold(0.0f32, |m, &w| m.max(w));
        assert_eq!(most, 0.0);
    }
}
