//! A built-in 5×7 bitmap font for the few labels drawn into renders and contact sheets (colour-bar ticks,
//! frame numbers). Built in rather than rendered with a TrueType font so that a render's bytes do not depend
//! on which fonts a machine has installed, and the renderer needs no system library.
//!
//! Glyphs: `0-9 . - + e E : # /` and space; any other character draws as a hollow box.

use super::raster::RgbImage;

/// Glyph cell size in font pixels (before scaling); one blank column separates characters.
pub const GLYPH_WIDTH: u32 = 5;
pub const GLYPH_HEIGHT: u32 = 7;

/// Rows top to bottom; bit 4 is the leftmost column.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C],
        '-' => [0x00, 0x00, 0x00, 0x0E, 0x00, 0x00, 0x00],
        '+' => [0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00],
        'e' | 'E' => [0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E],
        ':' => [0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00],
        '#' => [0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A],
        '/' => [0x01, 0x02, 0x02, 0x04, 0x08, 0x08, 0x10],
        ' ' => [0; 7],
        _ => [0x1F, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1F],
    }
}

/// Width in image pixels of `text` drawn at `scale` (no trailing gap).
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    if n == 0 {
        0
    } else {
        (n * (GLYPH_WIDTH + 1) - 1) * scale
    }
}

/// Height in image pixels of a line at `scale`.
pub fn text_height(scale: u32) -> u32 {
    GLYPH_HEIGHT * scale
}

/// Draws `text` with its top-left corner at (`x`, `y`), each font pixel a `scale`×`scale` square.
pub fn draw_text(img: &mut RgbImage, x: i64, y: i64, text: &str, scale: u32, colour: [u8; 3]) {
    let s = scale.max(1) as i64;
    for (k, c) in text.chars().enumerate() {
        let gx = x + k as i64 * (GLYPH_WIDTH as i64 + 1) * s;
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..GLYPH_WIDTH {
                if bits & (1 << (GLYPH_WIDTH - 1 - col)) != 0 {
                    let px = gx + col as i64 * s;
                    let py = y + row as i64 * s;
                    img.fill_rect(px, py, px + s, py + s, colour);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_are_distinct_and_fit_the_cell() {
        let chars: Vec<char> = "0123456789.-+e:#/".chars().collect();
        for (i, &a) in chars.iter().enumerate() {
            assert!(glyph(a).iter().all(|&r| r < 32), "{a} wider than 5");
            assert!(glyph(a).iter().any(|&r| r != 0), "{a} is blank");
            for &b in &chars[i + 1..] {
                assert_ne!(glyph(a), glyph(b), "{a} and {b} look the same");
            }
        }
    }

    #[test]
    fn draws_scaled_pixels_where_the_glyph_has_them() {
        let mut img = RgbImage::new(40, 20, [0; 3]);
        draw_text(&mut img, 1, 2, "1-", 2, [255; 3]);
        assert_eq!(text_width("1-", 2), 22);
        // '1' top row is 0x04: the middle column, at x = 1 + 2*2, y = 2.
        assert_eq!(img.get(5, 2), [255; 3]);
        assert_eq!(img.get(6, 3), [255; 3]);
        assert_eq!(img.get(1, 2), [0; 3]);
        // '-' row 3, columns 1..=3 of the second cell (starts at x = 1 + 12).
        assert_eq!(img.get(13 + 2, 2 + 6), [255; 3]);
        assert_eq!(img.get(13, 2 + 6), [0; 3]);
        let lit = img.data.chunks(3).filter(|p| p[0] == 255).count();
        // '1' has 10 font pixels, '-' 3; each is 4 image pixels.
        assert_eq!(lit, (10 + 3) * 4);
    }
}
