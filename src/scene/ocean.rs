//! The `[ocean]` section into the spectral ocean's types: the spectrum, the tile's parameters, the
//! kinematics that drive "ocean" relaxation targets, and where the far-field mesh has its hole (the tank's
//! inner region, [`inner_region`]). Its rules are [`problems`], called by `validate`.

use super::schema::{BoxSpec, OceanSettings, RelaxationZoneSpec, Scene, Side, SpectrumKind};
pub use crate::ocean::far_field::Rect;
use crate::ocean::{Kinematics, Sea, SeaParams, Spectrum, Spreading};

/// Largest N (a tile of 4096² holds 8 fields of 16 M values).
pub const MAX_RESOLUTION: u32 = 4096;
/// The largest cascade's side for `tile_size = 0`, in peak wavelengths.
pub const PEAK_WAVELENGTHS: f64 = 20.0;
/// Most cascades a sea may have.
pub const MAX_CASCADES: u32 = 16;
/// Largest far-field mesh, in grid points.
pub const MAX_MESH_POINTS: f64 = 16.0e6;

/// The section's directional spectrum (direction degrees → radians).
pub fn spectrum(o: &OceanSettings) -> Spectrum {
    let spreading = Spreading::new(o.spreading, o.direction.to_radians());
    match o.spectrum {
        SpectrumKind::Jonswap => Spectrum::jonswap(o.hs, o.tp, o.gamma, spreading),
        SpectrumKind::PiersonMoskowitz => Spectrum::pierson_moskowitz(o.hs, o.tp, spreading),
        SpectrumKind::Phillips => Spectrum::phillips(o.wind_speed, o.amplitude, spreading),
    }
}

/// Water depth d: `depth = 0` is deep water (∞).
pub fn depth(o: &OceanSettings) -> f64 {
    if o.depth == 0.0 {
        f64::INFINITY
    } else {
        o.depth
    }
}

/// L_0, the largest cascade's side: `tile_size`, or for 0 [`PEAK_WAVELENGTHS`] peak wavelengths at the section's depth
/// ([`crate::ocean::cascade::peak_wavenumber`]), so the longest waves of the sea are resolved in direction.
pub fn tile_size(o: &OceanSettings) -> f64 {
    if o.tile_size > 0.0 {
        return o.tile_size;
    }
    let kp = crate::ocean::cascade::peak_wavenumber(&spectrum(o), depth(o));
    PEAK_WAVELENGTHS * 2.0 * std::f64::consts::PI / kp
}

/// The sea's parameters: C = `cascades`, L_0 = [`tile_size`], N = `resolution`, d, λ = `choppiness`, the
/// seed.
pub fn sea_params(o: &OceanSettings) -> SeaParams {
    SeaParams {
        cascades: o.cascades as usize,
        size: tile_size(o),
        n: o.resolution as usize,
        depth: depth(o),
        choppiness: o.choppiness,
        seed: o.seed,
    }
}

/// The sea of a validated section (every grid's origin at x = z = 0 of the scene).
pub fn sea(o: &OceanSettings) -> Sea {
    Sea::new(&spectrum(o), &sea_params(o)).expect("a validated [ocean] makes a sea")
}

/// The sea's `components` strongest waves over all cascades ([`Kinematics::strongest`]): at each
/// tile's grid points their elevation is that tile's, less the weak waves left out.
pub fn kinematics(o: &OceanSettings) -> Kinematics {
    sea(o).kinematics().strongest(o.components as usize)
}

/// The grid spacing of the far-field mesh: the smallest cascade's L/N (m).
pub fn mesh_spacing(o: &OceanSettings) -> f64 {
    let sizes = crate::ocean::cascade::sizes(tile_size(o), o.cascades as usize);
    sizes.last().copied().unwrap_or(tile_size(o)) / f64::from(o.resolution)
}

/// A warning when the cascades' grids hold an Hs more than 2 % off the spectrum's
/// ([`crate::ocean::cascade::expected_hs`]): waves longer than the largest tile or shorter than the
/// smallest's reach are left out.
pub fn hs_warning(o: &OceanSettings) -> Option<String> {
    let s = spectrum(o);
    let held = crate::ocean::cascade::expected_hs(&s, &sea_params(o));
    let off = held / s.hs() - 1.0;
    (off.abs() > 0.02).then(|| {
        format!(
            "ocean: the cascades' grids hold Hs = {held:.4} m of the spectrum's {:.4} m ({:+.1} %); \
             raise ocean.resolution or ocean.cascades, or set ocean.tile_size so the tiles span the \
             spectrum",
            s.hs(),
            100.0 * off
        )
    })
}

/// The x–z footprint of a box.
pub fn footprint(b: &BoxSpec) -> Rect {
    Rect {
        min: [b.min[0], b.min[2]],
        max: [b.max[0], b.max[2]],
    }
}

/// How far a relaxation zone reaches into the tank from its wall (m): the band's width.
fn band_width(container: &BoxSpec, zone: &RelaxationZoneSpec) -> f64 {
    let (axis, sign) = zone.wall.axis_sign();
    let width = if sign < 0.0 {
        zone.cuboid.max[axis] - container.min[axis]
    } else {
        container.max[axis] - zone.cuboid.min[axis]
    };
    width.max(0.0)
}

/// The tank's inner region, where only the SPH surface shows: the container's x–z rectangle shrunk on
/// each side by the widest relaxation zone leaning on that wall (none: the container itself).
pub fn inner_region(scene: &Scene) -> Rect {
    let c = &scene.container;
    let mut r = footprint(c);
    for zone in &scene.relaxation_zone {
        let w = band_width(c, zone);
        match zone.wall {
            Side::MinusX => r.min[0] = r.min[0].max(c.min[0] + w),
            Side::PlusX => r.max[0] = r.max[0].min(c.max[0] - w),
            Side::MinusZ => r.min[1] = r.min[1].max(c.min[2] + w),
            Side::PlusZ => r.max[1] = r.max[1].min(c.max[2] - w),
        }
    }
    r
}

/// The side of the square the far-field mesh covers (`extent`, or the largest tile for 0).
pub fn mesh_extent(o: &OceanSettings) -> f64 {
    if o.extent == 0.0 {
        tile_size(o)
    } else {
        o.extent
    }
}

/// The `[ocean]` section's rules: (key path, what is allowed), in key order.
pub fn problems(scene: &Scene) -> Vec<(String, String)> {
    let Some(o) = &scene.ocean else {
        return Vec::new();
    };
    let mut out = Vec::new();
    let mut check = |ok: bool, key: &str, msg: String| {
        if !ok {
            out.push((format!("ocean.{key}"), msg));
        }
    };
    let pos = |v: f64| v.is_finite() && v > 0.0;
    let nonneg = |v: f64| v.is_finite() && v >= 0.0;
    if o.spectrum != SpectrumKind::Phillips {
        check(
            pos(o.hs),
            "hs",
            "must be a finite number > 0 (significant wave height, m)".into(),
        );
        check(
            pos(o.tp),
            "tp",
            "must be a finite number > 0 (peak period, s)".into(),
        );
    }
    if o.spectrum == SpectrumKind::Jonswap {
        check(
            o.gamma.is_finite() && o.gamma >= 1.0,
            "gamma",
            "must be a finite number ≥ 1 (JONSWAP peak enhancement; 1 is Pierson–Moskowitz)".into(),
        );
    }
    if o.spectrum == SpectrumKind::Phillips {
        check(
            pos(o.wind_speed),
            "wind_speed",
            "must be a finite number > 0 (m/s)".into(),
        );
        check(
            pos(o.amplitude),
            "amplitude",
            "must be a finite number > 0 (Phillips constant A)".into(),
        );
    }
    check(
        o.direction.is_finite(),
        "direction",
        "must be a finite angle (degrees from +x towards +z)".into(),
    );
    check(
        nonneg(o.spreading),
        "spreading",
        "must be a finite number ≥ 0 (the exponent s of cos^2s; 0 spreads over the half plane)"
            .into(),
    );
    check(
        o.level.is_finite(),
        "level",
        "must be a finite number (still water level y, m)".into(),
    );
    check(
        nonneg(o.depth),
        "depth",
        "must be a finite number ≥ 0 (water depth, m; 0 = infinitely deep)".into(),
    );
    check(
        o.resolution.is_power_of_two() && (16..=MAX_RESOLUTION).contains(&o.resolution),
        "resolution",
        format!(
            "must be a power of two from 16 to {MAX_RESOLUTION} (grid points per tile side; the FFT \
             tile is sized for powers of two)"
        ),
    );
    check(
        nonneg(o.tile_size),
        "tile_size",
        "must be a finite number ≥ 0 (the largest cascade's side, m; 0 = 40 peak wavelengths)"
            .into(),
    );
    check(
        (1..=MAX_CASCADES).contains(&o.cascades),
        "cascades",
        format!("must be from 1 to {MAX_CASCADES} (tiles summed to the sea)"),
    );
    let c = &scene.container;
    let (cx, cz) = (c.max[0] - c.min[0], c.max[2] - c.min[2]);
    if pos(o.tile_size) {
        check(
            o.tile_size >= cx && o.tile_size >= cz,
            "tile_size",
            format!(
                "{} m is smaller than the SPH domain: the largest tile must be at least the \
                 container's x and z size ({cx} m × {cz} m)",
                o.tile_size
            ),
        );
    }
    check(
        o.choppiness.is_finite() && o.choppiness >= 0.0,
        "choppiness",
        "must be a finite number ≥ 0 (λ on the horizontal displacement; 0 = none)".into(),
    );
    check(
        nonneg(o.extent),
        "extent",
        "must be a finite number ≥ 0 (side of the far-field square, m; 0 = one tile)".into(),
    );
    if pos(o.extent) {
        check(
            o.extent >= cx && o.extent >= cz,
            "extent",
            format!(
                "{} m does not reach past the tank: use 0 (one tile) or at least the container's x \
                 and z size ({cx} m × {cz} m)",
                o.extent
            ),
        );
    }
    let sea_ok =
        nonneg(o.tile_size) && o.resolution > 0 && (1..=MAX_CASCADES).contains(&o.cascades);
    let spectrum_ok = match o.spectrum {
        SpectrumKind::Phillips => pos(o.wind_speed) && pos(o.amplitude),
        _ => pos(o.hs) && pos(o.tp) && o.gamma.is_finite() && o.gamma >= 1.0,
    };
    if o.output.ply() && nonneg(o.extent) && sea_ok && spectrum_ok && nonneg(o.depth) {
        let side = mesh_extent(o) / mesh_spacing(o) + 1.0;
        check(
            side * side <= MAX_MESH_POINTS,
            "extent",
            format!(
                "the far-field mesh would have {:.0} grid points; at most {MAX_MESH_POINTS:.0} (make \
                 extent, resolution or cascades smaller, tile_size larger, or write output = \"exr\")",
                side * side
            ),
        );
    }
    check(
        o.foam_threshold.is_finite(),
        "foam_threshold",
        "must be a finite number (the Jacobian below which a vertex is foam; below 1)".into(),
    );
    check(
        o.components >= 1,
        "components",
        "must be at least 1 (the tile's strongest waves that drive \"ocean\" relaxation zones)"
            .into(),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(extra: &str) -> Scene {
        toml::from_str(&format!(
            "[container]\nmin = [0, 0, 0]\nmax = [4, 1, 2]\n[[fluid]]\nmin = [0, 0, 0]\nmax = [1, 0.5, 1]\n{extra}"
        ))
        .unwrap()
    }

    fn keys(s: &Scene) -> Vec<String> {
        problems(s).into_iter().map(|(k, _)| k).collect()
    }

    #[test]
    fn defaults_are_valid_and_bad_values_name_their_key() {
        assert!(keys(&scene("[ocean]\n")).is_empty());
        assert!(keys(&scene("")).is_empty());
        assert_eq!(
            keys(&scene("[ocean]\nresolution = 100\n")),
            ["ocean.resolution"]
        );
        assert_eq!(
            keys(&scene("[ocean]\nresolution = 8\n")),
            ["ocean.resolution"]
        );
        let small = problems(&scene("[ocean]\ntile_size = 3\n"));
        assert_eq!(small.len(), 1);
        assert_eq!(small[0].0, "ocean.tile_size");
        assert!(small[0].1.contains("4 m × 2 m"), "{}", small[0].1);
        assert_eq!(keys(&scene("[ocean]\ngamma = 0.5\n")), ["ocean.gamma"]);
        // γ and Hs are not read by a Phillips sea, the wind is.
        assert!(keys(&scene(
            "[ocean]\nspectrum = \"phillips\"\nhs = 0\ngamma = 0\n"
        ))
        .is_empty());
        assert_eq!(
            keys(&scene("[ocean]\nspectrum = \"phillips\"\nwind_speed = 0\n")),
            ["ocean.wind_speed"]
        );
        assert_eq!(
            keys(&scene(
                "[ocean]\nspectrum = \"pierson_moskowitz\"\ntp = -1\n"
            )),
            ["ocean.tp"]
        );
        assert_eq!(keys(&scene("[ocean]\ndepth = -1\n")), ["ocean.depth"]);
        assert_eq!(
            keys(&scene("[ocean]\nspreading = -1\n")),
            ["ocean.spreading"]
        );
        assert_eq!(keys(&scene("[ocean]\nextent = 3\n")), ["ocean.extent"]);
        assert_eq!(
            keys(&scene("[ocean]\nextent = 1e5\noutput = \"ply\"\n")),
            ["ocean.extent"]
        );
        assert_eq!(keys(&scene("[ocean]\ncascades = 0\n")), ["ocean.cascades"]);
        assert_eq!(keys(&scene("[ocean]\ncascades = 17\n")), ["ocean.cascades"]);
        assert_eq!(
            keys(&scene("[ocean]\ntile_size = -1\n")),
            ["ocean.tile_size"]
        );
        // A mesh of 1e5 m only matters when the stage writes meshes.
        assert!(keys(&scene("[ocean]\nextent = 1e5\noutput = \"exr\"\n")).is_empty());
        assert_eq!(
            keys(&scene("[ocean]\ncomponents = 0\n")),
            ["ocean.components"]
        );
        assert_eq!(
            keys(&scene("[ocean]\nfoam_threshold = nan\n")),
            ["ocean.foam_threshold"]
        );
    }

    #[test]
    fn the_helpers_convert_units() {
        let s = scene("[ocean]\ndirection = 90\ndepth = 0\nresolution = 16\ncomponents = 7\n");
        let o = s.ocean.as_ref().unwrap();
        let sp = spectrum(o);
        assert!((sp.spreading.direction - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((sp.hs() - 0.1).abs() < 1e-6);
        assert_eq!(sea_params(o).depth, f64::INFINITY);
        assert_eq!(kinematics(o).components.len(), 7);
        assert_eq!(kinematics(o).depth, f64::INFINITY);
        let deep = OceanSettings {
            depth: 12.0,
            ..o.clone()
        };
        assert_eq!(sea_params(&deep).depth, 12.0);
    }

    #[test]
    fn relaxation_bands_shrink_the_inner_region() {
        let zone = |wall: &str, min: &str, max: &str| {
            format!(
                "[[relaxation_zone]]\nwall = \"{wall}\"\nlevel = 0.5\ntarget = {{ type = \"still\" }}\n\
                 box = {{ min = {min}, max = {max} }}\n"
            )
        };
        assert_eq!(
            inner_region(&scene("")),
            Rect {
                min: [0.0, 0.0],
                max: [4.0, 2.0]
            }
        );
        let s = scene(&format!(
            "{}{}{}",
            zone("-x", "[0, 0, 0]", "[1, 1, 2]"),
            zone("+x", "[3.5, 0, 0]", "[4, 1, 2]"),
            zone("+z", "[0, 0, 1.75]", "[4, 1, 2]")
        ));
        assert_eq!(
            inner_region(&s),
            Rect {
                min: [1.0, 0.0],
                max: [3.5, 1.75]
            }
        );
        assert!(inner_region(&s).contains_strictly(2.0, 1.0));
        assert!(!inner_region(&s).contains_strictly(1.0, 1.0));
    }
}
