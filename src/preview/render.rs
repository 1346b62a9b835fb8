//! A software splat renderer for particles.
//!
//! Every particle is a sphere of world radius [`RenderSettings::radius`] drawn as a disc: its centre is
//! projected with a pinhole [`Camera`], its screen radius is `f · r / depth` (f the focal length in pixels),
//! and each pixel inside the disc gets the depth and normal of the sphere's front surface there, so a
//! z-buffer keeps the nearest surface and discs that cut each other intersect as spheres would. The colour
//! is the colour map at the particle's scalar (optionally blended towards a tint by a second scalar), shaded
//! Lambert-like with a light fixed to the camera plus ambient light. [`render_with_dots`] then paints sets of
//! [`Dots`] (flat discs, e.g. whitewater's diffuse particles) over the splats. A colour bar with tick labels
//! (a built-in bitmap font) is drawn at the right edge.
//!
//! Determinism: particles are projected independently; the image is rasterised in bands of
//! [`BAND_ROWS`] rows, each band owned by one task, drawing its particles in input order with a strict
//! depth test (an equal depth keeps the earlier particle). Dots are painted after, in order, one set after
//! the other. The bytes do not depend on the thread count.

use super::camera::{Basis, Camera, CameraError};
use super::colormap::{self, Colormap};
use super::font;
use super::raster::RgbImage;
use glam::{Vec3, Vec3A};
use rayon::prelude::*;

/// Rows of the image rasterised by one task.
pub const BAND_ROWS: usize = 16;

/// Smallest screen radius of a disc, pixels: a disc this large covers at least one pixel centre wherever
/// its centre falls, so far particles do not vanish.
pub const MIN_SCREEN_RADIUS: f32 = 0.75;

/// The particles to draw.
#[derive(Clone, Copy, Debug)]
pub struct Splats<'a> {
    pub positions: &'a [Vec3A],
    /// Coloured through the colour map over [`RenderSettings::range`] (e.g. speed).
    pub scalar: &'a [f32],
    pub secondary: Option<Secondary<'a>>,
}

/// A second scalar that blends each particle's colour towards `tint`: not at all at `range.0` or below,
/// fully at `range.1` or above (e.g. vorticity or a foam indicator drawn as white over speed).
#[derive(Clone, Copy, Debug)]
pub struct Secondary<'a> {
    pub values: &'a [f32],
    pub range: (f32, f32),
    pub tint: [u8; 3],
}

impl<'a> Splats<'a> {
    pub fn new(positions: &'a [Vec3A], scalar: &'a [f32]) -> Self {
        Self {
            positions,
            scalar,
            secondary: None,
        }
    }

    /// Also blends colours towards `tint` by `values` over `range`.
    pub fn with_secondary(mut self, values: &'a [f32], range: (f32, f32), tint: [u8; 3]) -> Self {
        self.secondary = Some(Secondary {
            values,
            range,
            tint,
        });
        self
    }
}

/// Points painted over the splats as flat discs of one colour, without a depth test against them (what
/// sits inside the water shows through it), each set over the ones before it.
#[derive(Clone, Copy, Debug)]
pub struct Dots<'a> {
    pub positions: &'a [Vec3A],
    /// World radius of each dot (its screen radius is at least [`MIN_SCREEN_RADIUS`]).
    pub radius: f32,
    pub colour: [u8; 3],
}

/// How to render.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    /// World radius of each particle's sphere (the particle radius, or larger for a smoother look).
    pub radius: f32,
    /// Scalar values mapped to the colour map's ends (below and above are clamped).
    pub range: (f32, f32),
    pub colormap: Colormap,
    pub background: [u8; 3],
    /// Direction towards the light in camera coordinates (x right, y up, z towards the viewer).
    pub light: Vec3,
    /// Share of light that reaches every surface regardless of its normal, in [0, 1].
    pub ambient: f32,
    /// Draw the colour bar with tick labels.
    pub colour_bar: bool,
}

impl RenderSettings {
    /// `width`×`height`, spheres of world radius `radius`, range [0, 1], ocean colour map on a dark
    /// background, light from the upper left in front, ambient 0.3, colour bar on.
    pub fn new(width: u32, height: u32, radius: f32) -> Self {
        Self {
            width,
            height,
            radius,
            range: (0.0, 1.0),
            colormap: Colormap::Ocean,
            background: [22, 24, 29],
            light: Vec3::new(-0.35, 0.55, 0.75),
            ambient: 0.3,
            colour_bar: true,
        }
    }
}

/// Why nothing was rendered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    #[error("{what} has {got} values for {expected} particles")]
    LengthMismatch {
        what: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("image size {0}×{1} is empty")]
    EmptyImage(u32, u32),
    #[error("particle radius {0} must be positive and finite")]
    BadRadius(f32),
    #[error("colour range ({0}, {1}) must be finite with min < max")]
    BadRange(f32, f32),
    #[error("light direction must be non-zero and finite")]
    BadLight,
    #[error(transparent)]
    Camera(#[from] CameraError),
}

/// The smallest and largest finite value, widened to a non-empty interval when they coincide (or when
/// there is no finite value), for use as [`RenderSettings::range`].
pub fn auto_range(values: &[f32]) -> (f32, f32) {
    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
    for &v in values.iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    if lo == hi {
        let pad = if lo == 0.0 { 1.0 } else { 0.5 * lo.abs() };
        return (lo - pad, hi + pad);
    }
    (lo, hi)
}

/// |v| per particle.
pub fn speeds(velocities: &[Vec3A]) -> Vec<f32> {
    velocities.iter().map(|v| v.length()).collect()
}

/// A projected particle.
#[derive(Clone, Copy, Debug)]
struct Disc {
    /// Centre in pixel coordinates (x right, y down; pixel (i, j) covers [i, i+1) × [j, j+1)).
    x: f32,
    y: f32,
    /// Screen radius, pixels.
    r: f32,
    /// Distance of the centre along the view direction.
    depth: f32,
    colour: [f32; 3],
}

/// Where a world point lands: pixel coordinates and depth along the view direction (None if at or behind
/// the camera). A point at the camera's target lands at (width/2, height/2).
pub fn project(camera: &Camera, width: u32, height: u32, p: Vec3) -> Option<(f32, f32, f32)> {
    let b = camera.basis().ok()?;
    let f = focal_pixels(camera, height);
    let v = p - camera.position;
    let z = v.dot(b.forward);
    (z > 0.0).then(|| {
        (
            0.5 * width as f32 + f * v.dot(b.right) / z,
            0.5 * height as f32 - f * v.dot(b.up) / z,
            z,
        )
    })
}

fn focal_pixels(camera: &Camera, height: u32) -> f32 {
    0.5 * height as f32 / (0.5 * camera.fov.to_radians()).tan()
}

fn validate(splats: &Splats, s: &RenderSettings) -> Result<(), RenderError> {
    let n = splats.positions.len();
    let check = |what, got: usize| {
        if got == n {
            Ok(())
        } else {
            Err(RenderError::LengthMismatch {
                what,
                got,
                expected: n,
            })
        }
    };
    check("scalar", splats.scalar.len())?;
    if let Some(sec) = &splats.secondary {
        check("secondary scalar", sec.values.len())?;
        let (a, b) = sec.range;
        if !(a.is_finite() && b.is_finite() && a < b) {
            return Err(RenderError::BadRange(a, b));
        }
    }
    if s.width == 0 || s.height == 0 {
        return Err(RenderError::EmptyImage(s.width, s.height));
    }
    if !(s.radius.is_finite() && s.radius > 0.0) {
        return Err(RenderError::BadRadius(s.radius));
    }
    let (a, b) = s.range;
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(RenderError::BadRange(a, b));
    }
    if !s.light.is_finite() || s.light.length_squared() == 0.0 {
        return Err(RenderError::BadLight);
    }
    Ok(())
}

/// Renders the particles into a new image (see the module documentation).
pub fn render(
    splats: &Splats,
    camera: &Camera,
    settings: &RenderSettings,
) -> Result<RgbImage, RenderError> {
    render_with_dots(splats, &[], camera, settings)
}

/// [`render`], with `dots` painted over the splats (in order) before the colour bar.
pub fn render_with_dots(
    splats: &Splats,
    dots: &[Dots],
    camera: &Camera,
    settings: &RenderSettings,
) -> Result<RgbImage, RenderError> {
    validate(splats, settings)?;
    if let Some(d) = dots
        .iter()
        .find(|d| !(d.radius.is_finite() && d.radius > 0.0))
    {
        return Err(RenderError::BadRadius(d.radius));
    }
    let basis = camera.basis()?;
    let (w, h) = (settings.width as usize, settings.height as usize);
    let f = focal_pixels(camera, settings.height);
    let (cx, cy) = (0.5 * w as f32, 0.5 * h as f32);
    let (lo, hi) = settings.range;
    let eye = Vec3A::from(camera.position);
    let (right, up, forward) = (
        Vec3A::from(basis.right),
        Vec3A::from(basis.up),
        Vec3A::from(basis.forward),
    );
    let radius = settings.radius;

    // Project every particle (in input order); drop those behind the camera or off the image.
    let discs: Vec<Disc> = (0..splats.positions.len())
        .into_par_iter()
        .filter_map(|i| {
            let v = splats.positions[i] - eye;
            let depth = v.dot(forward);
            // Behind the camera, cutting it, or NaN.
            if depth.is_nan() || depth <= radius {
                return None;
            }
            let x = cx + f * v.dot(right) / depth;
            let y = cy - f * v.dot(up) / depth;
            let r = (f * radius / depth).max(MIN_SCREEN_RADIUS);
            if x + r < 0.0 || x - r > w as f32 || y + r < 0.0 || y - r > h as f32 {
                return None;
            }
            let mut colour = settings
                .colormap
                .sample_f32((splats.scalar[i] - lo) / (hi - lo));
            if let Some(sec) = &splats.secondary {
                let t = (sec.values[i] - sec.range.0) / (sec.range.1 - sec.range.0);
                let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
                for (c, tint) in colour.iter_mut().zip(sec.tint) {
                    *c += t * (tint as f32 / 255.0 - *c);
                }
            }
            Some(Disc {
                x,
                y,
                r,
                depth,
                colour,
            })
        })
        .collect();

    // Which discs touch which band of rows, in input order.
    let bands = h.div_ceil(BAND_ROWS);
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); bands];
    for (i, d) in discs.iter().enumerate() {
        let y0 = ((d.y - d.r).floor().max(0.0) as usize).min(h - 1);
        let y1 = ((d.y + d.r).ceil().max(0.0) as usize).min(h - 1);
        for bin in &mut bins[y0 / BAND_ROWS..=y1 / BAND_ROWS] {
            bin.push(i as u32);
        }
    }

    let light = settings.light.normalize();
    let ambient = settings.ambient.clamp(0.0, 1.0);
    let mut img = RgbImage::new(settings.width, settings.height, settings.background);
    img.data
        .par_chunks_mut(BAND_ROWS * w * 3)
        .zip(bins.par_iter())
        .enumerate()
        .for_each(|(band, (pixels, bin))| {
            let row0 = band * BAND_ROWS;
            let rows = pixels.len() / (3 * w);
            let mut zbuf = vec![f32::INFINITY; rows * w];
            for &i in bin {
                let d = &discs[i as usize];
                // Pixels whose centres (px + 0.5, py + 0.5) may lie inside the disc.
                let x0 = (d.x - d.r - 0.5).ceil().max(0.0) as usize;
                let x1 = ((d.x + d.r - 0.5).floor() as i64).min(w as i64 - 1);
                let y0 = ((d.y - d.r - 0.5).ceil().max(row0 as f32)) as usize;
                let y1 = ((d.y + d.r - 0.5).floor() as i64).min((row0 + rows) as i64 - 1);
                if x1 < x0 as i64 || y1 < y0 as i64 {
                    continue;
                }
                let inv_r = 1.0 / d.r;
                let near = d.depth - radius;
                for py in y0..=y1 as usize {
                    let dy = (py as f32 + 0.5 - d.y) * inv_r;
                    for px in x0..=x1 as usize {
                        let dx = (px as f32 + 0.5 - d.x) * inv_r;
                        let q = dx * dx + dy * dy;
                        let k = (py - row0) * w + px;
                        // The sphere's nearest point is at depth − radius: skip the square root
                        // when even that is hidden.
                        if q > 1.0 || near >= zbuf[k] {
                            continue;
                        }
                        let nz = (1.0 - q).sqrt();
                        let z = d.depth - radius * nz;
                        if z >= zbuf[k] {
                            continue;
                        }
                        zbuf[k] = z;
                        let lambert = (dx * light.x - dy * light.y + nz * light.z).max(0.0);
                        let shade = ambient + (1.0 - ambient) * lambert;
                        for (out, c) in pixels[3 * k..3 * k + 3].iter_mut().zip(d.colour) {
                            *out = colormap::to_u8(c * shade);
                        }
                    }
                }
            }
        });

    for d in dots {
        paint_dots(&mut img, d, camera, &basis, settings);
    }
    if settings.colour_bar {
        draw_colour_bar(&mut img, settings);
    }
    Ok(img)
}

/// Paints each dot as a flat disc of screen radius `f · r / depth` (at least [`MIN_SCREEN_RADIUS`]): the
/// pixels whose centres lie inside it, in input order.
fn paint_dots(
    img: &mut RgbImage,
    dots: &Dots,
    camera: &Camera,
    basis: &Basis,
    settings: &RenderSettings,
) {
    let (w, h) = (settings.width as f32, settings.height as f32);
    let f = focal_pixels(camera, settings.height);
    let eye = Vec3A::from(camera.position);
    let (right, up, forward) = (
        Vec3A::from(basis.right),
        Vec3A::from(basis.up),
        Vec3A::from(basis.forward),
    );
    for &p in dots.positions {
        let v = p - eye;
        let depth = v.dot(forward);
        if depth.is_nan() || depth <= dots.radius {
            continue;
        }
        let x = 0.5 * w + f * v.dot(right) / depth;
        let y = 0.5 * h - f * v.dot(up) / depth;
        let r = (f * dots.radius / depth).max(MIN_SCREEN_RADIUS);
        if !(x + r >= 0.0 && x - r <= w && y + r >= 0.0 && y - r <= h) {
            continue;
        }
        let x0 = (x - r - 0.5).ceil().max(0.0) as i64;
        let x1 = ((x + r - 0.5).floor() as i64).min(settings.width as i64 - 1);
        let y0 = (y - r - 0.5).ceil().max(0.0) as i64;
        let y1 = ((y + r - 0.5).floor() as i64).min(settings.height as i64 - 1);
        for py in y0..=y1 {
            let dy = py as f32 + 0.5 - y;
            for px in x0..=x1 {
                let dx = px as f32 + 0.5 - x;
                if dx * dx + dy * dy <= r * r {
                    img.put(px, py, dots.colour);
                }
            }
        }
    }
}

/// A rectangle of pixels [x0, x1) × [y0, y1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rect {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

/// Where the colour bar goes in a `width`×`height` image and the font scale of its labels, or None when
/// the image is too small for one. The bar's top row shows the range's max, its bottom row the min.
pub fn colour_bar_layout(width: u32, height: u32) -> Option<(Rect, u32)> {
    let scale = (height / 360).max(1);
    let label_w = font::text_width("-0.0000", scale);
    let margin = 8 * scale;
    let gap = 3 * scale;
    let tick = 3 * scale;
    let bar_w = 8 * scale;
    let bar_h = height * 3 / 5;
    let needed = margin + label_w + gap + tick + bar_w + 1;
    if width < 3 * needed || bar_h < 4 * font::text_height(scale) {
        return None;
    }
    let x1 = width - margin - label_w - gap - tick;
    let y0 = (height - bar_h) / 2;
    Some((
        Rect {
            x0: x1 - bar_w,
            y0,
            x1,
            y1: y0 + bar_h,
        },
        scale,
    ))
}

/// Ticks at round values (1, 2 or 5 × 10^k apart) inside [lo, hi], about `target` of them, with the step.
pub fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || !span.is_finite() {
        return (vec![lo], 1.0);
    }
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    // The round step whose tick count is nearest the target.
    let count = |s: f64| (span / s - target as f64).abs();
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .fold(mag, |best, s| if count(s) < count(best) { s } else { best });
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    (ticks, step)
}

/// A tick label with as many decimals as the step needs (exponent notation for very large or small values).
pub fn format_tick(v: f64, step: f64) -> String {
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    if v == 0.0 {
        return "0".into();
    }
    if v.abs() >= 1e5 || step < 1e-4 {
        return format!("{v:.1e}");
    }
    let decimals = (-step.log10()).ceil().clamp(0.0, 4.0) as usize;
    format!("{v:.decimals$}")
}

fn draw_colour_bar(img: &mut RgbImage, s: &RenderSettings) {
    let Some((bar, scale)) = colour_bar_layout(img.width, img.height) else {
        return;
    };
    let ink = if colormap::luma(s.background) < 128.0 {
        [225, 228, 235]
    } else {
        [20, 22, 26]
    };
    let (x0, y0, x1, y1) = (bar.x0 as i64, bar.y0 as i64, bar.x1 as i64, bar.y1 as i64);
    img.fill_rect(x0 - 1, y0 - 1, x1 + 1, y1 + 1, ink);
    let rows = (y1 - y0 - 1).max(1) as f32;
    for y in y0..y1 {
        let t = (y1 - 1 - y) as f32 / rows;
        img.fill_rect(x0, y, x1, y + 1, s.colormap.sample(t));
    }
    let (lo, hi) = (s.range.0 as f64, s.range.1 as f64);
    let (ticks, step) = nice_ticks(lo, hi, 5);
    let th = font::text_height(scale) as i64;
    for v in ticks {
        let t = (v - lo) / (hi - lo);
        let y = y1 - 1 - (t * rows as f64).round() as i64;
        img.fill_rect(x1 + 1, y, x1 + 1 + 3 * scale as i64, y + scale as i64, ink);
        let label = format_tick(v, step);
        let lx = x1 + 1 + 6 * scale as i64;
        font::draw_text(img, lx, y - th / 2, &label, scale, ink);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera {
            position: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov: 40.0,
        }
    }

    fn settings() -> RenderSettings {
        let mut s = RenderSettings::new(160, 120, 0.2);
        s.colour_bar = false;
        s
    }

    #[test]
    fn one_particle_at_the_target_is_a_centred_disc_of_the_projected_size() {
        let s = settings();
        let img = render(&Splats::new(&[Vec3A::ZERO], &[0.5]), &camera(), &s).unwrap();
        let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
        for y in 0..img.height {
            for x in 0..img.width {
                if img.get(x, y) != s.background {
                    n += 1.0;
                    sx += x as f64 + 0.5;
                    sy += y as f64 + 0.5;
                }
            }
        }
        assert!((sx / n - 80.0).abs() < 0.01 && (sy / n - 60.0).abs() < 0.01);
        // Screen radius f·r/z with f = 60 / tan 20°, z = 5.
        let r = 60.0 / 20f64.to_radians().tan() * 0.2 / 5.0;
        let area = std::f64::consts::PI * r * r;
        assert!(
            (n - area).abs() < 0.1 * area,
            "{n} pixels, disc area {area}"
        );
    }

    #[test]
    fn nearer_particle_hides_farther_one_whatever_the_order() {
        let s = settings();
        let near = Vec3A::new(0.0, 0.0, 1.0);
        let far = Vec3A::new(0.0, 0.0, -1.0);
        let a = render(&Splats::new(&[near, far], &[0.0, 1.0]), &camera(), &s).unwrap();
        let b = render(&Splats::new(&[far, near], &[1.0, 0.0]), &camera(), &s).unwrap();
        assert_eq!(a, b);
        // The centre pixel is lit dark (t = 0 of ocean), not white.
        let c = a.get(80, 60);
        assert!(colormap::luma(c) < 60.0, "centre {c:?}");
    }

    #[test]
    fn lit_side_is_brighter_than_the_shadowed_side() {
        let mut s = settings();
        s.light = Vec3::new(-1.0, 0.0, 0.3);
        let img = render(&Splats::new(&[Vec3A::ZERO], &[1.0]), &camera(), &s).unwrap();
        let left = colormap::luma(img.get(80 - 5, 60));
        let right = colormap::luma(img.get(80 + 5, 60));
        assert!(left > right + 30.0, "left {left} right {right}");
    }

    #[test]
    fn particles_behind_the_camera_are_not_drawn() {
        let s = settings();
        let img = render(
            &Splats::new(
                &[Vec3A::new(0.0, 0.0, 6.0), Vec3A::new(0.0, 0.0, 5.1)],
                &[1.0, 1.0],
            ),
            &camera(),
            &s,
        )
        .unwrap();
        assert!(img.data.chunks(3).all(|p| p == s.background));
    }

    #[test]
    fn secondary_scalar_blends_towards_the_tint() {
        let s = settings();
        let splats =
            Splats::new(&[Vec3A::ZERO], &[0.0]).with_secondary(&[2.0], (0.0, 1.0), [255, 0, 0]);
        let img = render(&splats, &camera(), &s).unwrap();
        let c = img.get(80, 60);
        assert!(c[0] > 150 && c[1] < 10 && c[2] < 10, "{c:?}");
    }

    #[test]
    fn bad_inputs_are_errors() {
        let s = settings();
        let p = [Vec3A::ZERO];
        assert!(matches!(
            render(&Splats::new(&p, &[]), &camera(), &s),
            Err(RenderError::LengthMismatch { .. })
        ));
        let mut bad = s.clone();
        bad.range = (1.0, 1.0);
        assert!(render(&Splats::new(&p, &[0.0]), &camera(), &bad).is_err());
        bad = s.clone();
        bad.width = 0;
        assert!(render(&Splats::new(&p, &[0.0]), &camera(), &bad).is_err());
        let mut cam = camera();
        cam.target = cam.position;
        assert!(matches!(
            render(&Splats::new(&p, &[0.0]), &cam, &s),
            Err(RenderError::Camera(_))
        ));
    }

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        let (t, step) = nice_ticks(0.0, 2.37, 5);
        assert_eq!(step, 0.5);
        assert_eq!(t, vec![0.0, 0.5, 1.0, 1.5, 2.0]);
        let (t, step) = nice_ticks(-0.013, 0.041, 5);
        assert_eq!(step, 0.01);
        assert_eq!(t.len(), 6);
        let labels: Vec<String> = t.iter().map(|&v| format_tick(v, step)).collect();
        assert_eq!(labels, ["-0.01", "0", "0.01", "0.02", "0.03", "0.04"]);
        assert_eq!(format_tick(250000.0, 50000.0), "2.5e5");
        assert_eq!(format_tick(3.0, 1.0), "3");
    }

    #[test]
    fn auto_range_is_never_empty() {
        assert_eq!(auto_range(&[1.0, f32::NAN, 3.0]), (1.0, 3.0));
        assert_eq!(auto_range(&[0.0, 0.0]), (-1.0, 1.0));
        assert_eq!(auto_range(&[2.0]), (1.0, 3.0));
        assert_eq!(auto_range(&[]), (0.0, 1.0));
    }

    #[test]
    fn projection_puts_the_target_at_the_centre() {
        let (x, y, z) = project(&camera(), 640, 360, Vec3::ZERO).unwrap();
        assert_eq!((x, y, z), (320.0, 180.0, 5.0));
        let (_, y_up, _) = project(&camera(), 640, 360, Vec3::Y).unwrap();
        assert!(y_up < 180.0, "up is towards the top row");
        assert!(project(&camera(), 640, 360, Vec3::new(0.0, 0.0, 9.0)).is_none());
    }

    /// Dots are painted over a splat that is nearer the camera, later sets over earlier ones, at the
    /// projected place and size; none leaves the image untouched, and a bad radius is refused.
    #[test]
    fn dots_paint_over_the_splats_in_order() {
        let s = settings();
        // One splat behind the dots' place, one beside it.
        let splat = [Vec3A::new(0.0, 0.0, 1.0), Vec3A::new(-1.0, 0.0, 1.0)];
        let splats = Splats::new(&splat, &[0.5, 0.5]);
        let base = render(&splats, &camera(), &s).unwrap();
        let none = render_with_dots(&splats, &[], &camera(), &s).unwrap();
        assert_eq!(none, base);
        let behind = [Vec3A::ZERO];
        let (grey, white) = ([150, 175, 205], [245, 247, 250]);
        let dots = [
            Dots {
                positions: &behind,
                radius: 0.4,
                colour: grey,
            },
            Dots {
                positions: &[Vec3A::ZERO, Vec3A::new(1.0, 0.0, 0.0)],
                radius: 0.2,
                colour: white,
            },
        ];
        let img = render_with_dots(&splats, &dots, &camera(), &s).unwrap();
        let count = |c: [u8; 3]| img.data.chunks(3).filter(|p| *p == c).count();
        let f = 60.0 / 20f64.to_radians().tan();
        // The grey disc (r 0.4 at depth 5) with the white one (r 0.2) over its middle.
        let area = |r: f64| std::f64::consts::PI * (f * r / 5.0).powi(2);
        let g = count(grey) as f64;
        assert!((g - (area(0.4) - area(0.2))).abs() < 0.1 * area(0.4), "{g}");
        let w = count(white) as f64;
        assert!((w - 2.0 * area(0.2)).abs() < 0.1 * area(0.2), "{w}");
        assert_eq!(img.get(80, 60), white);
        let (x, y, _) = project(&camera(), 160, 120, Vec3::X).unwrap();
        assert_eq!(img.get(x as u32, y as u32), white);
        // Away from the dots the image is the splat render's.
        let (x, y, _) = project(&camera(), 160, 120, Vec3::new(-1.0, 0.0, 1.0)).unwrap();
        let side = base.get(x as u32, y as u32);
        assert_ne!(side, s.background);
        assert_eq!(img.get(x as u32, y as u32), side);
        let bad = [Dots {
            positions: &behind,
            radius: 0.0,
            colour: white,
        }];
        assert_eq!(
            render_with_dots(&splats, &bad, &camera(), &s),
            Err(RenderError::BadRadius(0.0))
        );
    }
}
