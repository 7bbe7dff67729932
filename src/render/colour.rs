//! Colour maps (for scalar fields on the surface) and the colour bar that explains
//! one.
//!
//! A [`ColourMap`] is a list of stops, each an sRGB colour with an opacity, and is
//! interpolated between them in sRGB (as colour maps are designed). The opacity says
//! how much the map's colour replaces the material's albedo: the heat map is opaque,
//! a tint goes from transparent to the tint colour, so weights near 0 leave the clay
//! untouched.

use super::image::{hex, Image, Rgb};
use super::text::{self, Align};

/// One stop of a colour map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Position in [0, 1].
    pub at: f32,
    /// sRGB colour as 0xRRGGBB.
    pub srgb: u32,
    /// Opacity over the material's albedo, in [0, 1].
    pub opacity: f32,
}

/// A colour map: stops at increasing positions from 0 to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourMap {
    stops: Vec<Stop>,
    /// 256 precomputed entries (linear colour, opacity).
    table: Vec<(Rgb, f32)>,
}

const TABLE: usize = 256;

impl ColourMap {
    /// A map through `stops`; positions are sorted and clamped to [0, 1], and a
    /// map needs at least one stop (an empty list gives transparent black).
    pub fn new(mut stops: Vec<Stop>) -> ColourMap {
        for s in &mut stops {
            s.at = if s.at.is_nan() {
                0.0
            } else {
                s.at.clamp(0.0, 1.0)
            };
            s.opacity = if s.opacity.is_nan() {
                0.0
            } else {
                s.opacity.clamp(0.0, 1.0)
            };
        }
        stops.sort_by(|a, b| a.at.total_cmp(&b.at));
        let table = (0..TABLE)
            .map(|i| interpolate(&stops, i as f32 / (TABLE - 1) as f32))
            .collect();
        ColourMap { stops, table }
    }

    /// The stops.
    pub fn stops(&self) -> &[Stop] {
        &self.stops
    }

    /// Sequential heat map for errors: pale cream at 0 through yellow, orange and red
    /// to dark red at 1, opaque. Low values stay close to the clay, so the errors
    /// stand out; every stop is darker than the one before.
    pub fn heat() -> ColourMap {
        let s = |at, srgb| Stop {
            at,
            srgb,
            opacity: 1.0,
        };
        ColourMap::new(vec![
            s(0.0, 0xf4efe6),
            s(0.2, 0xfbd98c),
            s(0.4, 0xf9a94c),
            s(0.6, 0xec6a2f),
            s(0.8, 0xc62a25),
            s(1.0, 0x6e0a1e),
        ])
    }

    /// A tint: 0 leaves the albedo, 1 replaces it by `srgb` at `opacity`.
    pub fn tint(srgb: u32, opacity: f32) -> ColourMap {
        ColourMap::new(vec![
            Stop {
                at: 0.0,
                srgb,
                opacity: 0.0,
            },
            Stop {
                at: 1.0,
                srgb,
                opacity,
            },
        ])
    }

    /// Linear colour and opacity at `t` (clamped to [0, 1]; NaN gives opacity 0).
    #[inline]
    pub fn at(&self, t: f32) -> (Rgb, f32) {
        if t.is_nan() || self.table.is_empty() {
            return ([0.0; 3], 0.0);
        }
        let i = (t.clamp(0.0, 1.0) * (TABLE - 1) as f32 + 0.5) as usize;
        self.table[i.min(TABLE - 1)]
    }
}

fn interpolate(stops: &[Stop], t: f32) -> (Rgb, f32) {
    let Some(first) = stops.first() else {
        return ([0.0; 3], 0.0);
    };
    let srgb = |c: u32| {
        [
            (c >> 16 & 255) as f32,
            (c >> 8 & 255) as f32,
            (c & 255) as f32,
        ]
    };
    let (a, b) = match stops.iter().position(|s| s.at >= t) {
        Some(0) => (first, first),
        Some(i) => (&stops[i - 1], &stops[i]),
        None => (stops.last().unwrap_or(first), stops.last().unwrap_or(first)),
    };
    let u = if b.at > a.at {
        (t - a.at) / (b.at - a.at)
    } else {
        0.0
    };
    let (ca, cb) = (srgb(a.srgb), srgb(b.srgb));
    let mix: [f32; 3] = std::array::from_fn(|k| ca[k] + (cb[k] - ca[k]) * u);
    let packed = mix.map(|c| c.round().clamp(0.0, 255.0) as u32);
    (
        hex(packed[0] << 16 | packed[1] << 8 | packed[2]),
        a.opacity + (b.opacity - a.opacity) * u,
    )
}

/// A colour bar: the map's gradient with its range and unit, drawn beside a picture.
#[derive(Debug, Clone, PartialEq)]
pub struct ColourBar {
    /// The map the picture uses.
    pub map: ColourMap,
    /// Value at the bottom of the bar (map position 0).
    pub min: f64,
    /// Value at the top (map position 1).
    pub max: f64,
    /// Unit or description written above the bar, e.g. "% of diagonal".
    pub label: String,
}

/// Formats a value with three significant digits (no exponent for ordinary ranges).
pub fn format_value(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-4..=5).contains(&mag) {
        return format!("{v:.2e}");
    }
    let decimals = (2 - mag).max(0) as usize;
    format!("{v:.decimals$}")
}

impl ColourBar {
    /// Width the bar and its labels need in an image of height `h`.
    pub fn width_needed(&self, h: u32) -> u32 {
        let size = label_size(h);
        let labels = [
            format_value(self.max),
            format_value(0.5 * (self.min + self.max)),
            format_value(self.min),
        ];
        let lw = labels
            .iter()
            .map(|l| text::width(l, size))
            .fold(0.0, f32::max);
        let title = text::width(&self.label, size * 0.9);
        let bar = bar_width(h);
        (bar + size * 0.6 + lw).max(title).ceil() as u32 + (size * 1.2) as u32
    }

    /// Draws the bar into the column `[x0, x0 + width)` of `img`, vertically centred.
    pub fn draw(&self, img: &mut Image, x0: f32, width: f32, ink: Rgb) {
        let h = img.height;
        let size = label_size(h);
        let bar = bar_width(h);
        let top = h as f32 * 0.2;
        let bottom = h as f32 * 0.8;
        let x = x0 + (size * 0.6).max((width - self.width_needed(h) as f32) / 2.0);
        // The unit above the bar.
        text::draw(
            img,
            &self.label,
            x,
            top - size * 0.8,
            size * 0.9,
            ink,
            Align::Left,
        );
        // The gradient, one row at a time, top = max.
        let rows = (bottom - top).max(1.0);
        let mut y = top.floor();
        while y < bottom.ceil() {
            let t = 1.0 - ((y + 0.5 - top) / rows).clamp(0.0, 1.0);
            let (c, _) = self.map.at(t);
            let y1 = (y + 1.0).min(bottom);
            img.fill_rect(x, y.max(top), x + bar, y1, c, 1.0);
            y += 1.0;
        }
        // A thin frame and ticks with labels at max, middle and min.
        let line = (h as f32 / 512.0).max(1.0);
        img.fill_rect(x - line, top - line, x + bar + line, top, ink, 1.0);
        img.fill_rect(x - line, bottom, x + bar + line, bottom + line, ink, 1.0);
        img.fill_rect(x - line, top, x, bottom, ink, 1.0);
        img.fill_rect(x + bar, top, x + bar + line, bottom, ink, 1.0);
        let cap = text::ascent(size) * 0.72;
        for (frac, v) in [
            (0.0, self.max),
            (0.5, 0.5 * (self.min + self.max)),
            (1.0, self.min),
        ] {
            let ty = top + frac * (bottom - top);
            img.fill_rect(
                x + bar,
                ty - line / 2.0,
                x + bar + size * 0.3,
                ty + line / 2.0,
                ink,
                1.0,
            );
            text::draw(
                img,
                &format_value(v),
                x + bar + size * 0.45,
                ty + cap / 2.0,
                size,
                ink,
                Align::Left,
            );
        }
    }
}

fn label_size(h: u32) -> f32 {
    (h as f32 / 26.0).clamp(10.0, 40.0)
}

fn bar_width(h: u32) -> f32 {
    (h as f32 / 28.0).clamp(6.0, 48.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_interpolate_between_stops() {
        let m = ColourMap::tint(0x3080ff, 0.8);
        assert_eq!(m.at(0.0).1, 0.0);
        assert!((m.at(1.0).1 - 0.8).abs() < 1e-6);
        assert!((m.at(0.5).1 - 0.4).abs() < 0.01);
        assert_eq!(m.at(f32::NAN).1, 0.0);
        let h = ColourMap::heat();
        // Darker (less luminous) as the value rises.
        let lum = |c: Rgb| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
        let mut last = f32::INFINITY;
        for i in 0..=10 {
            let l = lum(h.at(i as f32 / 10.0).0);
            assert!(l < last, "step {i}");
            last = l;
        }
        assert_eq!(super::super::image::encode(h.at(0.0).0), [0xf4, 0xef, 0xe6]);
    }

    #[test]
    fn values_are_formatted_with_three_digits() {
        assert_eq!(format_value(0.0), "0");
        assert_eq!(format_value(0.01234), "0.0123");
        assert_eq!(format_value(1.5), "1.50");
        assert_eq!(format_value(123.4), "123");
        assert_eq!(format_value(1e-7), "1.00e-7");
    }
}
