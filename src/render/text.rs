//! Captions: one line of text in the bundled Noto Sans Regular (from the
//! `ttf-noto-sans` crate; licence in `assets/SOURCES.md`), laid out with the font's
//! advances and kerning and rasterised with anti-aliasing by `ab_glyph`.

use super::image::{Image, Rgb};
use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use std::sync::OnceLock;

fn font() -> &'static FontRef<'static> {
    static F: OnceLock<FontRef<'static>> = OnceLock::new();
    F.get_or_init(|| {
        // The font is compiled in; failing to parse it is a build defect caught by
        // the tests, not a run-time condition.
        FontRef::try_from_slice(ttf_noto_sans::REGULAR).expect("the bundled font parses")
    })
}

/// Horizontal alignment of a line relative to its anchor x.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// The line starts at x.
    Left,
    /// The line is centred on x.
    Centre,
    /// The line ends at x.
    Right,
}

/// Width in pixels of `text` at `size` pixels (em height).
pub fn width(text: &str, size: f32) -> f32 {
    let f = font().as_scaled(PxScale::from(size));
    let mut w = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let g = f.glyph_id(c);
        if let Some(p) = prev {
            w += f.kern(p, g);
        }
        w += f.h_advance(g);
        prev = Some(g);
    }
    w
}

/// Ascent of the font at `size` pixels: the height above the baseline of the
/// tallest glyphs.
pub fn ascent(size: f32) -> f32 {
    font().as_scaled(PxScale::from(size)).ascent()
}

/// Draws one line of `text` with its baseline at `y`, aligned on `x`, in `colour`
/// (linear light). Characters the font lacks are drawn as its missing-glyph box.
pub fn draw(img: &mut Image, text: &str, x: f32, y: f32, size: f32, colour: Rgb, align: Align) {
    let scale = PxScale::from(size);
    let f = font().as_scaled(scale);
    let w = width(text, size);
    let mut pen = match align {
        Align::Left => x,
        Align::Centre => x - w / 2.0,
        Align::Right => x - w,
    };
    let mut prev = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            pen += f.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scale, point(pen, y));
        pen += f.h_advance(id);
        prev = Some(id);
        if let Some(outline) = font().outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|gx, gy, cov| {
                img.blend(
                    b.min.x as i64 + gx as i64,
                    b.min.y as i64 + gy as i64,
                    colour,
                    cov,
                );
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_font_has_the_caption_characters() {
        for c in "LOD0123456789 · faces err % ×—abcdefghijklmnopqrstuvwxyz".chars() {
            assert_ne!(font().glyph_id(c).0, 0, "no glyph for {c:?}");
        }
        assert!(width("LOD0", 20.0) > width("L", 20.0));
        assert!(ascent(20.0) > 10.0);
    }

    #[test]
    fn text_is_drawn_where_it_is_anchored() {
        let mut img = Image::filled(80, 30, [1.0; 3]);
        draw(&mut img, "Hi", 40.0, 20.0, 16.0, [0.0; 3], Align::Centre);
        let dark: Vec<u32> = (0..80)
            .filter(|&x| (0..30).any(|y| img.pixel(x, y)[0] < 128))
            .collect();
        assert!(!dark.is_empty());
        let (lo, hi) = (dark[0], *dark.last().unwrap());
        assert!(lo > 25 && hi < 55 && lo < 40 && hi > 40, "{lo}..{hi}");
        // Nothing below the baseline for these letters (beyond anti-aliasing).
        assert!((0..80).all(|x| img.pixel(x, 22)[0] > 200));
    }
}
