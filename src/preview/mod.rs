//! Previews: particle renders, contact sheets and plots as PNG (the `preview` stage's pictures,
//! `OUT/<scene>/preview/`).
//!
//! - [`render`]: a software splat renderer — perspective camera, one shaded disc per particle, z-buffer,
//!   a colour map over a per-particle scalar, flat dots painted over it (diffuse particles) and a colour
//!   bar with tick labels.
//! - [`camera`]: the [`Camera`] (serde-ready for a scene's `[camera]` table) and
//!   [`Camera::framing`] for a bounding box.
//! - [`colormap`]: `viridis` and the blue→white `ocean` map, from tables of control points.
//! - [`contact_sheet`]: many frames tiled into one image with their frame numbers.
//! - [`plots`]: line plots of series over time (plotters), and the plots of a `stats.csv`.
//! - [`raster`]: the RGB image type, PNG encoding/decoding and atomic PNG writes.
//! - [`font`]: a built-in 5×7 bitmap font for the labels drawn into renders.
//!
//! No stage is wired here; the preview stage calls these functions.

pub mod camera;
pub mod colormap;
pub mod contact_sheet;
pub mod font;
pub mod plots;
pub mod raster;
pub mod render;

pub use camera::Camera;
pub use colormap::Colormap;
pub use raster::RgbImage;
pub use render::{render, render_with_dots, Dots, RenderError, RenderSettings, Splats};
