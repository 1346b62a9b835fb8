//! Displacement maps as OpenEXR files (through the `exr` crate): one single-part scanline image of N × N
//! pixels with four half-float channels R, G, B, A, ZIP-compressed in blocks of 16 lines, written
//! atomically. Pixel (i, j) of the caller's grid, index j N + i, is column i of the row j counted from the
//! bottom (scanline N − 1 − j from the top), so a texture sampler that puts v = 0 at the bottom, as
//! Blender's does, finds grid point (i, j) at (u, v) = ((i + ½)/N, (j + ½)/N).

use super::atomic;
use exr::prelude::*;
use std::io::{self, Cursor};
use std::path::Path;

/// Four channels of an N × N grid, index j N + i, and what the file's header says of them.
pub struct Channels<'a> {
    pub n: usize,
    pub r: &'a [f32],
    pub g: &'a [f32],
    pub b: &'a [f32],
    pub a: &'a [f32],
    /// The layer's name in the header (e.g. "ocean cascade 0").
    pub name: &'a str,
    /// A comment for the header: what the channels hold.
    pub comment: &'a str,
}

/// The file's bytes. The same channels give the same bytes (compression runs on one thread).
pub fn encode(c: &Channels) -> io::Result<Vec<u8>> {
    let n = c.n;
    for ch in [c.r, c.g, c.b, c.a] {
        if ch.len() != n * n {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("a channel has {} values for {n} × {n} pixels", ch.len()),
            ));
        }
    }
    let pixel = |p: Vec2<usize>| {
        let idx = (n - 1 - p.y()) * n + p.x();
        (
            f16::from_f32(c.r[idx]),
            f16::from_f32(c.g[idx]),
            f16::from_f32(c.b[idx]),
            f16::from_f32(c.a[idx]),
        )
    };
    let mut attributes = LayerAttributes::named(c.name);
    attributes.comments = Some(Text::from(c.comment));
    attributes.software_name = Some(Text::from(
        format!("hysph {}", env!("CARGO_PKG_VERSION")).as_str(),
    ));
    let layer = Layer::new(
        (n, n),
        attributes,
        Encoding::SMALL_LOSSLESS,
        SpecificChannels::rgba(pixel),
    );
    let mut bytes = Cursor::new(Vec::new());
    Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(&mut bytes)
        .map_err(|e| io::Error::other(e.to_string()))?;
    Ok(bytes.into_inner())
}

/// Writes the channels to `path` atomically.
pub fn write(path: &Path, c: &Channels) -> io::Result<()> {
    atomic::write_bytes(path, &encode(c)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The four channels of an EXR written by [`write`] (as f32, in the grid's index order).
    fn read(path: &Path) -> anyhow::Result<(usize, [Vec<f32>; 4])> {
        let image = read_first_rgba_layer_from_file(
            path,
            |size, _| {
                let n = size.width();
                (n, vec![[0f32; 4]; n * size.height()])
            },
            |(n, px): &mut (usize, Vec<[f32; 4]>),
             p: Vec2<usize>,
             (r, g, b, a): (f32, f32, f32, f32)| {
                let rows = px.len() / *n;
                px[(rows - 1 - p.y()) * *n + p.x()] = [r, g, b, a];
            },
        )?;
        let (n, px) = image.layer_data.channel_data.pixels;
        let channel = |k: usize| px.iter().map(|p| p[k]).collect::<Vec<_>>();
        Ok((n, [channel(0), channel(1), channel(2), channel(3)]))
    }

    #[test]
    fn channels_come_back_in_grid_order_within_half_precision() {
        let n = 8;
        let field = |k: f32| (0..n * n).map(|p| k * p as f32 - 3.0).collect::<Vec<_>>();
        let (r, g, b, a) = (field(0.01), field(-0.02), field(0.5), field(1.0));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.exr");
        let c = Channels {
            n,
            r: &r,
            g: &g,
            b: &b,
            a: &a,
            name: "test",
            comment: "a test",
        };
        write(&path, &c).unwrap();
        assert_eq!(encode(&c).unwrap(), std::fs::read(&path).unwrap());
        let (m, back) = read(&path).unwrap();
        assert_eq!(m, n);
        for (want, got) in [&r, &g, &b, &a].iter().zip(&back) {
            for (w, g) in want.iter().zip(got) {
                assert!((w - g).abs() <= 1e-3 * w.abs().max(1.0), "{w} {g}");
            }
        }
        let short = Channels { r: &r[1..], ..c };
        assert!(encode(&short).is_err());
    }
}
