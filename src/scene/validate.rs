//! Every rule the schema cannot express, section by section, each problem as (key path, what is allowed);
//! and the warnings about settings that are valid but known to misbehave.

use super::loaded::LoadedScene;
use super::sampling;
use super::schema::{
    BoxSpec, ExportSettings, MeshBoundary, PaddleKind, Scale, Scene, SimulationSettings, WaveSpec,
};

/// The problems found so far, in the order they were checked.
struct Checks(Vec<(String, String)>);

impl Checks {
    /// Records `msg` for `path` unless `ok`.
    fn check(&mut self, ok: bool, path: String, msg: &str) {
        if !ok {
            self.0.push((path, msg.to_string()));
        }
    }
}

/// A finite number > 0.
fn pos(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// Three finite numbers.
fn finite(v: &[f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// A finite box with min < max on every axis.
fn box_ok(b: &BoxSpec) -> bool {
    finite(&b.min) && finite(&b.max) && (0..3).all(|a| b.min[a] < b.max[a])
}

/// Whether `[min, max]` lies inside the container `c`.
fn in_container(c: &BoxSpec, min: &[f64; 3], max: &[f64; 3]) -> bool {
    (0..3).all(|a| min[a] >= c.min[a] && max[a] <= c.max[a])
}

/// The corner of `[min, max]` that leaves the container `c` (`min` or `max`), for the key of the error, and
/// what is allowed: the container's corners.
fn outside(c: &BoxSpec, min: &[f64; 3], what: &str) -> (&'static str, String) {
    let corner = if (0..3).all(|a| min[a] >= c.min[a]) {
        "max"
    } else {
        "min"
    };
    let message = format!(
        "the {what} must lie inside the container, min = {:?}, max = {:?}",
        c.min, c.max
    );
    (corner, message)
}

/// Every rule the schema cannot express; returns (key path, what is allowed), first problem first.
pub(super) fn validate(s: &Scene, name: &str) -> Vec<(String, String)> {
    let mut out = Checks(Vec::new());
    self::name(&mut out, name);
    surface(&mut out, &s.surface);
    whitewater(&mut out, s.whitewater.as_ref());
    preview(&mut out, s);
    export(&mut out, &s.export);
    simulation(&mut out, &s.simulation);
    settle(&mut out, &s.settle);
    container(&mut out, &s.container);
    fluid(&mut out, s);
    boundaries(&mut out, &s.boundaries);
    obstacles(&mut out, s);
    rigid_bodies(&mut out, s);
    hemispheres(&mut out, s);
    wave_makers(&mut out, s);
    beaches(&mut out, s);
    relaxation_zones(&mut out, s);
    guide(&mut out, s);
    grid(&mut out, s);
    ocean(&mut out, s);
    out.0
}

/// `[[wave_maker]]`: a paddle box in the container, a level between the floor and the top, a regular or
/// JONSWAP wave that does not break (Miche: H/L < 0.142 tanh kd) and that SPH can carry (at least 5
/// particle spacings per height; Hs for JONSWAP), and a stroke that keeps the paddle in the container.
fn wave_makers(out: &mut Checks, s: &Scene) {
    let c = &s.container;
    let d = 2.0 * s.simulation.particle_radius;
    for (k, w) in s.wave_maker.iter().enumerate() {
        let key = |f: &str| format!("wave_maker[{k}].{f}");
        let b = &w.cuboid;
        out.check(
            box_ok(b) && in_container(c, &b.min, &b.max),
            key("box"),
            "must be a box with min < max inside the container",
        );
        out.check(
            w.level.is_finite() && w.level > c.min[1] && w.level < c.max[1],
            key("level"),
            &format!(
                "must be above the container floor ({}) and below its top ({})",
                c.min[1], c.max[1]
            ),
        );
        out.check(
            w.ramp.is_finite() && w.ramp >= 0.0,
            key("ramp"),
            "must be ≥ 0 s",
        );
        out.check(
            w.start.is_finite(),
            key("start"),
            "must be a finite time, s",
        );
        out.check(
            !w.second_order,
            key("second_order"),
            "Madsen's second-order correction is not implemented; leave it false",
        );
        let depth = w.level - c.min[1];
        if matches!(w.wave, WaveSpec::Still | WaveSpec::Ocean) {
            out.check(
                false,
                key("wave.type"),
                "a paddle makes \"regular\" or \"jonswap\" waves (\"still\" and \"ocean\" \
                 are relaxation-zone targets)",
            );
            continue;
        }
        let before = out.0.len();
        wave(out, &key("wave"), &w.wave, depth, d);
        if out.0.len() > before || !pos(depth) {
            continue;
        }
        if !box_ok(b) {
            continue;
        }
        let Some(signal) = super::bodies::wave_maker_signal(s, k) else {
            continue;
        };
        let (axis, _) = w.direction.axis_sign();
        // A flap's top moves by the stroke × its height over the lever (the stroke is at the level).
        let reach = match w.kind {
            PaddleKind::Piston => signal.bound(),
            PaddleKind::Flap => signal.bound() * (b.max[1] - c.min[1]) / depth,
        };
        out.check(
            b.min[axis] - reach >= c.min[axis] && b.max[axis] + reach <= c.max[axis],
            key("box"),
            &format!(
                "the paddle's stroke reaches ±{reach:.4} m along the wave direction, which takes it out \
                 of the container; move it in or lower the wave"
            ),
        );
    }
}

/// `[[beach]]`: a slope in (0, 1], the toe inside the container along the rising axis, a top above the
/// floor and not above the container's top.
fn beaches(out: &mut Checks, s: &Scene) {
    let c = &s.container;
    for (k, b) in s.beach.iter().enumerate() {
        let key = |f: &str| format!("beach[{k}].{f}");
        out.check(
            b.slope.is_finite() && b.slope > 0.0 && b.slope <= 1.0,
            key("slope"),
            "must be > 0 and ≤ 1 (rise over run)",
        );
        let (axis, _) = b.rising.axis_sign();
        out.check(
            b.toe.is_finite() && b.toe > c.min[axis] && b.toe < c.max[axis],
            key("toe"),
            &format!(
                "must lie inside the container along {} ({} .. {})",
                ["x", "y", "z"][axis],
                c.min[axis],
                c.max[axis]
            ),
        );
        if let Some(top) = b.top {
            out.check(
                top.is_finite() && top > c.min[1] && top <= c.max[1],
                key("top"),
                "must be above the container floor and not above its top",
            );
        }
    }
}

/// The cache folder name (`name`, or the file stem).
fn name(out: &mut Checks, name: &str) {
    out.check(
        !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
            && !name.starts_with('.'),
        "name".into(),
        "must be a non-empty folder name of letters, digits, '-', '_' and '.'",
    );
}

/// `[whitewater]`: thresholds [min, max] with 0 ≤ min < max, a lifetime > 0, a cap ≥ 1 (the stage's own rules).
fn whitewater(out: &mut Checks, w: Option<&crate::whitewater::Settings>) {
    if let Some((key, msg)) = w.and_then(|w| w.problem()) {
        out.check(false, format!("whitewater.{key}"), &msg);
    }
}

/// `[surface]`: the surface reconstruction's own rules.
fn surface(out: &mut Checks, surface: &crate::surface::Parameters) {
    if let Some((key, msg)) = surface.problem() {
        out.check(false, format!("surface.{key}"), &msg);
    }
}

/// The float properties the scene's frames carry besides x y z vx vy vz: `density`, and those of its force
/// units (crate::sph::forces::Force::frame_properties).
pub fn frame_properties(s: &Scene) -> Vec<&'static str> {
    use crate::sph::forces::{guide, micropolar, TurbulenceKind, VORTICITY};
    let mut names = vec!["density"];
    match s.simulation.turbulence {
        TurbulenceKind::Micropolar => {
            names.extend(micropolar::OMEGA.into_iter().chain([VORTICITY]))
        }
        TurbulenceKind::VorticityConfinement => names.push(VORTICITY),
        TurbulenceKind::None => {}
    }
    if s.guide.is_some() {
        names.push(guide::WEIGHT);
    }
    names
}

/// `[preview]`: image size and colour scale, and a `color_by` the frames carry with its range.
fn preview(out: &mut Checks, s: &Scene) {
    let pv = &s.preview;
    if let Some(p) = pv.property() {
        let names = frame_properties(s);
        out.check(
            names.contains(&p),
            "preview.color_by".into(),
            &format!(
                "\"{p}\" is not a property of this scene's frames: allowed are \"speed\", \"{}\"",
                names.join("\", \"")
            ),
        );
        match pv.range {
            Some([lo, hi]) => out.check(
                lo.is_finite() && hi.is_finite() && lo < hi,
                "preview.range".into(),
                "must be two finite numbers [low, high] with low < high",
            ),
            None => out.check(
                p == crate::sph::forces::guide::WEIGHT,
                "preview.range".into(),
                &format!(
                    "colouring by \"{p}\" needs the values at the colour bar's ends, [low, high]"
                ),
            ),
        }
    }
    out.check(
        (16..=8192).contains(&pv.width) && (16..=8192).contains(&pv.height),
        "preview.width".into(),
        "width and height must be between 16 and 8192 pixels",
    );
    out.check(
        pv.speed_max.is_finite() && pv.speed_max >= 0.0,
        "preview.speed_max".into(),
        "must be a number ≥ 0 (m/s; 0 = automatic)",
    );
}

/// `[export]`: the `vdb` stage's voxels, band and density cut.
fn export(out: &mut Checks, e: &ExportSettings) {
    out.check(
        e.voxel_size.is_finite() && e.voxel_size >= 0.25,
        "export.voxel_size".into(),
        "must be a number ≥ 0.25 (voxel edge in particle radii)",
    );
    out.check(
        e.half_width.is_finite() && (1.0..=10.0).contains(&e.half_width),
        "export.half_width".into(),
        "must be between 1 and 10 (voxels)",
    );
    out.check(
        e.min_density.is_finite() && (0.0..1.0).contains(&e.min_density),
        "export.min_density".into(),
        "must be in [0, 1) (water volume fraction)",
    );
}

/// `[settle]`: a tolerance in (0, 0.1] m/s and a time limit in (0, 60] simulated seconds.
fn settle(out: &mut Checks, st: &super::schema::SettleSettings) {
    out.check(
        st.tolerance.is_finite() && st.tolerance > 0.0 && st.tolerance <= 0.1,
        "settle.tolerance".into(),
        "must be in (0, 0.1] (m/s: the centre of mass's sinking speed at rest)",
    );
    out.check(
        st.time_limit.is_finite() && st.time_limit > 0.0 && st.time_limit <= 60.0,
        "settle.time_limit".into(),
        "must be in (0, 60] (simulated seconds)",
    );
}

/// `[simulation]`: radius, kernel, material, time stepping and the pressure solve.
fn simulation(out: &mut Checks, sim: &SimulationSettings) {
    out.check(
        pos(sim.particle_radius),
        "simulation.particle_radius".into(),
        "must be a finite number > 0 (metres)",
    );
    out.check(
        sim.support_factor.is_finite() && (2.0..=8.0).contains(&sim.support_factor),
        "simulation.support_factor".into(),
        "must be between 2 and 8 (kernel support in particle radii; 4 is standard)",
    );
    out.check(
        sim.wall_spacing.is_finite() && (0.25..=1.0).contains(&sim.wall_spacing),
        "simulation.wall_spacing".into(),
        "must be between 0.25 and 1 (the walls' sample spacing over the fluid spacing 2r; 1, the default, \
         is the fluid lattice)",
    );
    out.check(
        pos(sim.rest_density),
        "simulation.rest_density".into(),
        "must be a finite number > 0 (kg/m³)",
    );
    out.check(
        sim.gravity.iter().all(|g| g.is_finite()),
        "simulation.gravity".into(),
        "must be three finite numbers (m/s²)",
    );
    out.check(
        sim.viscosity.is_finite() && sim.viscosity >= 0.0,
        "simulation.viscosity".into(),
        "must be a finite number ≥ 0 (m²/s)",
    );
    out.check(
        sim.xsph.is_finite() && (0.0..=1.0).contains(&sim.xsph),
        "simulation.xsph".into(),
        "must be in [0, 1] (XSPH smoothing coefficient; 0 = off)",
    );
    out.check(
        sim.transfer_coefficient.is_finite() && sim.transfer_coefficient >= -sim.viscosity,
        "simulation.transfer_coefficient".into(),
        "must be a finite number ≥ −viscosity (micropolar ν_t; the paper uses 0.5)",
    );
    out.check(
        pos(sim.microinertia),
        "simulation.microinertia".into(),
        "must be a finite number > 0 (micropolar Θ; the paper uses 2)",
    );
    out.check(
        sim.rotational_viscosity.is_finite() && sim.rotational_viscosity >= 0.0,
        "simulation.rotational_viscosity".into(),
        "must be a finite number ≥ 0 (micropolar ζ)",
    );
    out.check(
        pos(sim.omega_smoothing_time),
        "simulation.omega_smoothing_time".into(),
        "must be a finite number > 0 (s; the smoothed micropolar form's τ_ω, default 0.002)",
    );
    out.check(
        sim.confinement.is_finite() && sim.confinement >= 0.0,
        "simulation.confinement".into(),
        "must be a finite number ≥ 0 (vorticity confinement ε, m/s; the paper uses 0.5)",
    );
    out.check(
        pos(sim.end_time),
        "simulation.end_time".into(),
        "must be a finite number > 0 (seconds)",
    );
    out.check(
        pos(sim.fps) && sim.fps <= 10000.0,
        "simulation.fps".into(),
        "must be a finite number in (0, 10000]",
    );
    out.check(
        pos(sim.cfl) && sim.cfl <= 1.0,
        "simulation.cfl".into(),
        "must be in (0, 1]",
    );
    out.check(
        pos(sim.dt_min),
        "simulation.dt_min".into(),
        "must be a finite number > 0 (seconds)",
    );
    out.check(
        pos(sim.dt_max) && sim.dt_max >= sim.dt_min,
        "simulation.dt_max".into(),
        "must be finite and ≥ dt_min",
    );
    out.check(
        pos(sim.density_tolerance_pct),
        "simulation.density_tolerance_pct".into(),
        "must be a finite number > 0 (percent)",
    );
    out.check(
        pos(sim.divergence_tolerance_pct),
        "simulation.divergence_tolerance_pct".into(),
        "must be a finite number > 0 (percent)",
    );
    out.check(
        sim.max_iterations >= 1 && sim.min_iterations <= sim.max_iterations,
        "simulation.max_iterations".into(),
        "must be ≥ 1 and ≥ min_iterations",
    );
    out.check(
        sim.divergence_max_iterations >= 1
            && sim.divergence_min_iterations <= sim.divergence_max_iterations,
        "simulation.divergence_max_iterations".into(),
        "must be ≥ 1 and ≥ divergence_min_iterations",
    );
    out.check(
        pos(sim.speed_of_sound),
        "simulation.speed_of_sound".into(),
        "must be a finite number > 0 (m/s)",
    );
    out.check(
        sim.tait_gamma.is_finite() && sim.tait_gamma >= 1.0,
        "simulation.tait_gamma".into(),
        "must be a finite number ≥ 1",
    );
}

/// `[container]`: a box.
fn container(out: &mut Checks, c: &BoxSpec) {
    out.check(
        box_ok(c),
        "container.max".into(),
        "container min and max must be finite with min < max on every axis",
    );
}

/// `[[fluid]]`: at least one block; each a box inside the container thick enough for a particle, or a
/// placed mesh; the boxes disjoint.
fn fluid(out: &mut Checks, s: &Scene) {
    let sim = &s.simulation;
    out.check(
        !s.fluid.is_empty(),
        "fluid".into(),
        "the scene has no fluid: add at least one [[fluid]] block with min and max",
    );
    let d = 2.0 * sim.particle_radius;
    for (i, f) in s.fluid.iter().enumerate() {
        out.check(
            finite(&f.velocity),
            format!("fluid[{i}].velocity"),
            "must be three finite numbers (m/s)",
        );
        if let Some(m) = f.as_mesh() {
            out.check(
                f.min.is_none() && f.max.is_none(),
                format!("fluid[{i}].mesh"),
                "a fluid block is either a box (min and max) or a mesh, not both",
            );
            for (key, msg) in placement_problems(&m) {
                out.check(false, format!("fluid[{i}].{key}"), &msg);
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
            out.check(
                false,
                format!("fluid[{i}].{key}"),
                "only a mesh fluid block (with `mesh`) is placed; a box block has min and max",
            );
        }
        let Some(b) = f.as_box() else {
            out.check(
                false,
                format!("fluid[{i}]"),
                "a fluid block needs min and max (a box) or mesh (the inside of a closed OBJ mesh)",
            );
            continue;
        };
        out.check(
            box_ok(&b),
            format!("fluid[{i}].max"),
            "fluid min and max must be finite with min < max on every axis",
        );
        let (corner, message) = outside(&s.container, &b.min, "fluid block");
        out.check(
            in_container(&s.container, &b.min, &b.max),
            format!("fluid[{i}].{corner}"),
            &message,
        );
        if box_ok(&b) && pos(sim.particle_radius) {
            out.check(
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
            out.check(
                !overlap,
                format!("fluid[{j}].min"),
                &format!("fluid blocks {i} and {j} overlap; blocks must be disjoint"),
            );
        }
    }
}

/// `[[boundaries]]`: each mesh's file and placement.
fn boundaries(out: &mut Checks, boundaries: &[MeshBoundary]) {
    for (i, m) in boundaries.iter().enumerate() {
        for (key, msg) in placement_problems(m) {
            out.check(false, format!("boundaries[{i}].{key}"), &msg);
        }
    }
}

/// `[[obstacle]]`: boxes inside the container.
fn obstacles(out: &mut Checks, s: &Scene) {
    for (i, o) in s.obstacle.iter().enumerate() {
        out.check(
            box_ok(o),
            format!("obstacle[{i}].max"),
            "obstacle min and max must be finite with min < max on every axis",
        );
        let (corner, message) = outside(&s.container, &o.min, "obstacle");
        out.check(
            in_container(&s.container, &o.min, &o.max),
            format!("obstacle[{i}].{corner}"),
            &message,
        );
        // Water keeps one spacing 2r from each face; a box thinner than h − 4r lets the kernel of a
        // particle on one side reach the water on the other, and one thinner than 2r is below the
        // resolution the walls' samples and the water's lattice resolve.
        let sim = &s.simulation;
        let d = 2.0 * sim.particle_radius;
        let least = d.max((sim.support_factor - 4.0) * sim.particle_radius);
        if let Some(a) = (0..3).find(|&a| box_ok(o) && o.max[a] - o.min[a] < least - 1e-12) {
            out.check(
                false,
                format!("obstacle[{i}].max"),
                &format!(
                    "the box is {:.4} m thick along {}, thinner than {least:.4} m (one particle spacing \
                     2r, and the kernel support h less 4r); make it at least that thick or lower \
                     simulation.particle_radius",
                    o.max[a] - o.min[a],
                    ["x", "y", "z"][a]
                ),
            );
        }
    }
}

/// `[[rigid_bodies]]`: one shape, its placement, initial motion, and a density or mass (dynamic) or a
/// script (kinematic).
fn rigid_bodies(out: &mut Checks, s: &Scene) {
    let sim = &s.simulation;
    for (i, b) in s.rigid_bodies.iter().enumerate() {
        let key = |k: &str| format!("rigid_bodies[{i}].{k}");
        out.check(
            b.cuboid.is_some() != b.mesh.is_some(),
            key("box"),
            "a body needs exactly one of box = { min, max } or mesh = \"file.obj\"",
        );
        if b.cuboid.is_some() {
            out.check(
                b.translate == [0.0; 3] && b.scale == Scale::Uniform(1.0),
                key("translate"),
                "translate and scale are for mesh bodies; a box body is placed by its box",
            );
        }
        out.check(
            finite(&b.translate) && b.scale.axes().iter().all(|s| s.is_finite() && *s > 0.0),
            key("scale"),
            "translate must be three finite numbers (m), scale one or three positive numbers",
        );
        if let Some(c) = &b.cuboid {
            out.check(
                box_ok(c),
                key("box"),
                "box min and max must be finite with min < max on every axis",
            );
            if box_ok(c) && pos(sim.particle_radius) {
                out.check(
                    (0..3).all(|a| c.max[a] - c.min[a] >= 4.0 * sim.particle_radius),
                    key("box"),
                    "the body must be at least two particle diameters (4 r) along every axis",
                );
                out.check(
                    in_container(&s.container, &c.min, &c.max),
                    key("box"),
                    "the body's box must lie inside the container",
                );
            }
        }
        out.check(
            finite(&b.rotate),
            key("rotate"),
            "must be three finite angles (degrees)",
        );
        out.check(
            finite(&b.velocity),
            key("velocity"),
            "must be three finite numbers (m/s)",
        );
        out.check(
            finite(&b.angular_velocity),
            key("angular_velocity"),
            "must be three finite numbers (rad/s)",
        );
        out.check(
            b.friction.is_finite() && b.friction >= 0.0,
            key("friction"),
            "must be a number ≥ 0",
        );
        out.check(
            b.centre_of_mass.is_none_or(|c| finite(&c)),
            key("centre_of_mass"),
            "must be three finite numbers (m, body frame)",
        );
        if b.kinematic {
            out.check(
                b.density.is_none() && b.mass.is_none() && b.centre_of_mass.is_none(),
                key("density"),
                "a kinematic body takes no density, mass or centre of mass (it is moved by its script)",
            );
            out.check(
                b.start.is_finite() && b.end.is_finite() && b.start < b.end,
                key("end"),
                "start and end must be finite times with start < end (s)",
            );
        } else {
            out.check(
                b.density.is_some() != b.mass.is_some(),
                key("density"),
                "a dynamic body needs exactly one of density (kg/m³) or mass (kg)",
            );
            out.check(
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
            out.check(
                !n.is_empty()
                    && n.chars()
                        .all(|c| c.is_ascii_alphanumeric() || "-_".contains(c)),
                key("name"),
                "must be a non-empty name of letters, digits, '-' and '_'",
            );
        }
    }
}

/// `[[hemisphere]]`: domes inside the container.
fn hemispheres(out: &mut Checks, s: &Scene) {
    for (i, h) in s.hemisphere.iter().enumerate() {
        out.check(
            pos(h.radius),
            format!("hemisphere[{i}].radius"),
            "must be a finite number > 0 (metres)",
        );
        out.check(
            finite(&h.center)
                && h.radius.is_finite()
                && in_container(&s.container,
                    &[h.center[0] - h.radius, h.center[1], h.center[2] - h.radius],
                    &[h.center[0] + h.radius, h.center[1] + h.radius, h.center[2] + h.radius],
                ),
            format!("hemisphere[{i}].center"),
            "the hemisphere (base centre, dome up to center + radius) must lie inside the container",
        );
    }
}

/// A target or made wave at `path` over water `depth` deep, with particle spacing `spacing`: positive
/// heights and periods, below Miche's breaking limit H/L ≤ 0.142 tanh(kd), and at least 5 spacings per
/// height (Hs for a JONSWAP sea), the least SPH carries without the wave dying in a few periods.
fn wave(out: &mut Checks, path: &str, w: &WaveSpec, depth: f64, spacing: f64) {
    let (height, period, name) = match w {
        WaveSpec::Regular {
            height,
            period,
            phase,
        } => {
            out.check(
                phase.is_finite(),
                format!("{path}.phase"),
                "must be a finite angle, degrees",
            );
            (*height, *period, ("height", "period"))
        }
        WaveSpec::Jonswap {
            hs,
            tp,
            gamma,
            components,
            ..
        } => {
            out.check(
                gamma.is_finite() && *gamma >= 1.0,
                format!("{path}.gamma"),
                "must be a finite number ≥ 1 (1 is Pierson–Moskowitz; 3.3 the mean JONSWAP sea)",
            );
            out.check(
                *components >= 1,
                format!("{path}.components"),
                "must be at least 1 wave",
            );
            (*hs, *tp, ("hs", "tp"))
        }
        WaveSpec::Still | WaveSpec::Ocean => return,
    };
    out.check(
        pos(height),
        format!("{path}.{}", name.0),
        "must be a finite number > 0 (metres, crest to trough)",
    );
    out.check(
        pos(period),
        format!("{path}.{}", name.1),
        "must be a finite number > 0 (seconds)",
    );
    if !(pos(height) && pos(period) && pos(depth)) {
        return;
    }
    let length = crate::ocean::wavemaker::wavelength(period, depth);
    let limit = crate::ocean::wavemaker::miche_limit(period, depth);
    out.check(
        height / length <= limit,
        format!("{path}.{}", name.0),
        &format!(
            "H = {height} m over L = {length:.3} m (T = {period} s, d = {depth} m) is steeper than \
             Miche's breaking limit H/L ≤ 0.142 tanh(kd) = {limit:.4}: at most {:.4} m",
            limit * length
        ),
    );
    out.check(
        height >= 5.0 * spacing,
        format!("{path}.{}", name.0),
        &format!(
            "H = {height} m is {:.1} particle spacings (2r = {spacing} m); SPH cannot carry a wave of \
             fewer than 5 spacings per height: make it at least {} m or the particles smaller",
            height / spacing,
            5.0 * spacing
        ),
    );
}

/// `[[relaxation_zone]]`: a band inside the container, against the wall it names, at least 4 particle
/// spacings thick, over water; a wave target that SPH can carry, or the `[ocean]` at its level.
fn relaxation_zones(out: &mut Checks, s: &Scene) {
    let (c, r) = (&s.container, s.simulation.particle_radius);
    if !(box_ok(c) && pos(r)) {
        return;
    }
    for (i, z) in s.relaxation_zone.iter().enumerate() {
        let path = format!("relaxation_zone[{i}]");
        let b = &z.cuboid;
        let (axis, sign) = z.wall.axis_sign();
        let inside = box_ok(b) && in_container(c, &b.min, &b.max);
        out.check(
            inside,
            format!("{path}.box"),
            &format!(
                "the band must be a box (min < max) inside the container {:?} – {:?}",
                c.min, c.max
            ),
        );
        if !inside {
            continue;
        }
        let (face, wall) = match sign > 0.0 {
            true => (b.max[axis], c.max[axis]),
            false => (b.min[axis], c.min[axis]),
        };
        out.check(
            (face - wall).abs() <= r,
            format!("{path}.wall"),
            &format!(
                "the band must lean on the {} wall of the container (at {wall} m); its face is at {face} m",
                ["x", "y", "z"][axis]
            ),
        );
        let thickness = b.max[axis] - b.min[axis];
        out.check(
            thickness >= 8.0 * r - 1e-9,
            format!("{path}.box"),
            &format!(
                "the band is {thickness} m thick; it must be at least 4 particle spacings (8r = {} m) \
                 to blend without reflecting",
                8.0 * r
            ),
        );
        out.check(
            z.level.is_finite() && z.level > c.min[1] && z.level < c.max[1],
            format!("{path}.level"),
            "the still water level must lie between the container's floor and top (y, metres)",
        );
        out.check(
            z.ramp.is_finite() && z.ramp >= 0.0,
            format!("{path}.ramp"),
            "must be a finite number ≥ 0 (seconds)",
        );
        out.check(
            z.start.is_finite() && z.start >= 0.0,
            format!("{path}.start"),
            "must be a finite number ≥ 0 (seconds)",
        );
        if let Some(d) = z.direction {
            out.check(
                d.is_finite(),
                format!("{path}.direction"),
                "must be a finite angle (degrees from +x towards +z)",
            );
        }
        match (&z.target, &s.ocean) {
            (WaveSpec::Ocean, None) => out.check(
                false,
                format!("{path}.target.type"),
                "an \"ocean\" target needs an [ocean] section",
            ),
            (WaveSpec::Ocean, Some(o)) => out.check(
                (o.level - z.level).abs() <= 1e-9,
                format!("{path}.level"),
                &format!("must be the [ocean]'s level, {} m", o.level),
            ),
            (w, _) => wave(
                out,
                &format!("{path}.target"),
                w,
                z.level - c.min[1],
                2.0 * r,
            ),
        }
    }
}

/// `[guide]`: a target (the `[ocean]` at its level, or a wave SPH can carry over a level inside the
/// container), τ > 0, a free distance ≥ 0 smaller than the tank, a blend distance > 0, a free depth
/// within the water, and solids the scene has.
fn guide(out: &mut Checks, s: &Scene) {
    let Some(g) = &s.guide else { return };
    let (c, r) = (&s.container, s.simulation.particle_radius);
    if !(box_ok(c) && pos(r)) {
        return;
    }
    out.check(
        pos(g.tau),
        "guide.tau".into(),
        "must be a finite time > 0, seconds: the velocity relaxes towards the target at the rate w/τ",
    );
    let longest = (c.max[0] - c.min[0]).max(c.max[2] - c.min[2]);
    out.check(
        g.free_distance.is_finite() && g.free_distance >= 0.0 && g.free_distance < longest,
        "guide.free_distance".into(),
        &format!(
            "must be a distance ≥ 0 and smaller than the tank's longest side, {longest} m (metres from \
             the solids within which the water is free)"
        ),
    );
    if let Some(b) = g.blend_distance {
        out.check(
            pos(b),
            "guide.blend_distance".into(),
            "must be a distance > 0, metres (over which the weight rises from 0 to 1)",
        );
    }
    out.check(
        g.ramp.is_finite() && g.ramp >= 0.0,
        "guide.ramp".into(),
        "must be a finite number ≥ 0 (seconds)",
    );
    out.check(
        g.start.is_finite() && g.start >= 0.0,
        "guide.start".into(),
        "must be a finite number ≥ 0 (seconds)",
    );
    out.check(
        g.direction.is_finite(),
        "guide.direction".into(),
        "must be a finite angle (degrees from +x towards +z)",
    );
    if let Err((k, what)) = super::guide::select(s, g.solids.as_deref()) {
        out.check(false, format!("guide.solids[{k}]"), &what);
    }
    let Some(target) = &g.target else {
        out.check(
            false,
            "guide.target".into(),
            "a [guide] needs a target: { type = \"ocean\" } (the [ocean]'s waves), \"regular\", \
             \"jonswap\" or \"still\"",
        );
        return;
    };
    match (target, &s.ocean, g.level) {
        (WaveSpec::Ocean, None, _) => out.check(
            false,
            "guide.target.type".into(),
            "an \"ocean\" target needs an [ocean] section",
        ),
        (WaveSpec::Ocean, Some(o), Some(level)) => out.check(
            (o.level - level).abs() <= 1e-9,
            "guide.level".into(),
            &format!("must be the [ocean]'s level, {} m (or left out)", o.level),
        ),
        (_, None, None) => out.check(
            false,
            "guide.level".into(),
            "a regular, JONSWAP or still target needs the still water level y, metres",
        ),
        _ => {}
    }
    let Some(level) = super::guide::level(s, g) else {
        return;
    };
    out.check(
        level.is_finite() && level > c.min[1] && level < c.max[1],
        "guide.level".into(),
        "the still water level must lie between the container's floor and top (y, metres)",
    );
    let depth = level - c.min[1];
    if let Some(d) = g.free_depth {
        out.check(
            d.is_finite() && d >= 0.0 && d < depth,
            "guide.free_depth".into(),
            &format!("must be a depth ≥ 0 and less than the water's, {depth} m"),
        );
    }
    wave(out, "guide.target", target, depth, 2.0 * r);
}

/// The neighbour grid the radius and container make must stay below 2·10⁸ cells.
fn grid(out: &mut Checks, s: &Scene) {
    let (sim, c) = (&s.simulation, &s.container);
    if pos(sim.particle_radius) && box_ok(c) {
        let cells: f64 = (0..3)
            .map(|a| {
                (c.max[a] - c.min[a]) / (sim.particle_radius * sim.support_factor.max(2.0)) + 3.0
            })
            .product();
        out.check(
            cells < 2e8,
            "simulation.particle_radius".into(),
            "too small for this container: the neighbour grid would exceed 2·10⁸ cells",
        );
    }
}

/// `[ocean]`: the spectrum's numbers, a power-of-two grid, a tile and extent no smaller than the tank
/// ([`super::ocean::problems`]).
fn ocean(out: &mut Checks, s: &Scene) {
    for (key, msg) in super::ocean::problems(s) {
        out.check(false, key, &msg);
    }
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
    /// Settings that are valid but known to misbehave, each as one sentence naming the key, for
    /// `hysph check`, `sim` and `run` to print before they start.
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
                 12K, baffle and hemisphere dam breaks the total energy rose 60 %, 84 % and 146 % above \
                 its start; docs/turbulence.md, \"Energy\"); the default micropolar_form = \"adjoint\" \
                 never adds energy",
                self.file.display(),
                s.transfer_coefficient
            ));
        }
        if s.turbulence == TurbulenceKind::Micropolar
            && s.micropolar_form == Form::Smoothed
            && s.transfer_coefficient + s.viscosity > 0.0
        {
            w.push(format!(
                "{}: simulation.turbulence = \"micropolar\" with micropolar_form = \"smoothed\" adds energy \
                 where the flow dissipates little: its smoothing of ω only damps the short wavelengths (the \
                 12K dam break stays below its start, the 60K baffle and hemisphere rise 6.5 % and 34 % above \
                 it, a closed vortex box ends with 4.4 times its energy; \
                 docs/turbulence.md); the default micropolar_form = \"adjoint\" never adds energy",
                self.file.display()
            ));
        }
        if let Some(g) = &self.scene.guide {
            let solids = super::guide::select(&self.scene, g.solids.as_deref()).unwrap_or_default();
            if g.free_distance == 0.0 && !solids.is_empty() {
                w.push(format!(
                    "{}: guide.free_distance = 0 guides the water right up to the {} solid(s) it names: \
                     the waves they reflect and the run-up on them are relaxed away at the rate 1/τ; \
                     set free_distance (metres) to leave the water near them free (docs/waves.md, \
                     \"Guidance\")",
                    self.file.display(),
                    solids.len()
                ));
            }
        }
        w.extend(self.resolution_warnings());
        if let Some(o) = &self.scene.ocean {
            w.extend(super::ocean::hs_warning(o).map(|m| format!("{}: {m}", self.file.display())));
        }
        w
    }
}
