//! An 8-bit RGB image in row-major order, with PNG encoding (the `png` crate, fixed settings, no
//! time-stamp chunk: the same pixels always give the same bytes), decoding and atomic writes.

use crate::io::atomic;
use std::io::{self, Cursor};
use std::path::Path;

/// An 8-bit sRGB image, rows top to bottom, 3 bytes per pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    /// `width * height * 3` bytes.
    pub data: Vec<u8>,
}

impl RgbImage {
    /// An image filled with `colour`.
    pub fn new(width: u32, height: u32, colour: [u8; 3]) -> Self {
        let n = width as usize * height as usize;
        let data = colour.repeat(n);
        Self {
            width,
            height,
            data,
        }
    }

    fn index(&self, x: u32, y: u32) -> usize {
        (y as usize * self.width as usize + x as usize) * 3
    }

    /// The pixel at column `x`, row `y` (from the top).
    pub fn get(&self, x: u32, y: u32) -> [u8; 3] {
        let i = self.index(x, y);
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Sets the pixel at (`x`, `y`); positions outside the image are ignored.
    pub fn put(&mut self, x: i64, y: i64, colour: [u8; 3]) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let i = self.index(x as u32, y as u32);
        self.data[i..i + 3].copy_from_slice(&colour);
    }

    /// Fills the rectangle [x0, x1) × [y0, y1), clipped to the image.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, colour: [u8; 3]) {
        let (x0, x1) = (x0.max(0), x1.min(self.width as i64));
        let (y0, y1) = (y0.max(0), y1.min(self.height as i64));
        for y in y0..y1 {
            for x in x0..x1 {
                self.put(x, y, colour);
            }
        }
    }

    /// Copies `src` with its top-left corner at (`x0`, `y0`), clipped to this image.
    pub fn blit(&mut self, src: &RgbImage, x0: i64, y0: i64) {
        for y in 0..src.height {
            for x in 0..src.width {
                self.put(x0 + x as i64, y0 + y as i64, src.get(x, y));
            }
        }
    }

    /// PNG bytes: 8-bit RGB, non-interlaced, fast deflate with the adaptive filter.
    pub fn encode_png(&self) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_compression(png::Compression::Fast);
            let mut w = enc.write_header().expect("PNG header into memory");
            w.write_image_data(&self.data)
                .expect("PNG data of the right size into memory");
        }
        out
    }

    /// Writes the image as PNG to `path`, atomically (temporary file, then rename).
    pub fn write_png(&self, path: &Path) -> io::Result<()> {
        atomic::write_bytes(path, &self.encode_png())
    }

    /// Decodes PNG bytes of any 8-bit colour type into RGB (grey is replicated, alpha dropped).
    pub fn decode_png(bytes: &[u8]) -> io::Result<RgbImage> {
        let bad = |e: png::DecodingError| io::Error::new(io::ErrorKind::InvalidData, e);
        let mut dec = png::Decoder::new(Cursor::new(bytes));
        dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = dec.read_info().map_err(bad)?;
        let size = reader.output_buffer_size().ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidData, "PNG too large for memory")
        })?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(bad)?;
        buf.truncate(info.buffer_size());
        let channels = match info.color_type {
            png::ColorType::Grayscale => 1,
            png::ColorType::GrayscaleAlpha => 2,
            png::ColorType::Rgb => 3,
            png::ColorType::Rgba => 4,
            png::ColorType::Indexed => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidData,
                    "indexed PNG left unexpanded",
                ))
            }
        };
        let mut data = Vec::with_capacity(info.width as usize * info.height as usize * 3);
        for px in buf.chunks_exact(channels) {
            if channels < 3 {
                data.extend_from_slice(&[px[0], px[0], px[0]]);
            } else {
                data.extend_from_slice(&px[..3]);
            }
        }
        Ok(RgbImage {
            width: info.width,
            height: info.height,
            data,
        })
    }

    /// Reads and decodes a PNG file.
    pub fn read_png(path: &Path) -> io::Result<RgbImage> {
        Self::decode_png(&std::fs::read(path)?)
    }

    /// Resized to `width`×`height` with a box filter: each output pixel averages the source pixels whose
    /// centres fall in its footprint (at least the nearest one, so enlarging repeats pixels).
    pub fn resize(&self, width: u32, height: u32) -> RgbImage {
        let mut out = RgbImage::new(width, height, [0; 3]);
        if self.width == 0 || self.height == 0 {
            return out;
        }
        let span = |o: u32, n_out: u32, n_in: u32| {
            let s = n_in as f64 / n_out as f64;
            let a = ((o as f64 * s - 0.5).ceil().max(0.0) as u32).min(n_in - 1);
            let b = (((o + 1) as f64 * s - 0.5).ceil() as u32).clamp(a + 1, n_in);
            (a, b)
        };
        for oy in 0..height {
            let (y0, y1) = span(oy, height, self.height);
            for ox in 0..width {
                let (x0, x1) = span(ox, width, self.width);
                let mut sum = [0u32; 3];
                for y in y0..y1 {
                    for x in x0..x1 {
                        let p = self.get(x, y);
                        for c in 0..3 {
                            sum[c] += p[c] as u32;
                        }
                    }
                }
                let n = (y1 - y0) * (x1 - x0);
                out.put(ox as i64, oy as i64, sum.map(|s| ((s + n / 2) / n) as u8));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_keeps_pixels() {
        let mut img = RgbImage::new(7, 5, [10, 20, 30]);
        img.put(3, 2, [255, 0, 128]);
        img.fill_rect(0, 4, 7, 5, [1, 2, 3]);
        let bytes = img.encode_png();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let back = RgbImage::decode_png(&bytes).unwrap();
        assert_eq!(back, img);
        assert_eq!(img.encode_png(), bytes, "encoding is deterministic");
    }

    #[test]
    fn resize_averages_blocks_and_repeats_when_enlarging() {
        let mut img = RgbImage::new(4, 2, [0; 3]);
        img.fill_rect(0, 0, 2, 2, [200, 100, 0]);
        img.put(0, 0, [0, 0, 0]);
        let small = img.resize(2, 1);
        assert_eq!((small.width, small.height), (2, 1));
        assert_eq!(small.get(0, 0), [150, 75, 0]);
        assert_eq!(small.get(1, 0), [0, 0, 0]);
        let big = small.resize(4, 3);
        assert_eq!(big.get(1, 2), [150, 75, 0]);
        assert_eq!(big.get(2, 0), [0, 0, 0]);
        assert_eq!(img.resize(4, 2), img);
    }

    #[test]
    fn drawing_outside_is_clipped() {
        let mut img = RgbImage::new(3, 3, [0; 3]);
        img.put(-1, 0, [9; 3]);
        img.put(3, 3, [9; 3]);
        img.fill_rect(-5, -5, 1, 1, [7; 3]);
        assert_eq!(img.get(0, 0), [7; 3]);
        assert_eq!(img.data.iter().filter(|&&b| b != 0).count(), 3);
    }
}
