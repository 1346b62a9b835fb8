//! Colour maps as tables of sRGB control points at equal spacing, interpolated linearly between them.
//!
//! - `viridis`: the perceptually uniform map of matplotlib (van der Walt and Smith, 2015), from its
//!   eleven published samples at t = 0, 0.1, …, 1.
//! - `ocean`: deep navy through sea blue to white, for speed on water in the style of the HYSPH paper's
//!   figures (slow water dark, fast spray white). Our own control points, chosen so that lightness rises
//!   monotonically.

use serde::{Deserialize, Serialize};

/// A colour map over t ∈ [0, 1].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Colormap {
    #[default]
    Ocean,
    Viridis,
}

const VIRIDIS: [[u8; 3]; 11] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x24, 0x75],
    [0x41, 0x44, 0x87],
    [0x35, 0x5f, 0x8d],
    [0x2a, 0x78, 0x8e],
    [0x21, 0x91, 0x8c],
    [0x22, 0xa8, 0x84],
    [0x44, 0xbf, 0x70],
    [0x7a, 0xd1, 0x51],
    [0xbd, 0xdf, 0x26],
    [0xfd, 0xe7, 0x25],
];

const OCEAN: [[u8; 3]; 6] = [
    [3, 19, 54],
    [8, 58, 124],
    [24, 110, 181],
    [104, 176, 222],
    [190, 226, 244],
    [255, 255, 255],
];

impl Colormap {
    fn table(self) -> &'static [[u8; 3]] {
        match self {
            Colormap::Ocean => &OCEAN,
            Colormap::Viridis => &VIRIDIS,
        }
    }

    /// The colour at `t` (clamped to [0, 1]; NaN counts as 0) as sRGB components in [0, 1].
    pub fn sample_f32(self, t: f32) -> [f32; 3] {
        let table = self.table();
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let x = t * (table.len() - 1) as f32;
        let i = (x.floor() as usize).min(table.len() - 2);
        let f = x - i as f32;
        let (a, b) = (table[i], table[i + 1]);
        std::array::from_fn(|c| (a[c] as f32 + f * (b[c] as f32 - a[c] as f32)) / 255.0)
    }

    /// The colour at `t` as 8-bit sRGB.
    pub fn sample(self, t: f32) -> [u8; 3] {
        self.sample_f32(t).map(to_u8)
    }
}

/// [0, 1] → 0..=255, rounded, clamped.
pub fn to_u8(v: f32) -> u8 {
    (v * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

/// Relative luminance (Rec. 709 weights on the sRGB components), for tests and contrast decisions.
pub fn luma(c: [u8; 3]) -> f32 {
    luma_f32(c.map(|v| v as f32))
}

/// [`luma`] of components on any scale.
pub fn luma_f32(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_control_points() {
        assert_eq!(Colormap::Viridis.sample(0.0), [0x44, 0x01, 0x54]);
        assert_eq!(Colormap::Viridis.sample(0.5), [0x21, 0x91, 0x8c]);
        assert_eq!(Colormap::Viridis.sample(1.0), [0xfd, 0xe7, 0x25]);
        assert_eq!(Colormap::Ocean.sample(1.0), [255, 255, 255]);
        assert_eq!(Colormap::Ocean.sample(-3.0), Colormap::Ocean.sample(0.0));
        assert_eq!(
            Colormap::Ocean.sample(f32::NAN),
            Colormap::Ocean.sample(0.0)
        );
        assert_eq!(Colormap::Ocean.sample(7.0), [255, 255, 255]);
    }

    #[test]
    fn interpolates_between_points() {
        // Halfway between the first two viridis samples.
        let c = Colormap::Viridis.sample(0.05);
        let want = [70, 18, 100];
        for k in 0..3 {
            assert!(c[k].abs_diff(want[k]) <= 1, "{c:?} vs {want:?}");
        }
    }

    #[test]
    fn lightness_rises_monotonically() {
        for map in [Colormap::Ocean, Colormap::Viridis] {
            let (mut prev, mut prev8) = (-1.0, -1.0);
            for i in 0..=1000 {
                let t = i as f32 / 1000.0;
                let l = luma_f32(map.sample_f32(t));
                assert!(l > prev, "{map:?} gets darker at t = {t}");
                // Rounding to 8 bits may lose up to half a step per channel.
                let l8 = luma(map.sample(t));
                assert!(
                    l8 >= prev8 - 0.6,
                    "{map:?} in 8 bits gets darker at t = {t}"
                );
                prev = l;
                prev8 = l8.max(prev8);
            }
        }
    }

    #[test]
    fn names_in_toml() {
        #[derive(Deserialize)]
        struct T {
            map: Colormap,
        }
        let t: T = toml::from_str("map = \"viridis\"").unwrap();
        assert_eq!(t.map, Colormap::Viridis);
        assert!(toml::from_str::<T>("map = \"jet\"").is_err());
    }
}
