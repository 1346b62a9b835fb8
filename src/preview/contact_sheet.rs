//! Contact sheets: many rendered frames, shrunk to tiles in a grid on one image, each labelled with its
//! frame number (zero-padded to 4 digits, as the frame files are named) in the built-in bitmap font.

use super::font;
use super::raster::RgbImage;
use std::io;
use std::path::{Path, PathBuf};

/// How to lay the tiles out.
#[derive(Clone, Debug, PartialEq)]
pub struct SheetLayout {
    /// Tiles per row.
    pub columns: usize,
    /// Width of one tile in pixels; its height keeps the first frame's aspect ratio.
    pub tile_width: u32,
    /// Pixels between tiles and around the sheet.
    pub gap: u32,
    pub background: [u8; 3],
}

impl Default for SheetLayout {
    /// Six 320-pixel-wide tiles per row, 6 pixels apart, on near-black.
    fn default() -> Self {
        Self {
            columns: 6,
            tile_width: 320,
            gap: 6,
            background: [10, 10, 12],
        }
    }
}

/// Tiles `frames` (frame number, image) in the order given, left to right, top to bottom. Frames of another
/// size than the first are resized to the same tile. An empty list gives a 1×1 background image.
pub fn contact_sheet(frames: &[(usize, &RgbImage)], layout: &SheetLayout) -> RgbImage {
    let Some((_, first)) = frames.first() else {
        return RgbImage::new(1, 1, layout.background);
    };
    let cols = layout.columns.clamp(1, frames.len());
    let rows = frames.len().div_ceil(cols);
    let tw = layout.tile_width.max(1);
    let th = ((tw as u64 * first.height as u64 + first.width as u64 / 2)
        / first.width.max(1) as u64)
        .max(1) as u32;
    let gap = layout.gap;
    let width = cols as u32 * (tw + gap) + gap;
    let height = rows as u32 * (th + gap) + gap;
    let mut sheet = RgbImage::new(width, height, layout.background);
    let scale = (th / 90).max(1);
    let pad = scale as i64;
    for (k, (frame, img)) in frames.iter().enumerate() {
        let x = (gap + (k % cols) as u32 * (tw + gap)) as i64;
        let y = (gap + (k / cols) as u32 * (th + gap)) as i64;
        sheet.blit(&img.resize(tw, th), x, y);
        let label = format!("{frame:04}");
        let lw = font::text_width(&label, scale) as i64;
        let lh = font::text_height(scale) as i64;
        sheet.fill_rect(x, y, x + lw + 2 * pad + 2, y + lh + 2 * pad + 2, [0, 0, 0]);
        font::draw_text(
            &mut sheet,
            x + pad + 1,
            y + pad + 1,
            &label,
            scale,
            [255, 255, 255],
        );
    }
    sheet
}

/// Reads the PNG files `(frame number, path)`, tiles them and writes the sheet to `out` atomically.
pub fn write_contact_sheet(
    out: &Path,
    frames: &[(usize, PathBuf)],
    layout: &SheetLayout,
) -> io::Result<()> {
    let images = frames
        .iter()
        .map(|(n, p)| {
            RgbImage::read_png(p)
                .map(|img| (*n, img))
                .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", p.display())))
        })
        .collect::<io::Result<Vec<_>>>()?;
    let refs: Vec<(usize, &RgbImage)> = images.iter().map(|(n, img)| (*n, img)).collect();
    contact_sheet(&refs, layout).write_png(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_in_a_grid_with_labels() {
        let red = RgbImage::new(64, 36, [200, 0, 0]);
        let green = RgbImage::new(64, 36, [0, 200, 0]);
        let layout = SheetLayout {
            columns: 2,
            tile_width: 32,
            gap: 2,
            background: [1, 2, 3],
        };
        let sheet = contact_sheet(&[(1, &red), (2, &green), (3, &red)], &layout);
        assert_eq!((sheet.width, sheet.height), (2 + 2 * 34, 2 + 2 * 20));
        // Bottom-right corners of the tiles (away from the labels).
        assert_eq!(sheet.get(2 + 31, 2 + 17), [200, 0, 0]);
        assert_eq!(sheet.get(36 + 31, 2 + 17), [0, 200, 0]);
        assert_eq!(sheet.get(2 + 31, 22 + 17), [200, 0, 0]);
        // The missing fourth tile and the gaps are background.
        assert_eq!(sheet.get(36 + 31, 22 + 17), [1, 2, 3]);
        assert_eq!(sheet.get(0, 0), [1, 2, 3]);
        // Each label has white font pixels in its top-left corner.
        for (x0, y0) in [(2, 2), (36, 2), (2, 22)] {
            let white = (0..12)
                .flat_map(|dy| (0..30).map(move |dx| (dx, dy)))
                .filter(|&(dx, dy)| sheet.get(x0 + dx, y0 + dy) == [255, 255, 255])
                .count();
            assert!(white > 20, "label at ({x0}, {y0}) has {white} white pixels");
        }
        // Different frame numbers draw different labels.
        let a = contact_sheet(&[(1, &red)], &layout);
        let b = contact_sheet(&[(7, &red)], &layout);
        assert_ne!(a, b);
    }
}
