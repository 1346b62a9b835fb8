//! Scene files: load TOML with `--set` overrides, validate with errors that name the file, line and key,
//! and turn the scene into particles and a [`SimConfig`].

pub mod bodies;
pub mod colliders;
pub mod geometry;
pub mod sampling;
pub mod schema;

use crate::sph::pressure::Tolerances;
use crate::sph::SimConfig;
use glam::Vec3A;
pub use schema::{
    BoxSpec, ExportSettings, FluidBlock, HemisphereSpec, MeshBoundary, Scale, Scene,
    SimulationSettings, VdbCompression,
};
use std::fmt;
use std::path::{Path, PathBuf};

/// A scene that failed to load. Every message names the file (or the `--set` argument) and, where it
/// points into the file, the line and column.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{file}: cannot read the scene file: {message}")]
    Read { file: String, message: String },
    #[error("{file}:{line}:{column}: {message}")]
    At {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: {message}")]
    File { file: String, message: String },
    #[error("--set {arg}: {message}")]
    Set { arg: String, message: String },
}

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

struct KeyPath(Vec<Seg>);

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) if n == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(i) => write!(f, "[{i}]")?,
            }
        }
        Ok(())
    }
}

/// Parses `a.b[2].c` (or `a.b.2.c`).
fn parse_path(s: &str) -> Option<KeyPath> {
    let mut segs = Vec::new();
    for part in s.split('.') {
        let (key, rest) = match part.find('[') {
            Some(p) => (&part[..p], &part[p..]),
            None => (part, ""),
        };
        if let Ok(i) = key.parse::<usize>() {
            segs.push(Seg::Index(i));
        } else if !key.is_empty() {
            segs.push(Seg::Key(key.to_string()));
        } else if rest.is_empty() {
            return None;
        }
        let mut rest = rest;
        while !rest.is_empty() {
            let close = rest.find(']')?;
            segs.push(Seg::Index(rest[1..close].parse().ok()?));
            rest = &rest[close + 1..];
        }
    }
    (!segs.is_empty()).then_some(KeyPath(segs))
}

/// The particles of a scene at t = 0, in scene order: what the import stage writes.
#[derive(Clone, Debug, PartialEq)]
pub struct Prepared {
    pub fluid_x: Vec<Vec3A>,
    pub fluid_v: Vec<Vec3A>,
    /// Static boundary particles with their volumes V_b: the container, the box obstacles, then each mesh
    /// boundary.
    pub boundary: crate::sph::particles::Boundary,
}

/// A loaded, validated scene with every default filled in.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    /// Cache folder name.
    pub name: String,
    pub file: PathBuf,
    /// The scene file's text, for errors that point at a key's line.
    source: String,
}

/// Reads `file`, applies `KEY=VALUE` overrides and validates. Nothing is written.
pub fn load(file: &Path, sets: &[String]) -> Result<LoadedScene, SceneError> {
    let fname = file.display().to_string();
    let source = std::fs::read_to_string(file).map_err(|e| SceneError::Read {
        file: fname.clone(),
        message: e.to_string(),
    })?;
    parse(&source, &fname, file, sets)
}

/// [`load`] from text (`fname` names it in errors).
pub fn parse(
    source: &str,
    fname: &str,
    file: &Path,
    sets: &[String],
) -> Result<LoadedScene, SceneError> {
    let at = |span: Option<std::ops::Range<usize>>, message: String| match span {
        Some(s) => {
            let (line, column) = line_col(source, s.start);
            SceneError::At {
                file: fname.to_string(),
                line,
                column,
                message,
            }
        }
        None => SceneError::File {
            file: fname.to_string(),
            message,
        },
    };
    // The file alone first, so schema errors point at its lines.
    let mut scene: Scene =
        toml::from_str(source).map_err(|e| at(e.span(), e.message().to_string()))?;
    let mut overridden = Vec::new();
    if !sets.is_empty() {
        let mut table: toml::Table =
            toml::from_str(source).map_err(|e| at(e.span(), e.message().to_string()))?;
        for arg in sets {
            let path = apply_set(&mut table, arg)?;
            overridden.push((path, arg.clone()));
        }
        scene = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| SceneError::Set {
                arg: sets.join(" "),
                message: e.message().to_string(),
            })?;
    }
    let name = match &scene.name {
        Some(n) => n.clone(),
        None => file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".into()),
    };
    if let Some((path, message)) = validate(&scene, &name).into_iter().next() {
        if let Some((_, arg)) = overridden
            .iter()
            .find(|(p, _)| path.starts_with(p.as_str()))
        {
            return Err(SceneError::Set {
                arg: arg.clone(),
                message: format!("{path}: {message}"),
            });
        }
        let segs = parse_path(&path).expect("validation paths are well formed");
        return Err(at(locate(source, &segs.0), format!("{path}: {message}")));
    }
    resolve_mesh_paths(&mut scene, file);
    if scene.camera.is_none() {
        let v = |a: [f64; 3]| glam::Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
        scene.camera = Some(crate::preview::Camera::framing(
            v(scene.container.min),
            v(scene.container.max),
        ));
    }
    Ok(LoadedScene {
        scene,
        name,
        file: file.to_path_buf(),
        source: source.to_string(),
    })
}

/// Makes every relative mesh path relative to the scene file's folder, and absolute, so the resolved
/// scene written into the cache still finds the meshes.
fn resolve_mesh_paths(scene: &mut Scene, file: &Path) {
    let base = file.parent().unwrap_or(Path::new(""));
    let resolve = |m: &mut String| {
        let p = base.join(&*m);
        *m = std::fs::canonicalize(&p)
            .or_else(|_| std::path::absolute(&p))
            .unwrap_or(p)
            .to_string_lossy()
            .into_owned();
    };
    scene
        .boundaries
        .iter_mut()
        .for_each(|b| resolve(&mut b.mesh));
    scene
        .rigid_bodies
        .iter_mut()
        .filter_map(|b| b.mesh.as_mut())
        .for_each(resolve);
    scene
        .fluid
        .iter_mut()
        .filter_map(|f| f.mesh.as_mut())
        .for_each(resolve);
}

/// 1-based line and column of a byte offset.
fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let before = &source[..offset.min(source.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |p| before.len() - p - 1)
        + 1;
    (line, column)
}

/// Byte span of the key at `path` in the document, or of its closest parent that is there (a key left at
/// its default has no line of its own).
fn locate(source: &str, path: &[Seg]) -> Option<std::ops::Range<usize>> {
    let doc = toml_edit::ImDocument::parse(source).ok()?;
    let mut table: &dyn toml_edit::TableLike = doc.as_table();
    let mut best = None;
    let mut segs = path.iter().peekable();
    while let Some(seg) = segs.next() {
        let Seg::Key(k) = seg else { return best };
        let Some((key, value)) = table.get_key_value(k) else {
            return best;
        };
        best = key.span().or(best);
        if let Some(Seg::Index(n)) = segs.peek() {
            segs.next();
            let Some(t) = value.as_array_of_tables().and_then(|a| a.get(*n)) else {
                return best;
            };
            best = t.span().or(best);
            table = t;
            continue;
        }
        match value.as_table_like() {
            Some(t) => table = t,
            None => return best,
        }
    }
    best
}

/// Applies one `KEY=VALUE` to the parsed document; VALUE is TOML (`0.5`, `[0, -9.81, 0]`, `true`) or, if it
/// does not parse as TOML, a plain string (`dfsph`). Returns the key path.
fn apply_set(table: &mut toml::Table, arg: &str) -> Result<String, SceneError> {
    let err = |message: String| SceneError::Set {
        arg: arg.to_string(),
        message,
    };
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| err("expected KEY=VALUE, e.g. simulation.end_time=0.5".into()))?;
    let path = parse_path(key.trim()).ok_or_else(|| {
        err(format!(
            "`{key}` is not a key path like simulation.end_time or fluid[0].min"
        ))
    })?;
    let value = value.trim();
    let value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => t.remove("v").expect("parsed"),
        Err(_) => toml::Value::String(value.to_string()),
    };
    let mut cur = table;
    let segs = &path.0;
    for (n, seg) in segs.iter().enumerate() {
        let last = n + 1 == segs.len();
        match seg {
            Seg::Key(k) if last => {
                cur.insert(k.clone(), value);
                return Ok(path.to_string());
            }
            Seg::Key(k) => {
                let entry = cur
                    .entry(k.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                match (entry, &segs[n + 1]) {
                    (toml::Value::Array(a), Seg::Index(i)) => {
                        let len = a.len();
                        let Some(toml::Value::Table(t)) = a.get_mut(*i) else {
                            return Err(err(format!(
                                "`{k}` has {len} entries, so [{i}] does not exist"
                            )));
                        };
                        if n + 2 == segs.len() {
                            return Err(err(
                                "cannot replace a whole table entry; set one of its keys".into(),
                            ));
                        }
                        cur = t;
                    }
                    (toml::Value::Table(t), Seg::Key(_)) => cur = t,
                    _ => return Err(err(format!("`{k}` is not a table here"))),
                }
            }
            Seg::Index(_) => continue,
        }
    }
    Err(err("empty key".into()))
}

/// Every rule the schema cannot express; returns (key path, what is allowed), first problem first.
fn validate(s: &Scene, name: &str) -> Vec<(String, String)> {
    let mut errs = Vec::new();
    let mut check = |ok: bool, path: String, msg: &str| {
        if !ok {
            errs.push((path, msg.to_string()));
        }
    };
    check(
        !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            && !name.starts_with('.'),
        "name".into(),
        "must be a non-empty folder name of letters, digits, '-', '_' and '.'",
    );
    if let Some((key, msg)) = s.surface.problem() {
        check(false, format!("surface.{key}"), &msg);
    }
    let pv = &s.preview;
    check(
        (16..=8192).contains(&pv.width) && (16..=8192).contains(&pv.height),
        "preview.width".into(),
        "width and height must be between 16 and 8192 pixels",
    );
    check(
        pv.speed_max.is_finite() && pv.speed_max >= 0.0,
        "preview.speed_max".into(),
        "must be a number ≥ 0 (m/s; 0 = automatic)",
    );
    let e = &s.export;
    check(
        e.voxel_size.is_finite() && e.voxel_size >= 0.25,
        "export.voxel_size".into(),
        "must be a number ≥ 0.25 (voxel edge in particle radii)",
    );
    check(
        e.half_width.is_finite() && (1.0..=10.0).contains(&e.half_width),
        "export.half_width".into(),
        "must be between 1 and 10 (voxels)",
    );
    check(
        e.min_density.is_finite() && (0.0..1.0).contains(&e.min_density),
        "export.min_density".into(),
        "must be in [0, 1) (water volume fraction)",
    );
    let sim = &s.simulation;
    let pos = |v: f64| v.is_finite() && v > 0.0;
    check(
        pos(sim.particle_radius),
        "simulation.particle_radius".into(),
        "must be a finite number > 0 (metres)",
    );
    check(
        sim.support_factor.is_finite() && (2.0..=8.0).contains(&sim.support_factor),
        "simulation.support_factor".into(),
        "must be between 2 and 8 (kernel support in particle radii; 4 is standard)",
    );
    check(
        pos(sim.rest_density),
        "simulation.rest_density".into(),
        "must be a finite number > 0 (kg/m³)",
    );
    check(
        sim.gravity.iter().all(|g| g.is_finite()),
        "simulation.gravity".into(),
        "must be three finite numbers (m/s²)",
    );
    check(
        sim.viscosity.is_finite() && sim.viscosity >= 0.0,
        "simulation.viscosity".into(),
        "must be a finite number ≥ 0 (m²/s)",
    );
    check(
        sim.xsph.is_finite() && (0.0..=1.0).contains(&sim.xsph),
        "simulation.xsph".into(),
        "must be in [0, 1] (XSPH smoothing coefficient; 0 = off)",
    );
    check(
        sim.transfer_coefficient.is_finite() && sim.transfer_coefficient >= -sim.viscosity,
        "simulation.transfer_coefficient".into(),
        "must be a finite number ≥ −viscosity (micropolar ν_t; the paper uses 0.5)",
    );
    check(
        pos(sim.microinertia),
        "simulation.microinertia".into(),
        "must be a finite number > 0 (micropolar Θ; the paper uses 2)",
    );
    check(
        sim.rotational_viscosity.is_finite() && sim.rotational_viscosity >= 0.0,
        "simulation.rotational_viscosity".into(),
        "must be a finite number ≥ 0 (micropolar ζ)",
    );
    check(
        sim.confinement.is_finite() && sim.confinement >= 0.0,
        "simulation.confinement".into(),
        "must be a finite number ≥ 0 (vorticity confinement ε, m/s; the paper uses 0.5)",
    );
    check(
        pos(sim.end_time),
        "simulation.end_time".into(),
        "must be a finite number > 0 (seconds)",
    );
    check(
        pos(sim.fps) && sim.fps <= 10000.0,
        "simulation.fps".into(),
        "must be a finite number in (0, 10000]",
    );
    check(
        pos(sim.cfl) && sim.cfl <= 1.0,
        "simulation.cfl".into(),
        "must be in (0, 1]",
    );
    check(
        pos(sim.dt_min),
        "simulation.dt_min".into(),
        "must be a finite number > 0 (seconds)",
    );
    check(
        pos(sim.dt_max) && sim.dt_max >= sim.dt_min,
        "simulation.dt_max".into(),
        "must be finite and ≥ dt_min",
    );
    check(
        pos(sim.density_tolerance_pct),
        "simulation.density_tolerance_pct".into(),
        "must be a finite number > 0 (percent)",
    );
    check(
        pos(sim.divergence_tolerance_pct),
        "simulation.divergence_tolerance_pct".into(),
        "must be a finite number > 0 (percent)",
    );
    check(
        sim.max_iterations >= 1 && sim.min_iterations <= sim.max_iterations,
        "simulation.max_iterations".into(),
        "must be ≥ 1 and ≥ min_iterations",
    );
    check(
        sim.divergence_max_iterations >= 1
            && sim.divergence_min_iterations <= sim.divergence_max_iterations,
        "simulation.divergence_max_iterations".into(),
        "must be ≥ 1 and ≥ divergence_min_iterations",
    );
    check(
        pos(sim.speed_of_sound),
        "simulation.speed_of_sound".into(),
        "must be a finite number > 0 (m/s)",
    );
    check(
        sim.tait_gamma.is_finite() && sim.tait_gamma >= 1.0,
        "simulation.tait_gamma".into(),
        "must be a finite number ≥ 1",
    );

    let c = &s.container;
    let finite = |v: &[f64; 3]| v.iter().all(|x| x.is_finite());
    let box_ok =
        |b: &BoxSpec| finite(&b.min) && finite(&b.max) && (0..3).all(|a| b.min[a] < b.max[a]);
    check(
        box_ok(c),
        "container.max".into(),
        "container min and max must be finite with min < max on every axis",
    );
    let inside =
        |min: &[f64; 3], max: &[f64; 3]| (0..3).all(|a| min[a] >= c.min[a] && max[a] <= c.max[a]);
    check(
        !s.fluid.is_empty(),
        "fluid".into(),
        "the scene has no fluid: add at least one [[fluid]] block with min and max",
    );
    let d = 2.0 * sim.particle_radius;
    for (i, f) in s.fluid.iter().enumerate() {
        check(
            finite(&f.velocity),
            format!("fluid[{i}].velocity"),
            "must be three finite numbers (m/s)",
        );
        if let Some(m) = f.as_mesh() {
            check(
                f.min.is_none() && f.max.is_none(),
                format!("fluid[{i}].mesh"),
                "a fluid block is either a box (min and max) or a mesh, not both",
            );
            for (key, msg) in placement_problems(&m) {
                check(false, format!("fluid[{i}].{key}"), &msg);
            }
            continue;
        }
        for key in [
            ("translate", f.translate.is_some()),
            ("rotate", f.rotate.is_some()),
            ("scale", f.scale.is_some()),
        ]
        .iter()
        .filter(|k| k.1)
        .map(|k| k.0)
        {
            check(
                false,
                format!("fluid[{i}].{key}"),
                "only a mesh fluid block (with `mesh`) is placed; a box block has min and max",
            );
        }
        let Some(b) = f.as_box() else {
            check(
                false,
                format!("fluid[{i}]"),
                "a fluid block needs min and max (a box) or mesh (the inside of a closed OBJ mesh)",
            );
            continue;
        };
        check(
            box_ok(&b),
            format!("fluid[{i}].max"),
            "fluid min and max must be finite with min < max on every axis",
        );
        check(
            inside(&b.min, &b.max),
            format!("fluid[{i}].min"),
            "the fluid block must lie inside the container",
        );
        if box_ok(&b) && pos(sim.particle_radius) {
            check(
                (0..3).all(|a| sampling::lattice_count(b.max[a] - b.min[a], d) >= 1),
                format!("fluid[{i}].max"),
                "the block is too thin to hold one particle: each side must be at least 1.5 particle diameters",
            );
        }
    }
    let boxes: Vec<(usize, BoxSpec)> = (s.fluid.iter().enumerate())
        .filter_map(|(i, f)| Some((i, f.as_box()?)))
        .collect();
    for (n, (i, a)) in boxes.iter().enumerate() {
        for (j, b) in boxes.iter().skip(n + 1) {
            let overlap = (0..3).all(|k| a.min[k] < b.max[k] && b.min[k] < a.max[k]);
            check(
                !overlap,
                format!("fluid[{j}].min"),
                &format!("fluid blocks {i} and {j} overlap; blocks must be disjoint"),
            );
        }
    }
    for (i, m) in s.boundaries.iter().enumerate() {
        for (key, msg) in placement_problems(m) {
            check(false, format!("boundaries[{i}].{key}"), &msg);
        }
    }
    for (i, o) in s.obstacle.iter().enumerate() {
        check(
            box_ok(o),
            format!("obstacle[{i}].max"),
            "obstacle min and max must be finite with min < max on every axis",
        );
        check(
            inside(&o.min, &o.max),
            format!("obstacle[{i}].min"),
            "the obstacle must lie inside the container",
        );
    }
    for (i, b) in s.rigid_bodies.iter().enumerate() {
        let key = |k: &str| format!("rigid_bodies[{i}].{k}");
        check(
            b.cuboid.is_some() != b.mesh.is_some(),
            key("box"),
            "a body needs exactly one of box = { min, max } or mesh = \"file.obj\"",
        );
        if b.cuboid.is_some() {
            check(
                b.translate == [0.0; 3] && b.scale == schema::Scale::Uniform(1.0),
                key("translate"),
                "translate and scale are for mesh bodies; a box body is placed by its box",
            );
        }
        check(
            finite(&b.translate) && b.scale.axes().iter().all(|s| s.is_finite() && *s > 0.0),
            key("scale"),
            "translate must be three finite numbers (m), scale one or three positive numbers",
        );
        if let Some(c) = &b.cuboid {
            check(
                box_ok(c),
                key("box"),
                "box min and max must be finite with min < max on every axis",
            );
            if box_ok(c) && pos(sim.particle_radius) {
                check(
                    (0..3).all(|a| c.max[a] - c.min[a] >= 4.0 * sim.particle_radius),
                    key("box"),
                    "the body must be at least two particle diameters (4 r) along every axis",
                );
                check(
                    inside(&c.min, &c.max),
                    key("box"),
                    "the body's box must lie inside the container",
                );
            }
        }
        check(
            finite(&b.rotate),
            key("rotate"),
            "must be three finite angles (degrees)",
        );
        check(
            finite(&b.velocity),
            key("velocity"),
            "must be three finite numbers (m/s)",
        );
        check(
            finite(&b.angular_velocity),
            key("angular_velocity"),
            "must be three finite numbers (rad/s)",
        );
        check(
            b.friction.is_finite() && b.friction >= 0.0,
            key("friction"),
            "must be a number ≥ 0",
        );
        check(
            b.centre_of_mass.is_none_or(|c| finite(&c)),
            key("centre_of_mass"),
            "must be three finite numbers (m, body frame)",
        );
        if b.kinematic {
            check(
                b.density.is_none() && b.mass.is_none() && b.centre_of_mass.is_none(),
                key("density"),
                "a kinematic body takes no density, mass or centre of mass (it is moved by its script)",
            );
            check(
                b.start.is_finite() && b.end.is_finite() && b.start < b.end,
                key("end"),
                "start and end must be finite times with start < end (s)",
            );
        } else {
            check(
                b.density.is_some() != b.mass.is_some(),
                key("density"),
                "a dynamic body needs exactly one of density (kg/m³) or mass (kg)",
            );
            check(
                b.density.or(b.mass).is_none_or(pos),
                key(if b.density.is_some() {
                    "density"
                } else {
                    "mass"
                }),
                "must be a positive number",
            );
        }
        if let Some(n) = &b.name {
            check(
                !n.is_empty()
                    && n.chars()
                        .all(|c| c.is_ascii_alphanumeric() || "-_".contains(c)),
                key("name"),
                "must be a non-empty name of letters, digits, '-' and '_'",
            );
        }
    }
    for (i, h) in s.hemisphere.iter().enumerate() {
        check(
            pos(h.radius),
            format!("hemisphere[{i}].radius"),
            "must be a finite number > 0 (metres)",
        );
        check(
            finite(&h.center)
                && h.radius.is_finite()
                && inside(
                    &[h.center[0] - h.radius, h.center[1], h.center[2] - h.radius],
                    &[h.center[0] + h.radius, h.center[1] + h.radius, h.center[2] + h.radius],
                ),
            format!("hemisphere[{i}].center"),
            "the hemisphere (base centre, dome up to center + radius) must lie inside the container",
        );
    }
    if pos(sim.particle_radius) && box_ok(c) {
        let cells: f64 = (0..3)
            .map(|a| {
                (c.max[a] - c.min[a]) / (sim.particle_radius * sim.support_factor.max(2.0)) + 3.0
            })
            .product();
        check(
            cells < 2e8,
            "simulation.particle_radius".into(),
            "too small for this container: the neighbour grid would exceed 2·10⁸ cells",
        );
    }
    errs
}

/// What is wrong with a mesh's file name and placement: (key, what is allowed).
fn placement_problems(m: &MeshBoundary) -> Vec<(&'static str, String)> {
    let mut out = Vec::new();
    if m.mesh.trim().is_empty() {
        out.push((
            "mesh",
            "must name an OBJ file (relative to the scene file's folder)".into(),
        ));
    }
    if !m.translate.iter().all(|x| x.is_finite()) {
        out.push(("translate", "must be three finite numbers (m)".into()));
    }
    if !m.rotate.iter().all(|x| x.is_finite()) {
        out.push((
            "rotate",
            "must be three finite numbers (degrees about x, then y, then z)".into(),
        ));
    }
    if !m.scale.axes().iter().all(|x| x.is_finite() && *x > 0.0) {
        out.push((
            "scale",
            "must be a number > 0 or three numbers > 0 (mirroring is not allowed)".into(),
        ));
    }
    out
}

impl LoadedScene {
    /// An error about the key at `path` (e.g. `boundaries[0].mesh`), pointing at its line in the file.
    pub fn error_at(&self, path: &str, message: String) -> SceneError {
        let fname = self.file.display().to_string();
        let span = parse_path(path).and_then(|segs| locate(&self.source, &segs.0));
        match span {
            Some(s) => {
                let (line, column) = line_col(&self.source, s.start);
                SceneError::At {
                    file: fname,
                    line,
                    column,
                    message: format!("{path}: {message}"),
                }
            }
            None => SceneError::File {
                file: fname,
                message: format!("{path}: {message}"),
            },
        }
    }

    /// Settings that are valid but known to misbehave, each as one sentence naming the key, for
    /// `hysph check`, `simulate` and `run` to print before they start.
    pub fn warnings(&self) -> Vec<String> {
        use crate::sph::forces::{micropolar::Form, TurbulenceKind};
        let s = &self.scene.simulation;
        let mut w = Vec::new();
        if s.turbulence == TurbulenceKind::Micropolar
            && s.micropolar_form == Form::Paper
            && s.transfer_coefficient + s.viscosity > 0.0
        {
            w.push(format!(
                "{}: simulation.turbulence = \"micropolar\" with micropolar_form = \"paper\" and \
                 transfer_coefficient = {} adds energy: the paper's Eqs. 27-28 are not dissipative (in our \
                 baffle and hemisphere dam breaks the total energy rose to 1.8 and 2.5 times its start \
                 within 0.6 s and 1 s; docs/turbulence.md, \"Energy\"); \
                 micropolar_form = \"conservative\" keeps energy and angular momentum but acts as a \
                 viscosity of ν + ν_t",
                self.file.display(),
                s.transfer_coefficient
            ));
        }
        w
    }

    /// The scene with every default written out, as TOML, headed by the tool version.
    pub fn resolved_toml(&self) -> String {
        let mut scene = self.scene.clone();
        scene.name = Some(self.name.clone());
        format!(
            "# Resolved by hysph {} from {}: every default filled in.\n{}",
            env!("CARGO_PKG_VERSION"),
            self.file.display(),
            toml::to_string(&scene).expect("scene serialises")
        )
    }

    /// Solver settings in the solver's units.
    pub fn sim_config(&self) -> SimConfig {
        let s = &self.scene.simulation;
        let v = |a: [f64; 3]| Vec3A::new(a[0] as f32, a[1] as f32, a[2] as f32);
        SimConfig {
            solver: s.solver,
            particle_radius: s.particle_radius as f32,
            support: (s.support_factor * s.particle_radius) as f32,
            rest_density: s.rest_density as f32,
            gravity: v(s.gravity),
            viscosity: s.viscosity as f32,
            xsph: s.xsph as f32,
            turbulence: crate::sph::forces::Turbulence {
                kind: s.turbulence,
                micropolar: crate::sph::forces::micropolar::Parameters {
                    form: s.micropolar_form,
                    transfer: s.transfer_coefficient as f32,
                    microinertia: s.microinertia as f32,
                    rotational_viscosity: s.rotational_viscosity as f32,
                },
                confinement: s.confinement as f32,
            },
            cfl: s.cfl as f32,
            dt_min: s.dt_min as f32,
            dt_max: s.dt_max as f32,
            time_step: s.time_step,
            tolerances: Tolerances {
                density: (s.density_tolerance_pct / 100.0) as f32,
                divergence: (s.divergence_tolerance_pct / 100.0) as f32,
                min_iterations: s.min_iterations,
                max_iterations: s.max_iterations,
                divergence_min_iterations: s.divergence_min_iterations,
                divergence_max_iterations: s.divergence_max_iterations,
                warm_start: s.warm_start,
            },
            sort_interval: s.sort_interval,
            domain_min: v(self.scene.container.min),
            domain_max: v(self.scene.container.max),
            wcsph_speed_of_sound: s.speed_of_sound as f32,
            wcsph_gamma: s.tait_gamma as f32,
        }
    }

    /// Samples the scene's particles (the import stage's work), reading and sampling its meshes; with
    /// `cache`, mesh samples are taken from and stored in that folder. Also returns how each mesh boundary
    /// was sampled.
    pub fn prepare_in(
        &self,
        cache: Option<&Path>,
    ) -> Result<(Prepared, Vec<geometry::SampleReport>), SceneError> {
        sampling::prepare(self, cache)
    }

    /// [`Self::prepare_in`] without a cache. Panics on a mesh that cannot be used (the CLI's stages report
    /// it as an error instead).
    pub fn prepare(&self) -> Prepared {
        self.prepare_in(None).unwrap_or_else(|e| panic!("{e}")).0
    }

    /// The simulation at t = 0 from prepared particles (panics on a mesh body that cannot be read; the
    /// CLI's stages check the meshes first).
    pub fn build_from(&self, p: Prepared) -> crate::sph::Simulation {
        self.build_with(p, None).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The simulation at t = 0 from prepared particles, with its rigid bodies; mesh bodies' samples come
    /// from (and go to) `mesh_cache`.
    pub fn build_with(
        &self,
        p: Prepared,
        mesh_cache: Option<&Path>,
    ) -> Result<crate::sph::Simulation, SceneError> {
        let mut sim =
            crate::sph::Simulation::new(self.sim_config(), p.fluid_x, p.fluid_v, p.boundary);
        let rigid = match self.scene.rigid_bodies.is_empty() {
            true => None,
            false => Some(bodies::rigid_bodies(self, mesh_cache)?),
        };
        sim.set_colliders(colliders::colliders(self, rigid.as_ref())?);
        if let Some(rigid) = rigid {
            sim.add_bodies(rigid);
        }
        Ok(sim)
    }

    /// The simulation at t = 0: fluid particles, velocities and boundary particles (see [`Self::prepare`]).
    pub fn build(&self) -> crate::sph::Simulation {
        self.build_from(self.prepare())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_parse() {
        assert_eq!(
            parse_path("fluid[1].min").unwrap().to_string(),
            "fluid[1].min"
        );
        assert_eq!(
            parse_path("fluid.1.min").unwrap().to_string(),
            "fluid[1].min"
        );
        assert!(parse_path("").is_none());
        assert!(parse_path("a[x]").is_none());
    }

    #[test]
    fn line_and_column() {
        assert_eq!(line_col("a\nbc = 1\n", 2), (2, 1));
        assert_eq!(line_col("a\nbc = 1\n", 5), (2, 4));
    }
}
