//! RGBA8 images: blending in linear light, PNG encoding and decoding (the `png`
//! crate), atomic writes.
//!
//! Pixels are stored as sRGB-encoded, straight (not premultiplied) RGBA8, row by row
//! from the top. Drawing code works in linear light ([`Rgb`] in 0..1) and converts at
//! the store; the conversion tables are built once.

use crate::mesh::io::write_atomic;
use crate::{Error, Result};
use std::path::Path;
use std::sync::OnceLock;

/// A linear-light RGB colour, components in 0..1.
pub type Rgb = [f32; 3];

/// Largest width or height accepted anywhere in the renderer.
pub const MAX_SIDE: u32 = 16384;

/// An RGBA8 image (sRGB, straight alpha), rows from the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes: R, G, B, A per pixel.
    pub pixels: Vec<u8>,
}

/// Checks a requested image size: both sides in 1..=[`MAX_SIDE`].
pub fn check_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return Err(Error::input(format!(
            "image size {width}x{height} is out of range (each side 1..={MAX_SIDE} pixels)"
        )));
    }
    Ok(())
}

impl Image {
    /// An image filled with one opaque colour (linear light).
    pub fn filled(width: u32, height: u32, colour: Rgb) -> Image {
        let px = encode(colour);
        let mut pixels = Vec::with_capacity(width as usize * height as usize * 4);
        for _ in 0..width as usize * height as usize {
            pixels.extend_from_slice(&[px[0], px[1], px[2], 255]);
        }
        Image {
            width,
            height,
            pixels,
        }
    }

    /// The RGBA bytes of pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = (y as usize * self.width as usize + x as usize) * 4;
        [
            self.pixels[i],
            self.pixels[i + 1],
            self.pixels[i + 2],
            self.pixels[i + 3],
        ]
    }

    /// Blends `colour` (linear light) over pixel (x, y) with coverage `alpha` in 0..1,
    /// in linear light. Pixels outside the image are ignored.
    pub fn blend(&mut self, x: i64, y: i64, colour: Rgb, alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 || alpha <= 0.0 {
            return;
        }
        // Straight-alpha "over": the colours weighted by their alphas.
        let a = alpha.min(1.0);
        let i = (y as usize * self.width as usize + x as usize) * 4;
        let t = tables();
        let under_a = self.pixels[i + 3] as f32 / 255.0;
        let out_a = a + under_a * (1.0 - a);
        for (k, c) in colour.iter().enumerate() {
            let under = t.to_linear[self.pixels[i + k] as usize];
            self.pixels[i + k] = encode_channel((c * a + under * under_a * (1.0 - a)) / out_a);
        }
        self.pixels[i + 3] = (out_a * 255.0 + 0.5) as u8;
    }

    /// Fills the axis-aligned rectangle `[x0, x1) × [y0, y1)` (pixel units, fractional
    /// edges anti-aliased) with `colour`.
    pub fn fill_rect(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, colour: Rgb, alpha: f32) {
        let (xa, xb) = (x0.floor() as i64, x1.ceil() as i64);
        let (ya, yb) = (y0.floor() as i64, y1.ceil() as i64);
        for y in ya..yb {
            let cy = overlap(y as f32, y0, y1);
            for x in xa..xb {
                let c = cy * overlap(x as f32, x0, x1);
                self.blend(x, y, colour, c * alpha);
            }
        }
    }

    /// Copies `other` into this image with its top-left corner at (x, y); parts
    /// outside are clipped.
    pub fn paste(&mut self, other: &Image, x: i64, y: i64) {
        for sy in 0..other.height as i64 {
            let ty = y + sy;
            if ty < 0 || ty >= self.height as i64 {
                continue;
            }
            for sx in 0..other.width as i64 {
                let tx = x + sx;
                if tx < 0 || tx >= self.width as i64 {
                    continue;
                }
                let s = ((sy as usize) * other.width as usize + sx as usize) * 4;
                let d = ((ty as usize) * self.width as usize + tx as usize) * 4;
                self.pixels[d..d + 4].copy_from_slice(&other.pixels[s..s + 4]);
            }
        }
    }

    /// Draws `other` over this image with its top-left corner at (x, y), using its
    /// alpha as coverage (in linear light); parts outside are clipped.
    pub fn composite(&mut self, other: &Image, x: i64, y: i64) {
        let t = tables();
        for sy in 0..other.height as i64 {
            for sx in 0..other.width as i64 {
                let s = ((sy as usize) * other.width as usize + sx as usize) * 4;
                let a = other.pixels[s + 3];
                if a == 0 {
                    continue;
                }
                let c = [
                    t.to_linear[other.pixels[s] as usize],
                    t.to_linear[other.pixels[s + 1] as usize],
                    t.to_linear[other.pixels[s + 2] as usize],
                ];
                self.blend(x + sx, y + sy, c, a as f32 / 255.0);
            }
        }
    }

    /// The image as PNG bytes (8-bit RGBA, sRGB chunk, deterministic). Images up to
    /// 256 K pixels (thumbnails, reference images) are compressed harder; larger ones
    /// with the fast encoder, which is several times quicker at a few percent more
    /// bytes.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
            let small = self.width as u64 * self.height as u64 <= 1 << 18;
            enc.set_compression(if small {
                png::Compression::High
            } else {
                png::Compression::Fast
            });
            let mut w = enc
                .write_header()
                .map_err(|e| Error::input(format!("PNG encoding failed: {e}")))?;
            w.write_image_data(&self.pixels)
                .map_err(|e| Error::input(format!("PNG encoding failed: {e}")))?;
            w.finish()
                .map_err(|e| Error::input(format!("PNG encoding failed: {e}")))?;
        }
        Ok(out)
    }

    /// Writes the image as PNG, atomically (temporary file in the same folder, then
    /// rename).
    pub fn write_png(&self, path: &Path) -> Result<()> {
        write_atomic(path, &self.to_png()?)
    }

    /// Decodes an 8-bit RGB or RGBA PNG (as this module writes them; used to compare
    /// with reference images).
    pub fn from_png(bytes: &[u8], path: &Path) -> Result<Image> {
        let err = |m: String| Error::Parse {
            path: path.to_path_buf(),
            line: None,
            message: m,
        };
        let mut dec = png::Decoder::new(std::io::Cursor::new(bytes));
        dec.set_transformations(png::Transformations::EXPAND);
        let mut reader = dec.read_info().map_err(|e| err(format!("bad PNG: {e}")))?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| err("PNG too large".into()))?;
        let mut buf = vec![0; size];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| err(format!("bad PNG: {e}")))?;
        if info.bit_depth != png::BitDepth::Eight {
            return Err(err(format!("{:?} PNG; 8-bit expected", info.bit_depth)));
        }
        let (w, h) = (info.width, info.height);
        let n = w as usize * h as usize;
        let pixels = match info.color_type {
            png::ColorType::Rgba => buf[..n * 4].to_vec(),
            png::ColorType::Rgb => buf[..n * 3]
                .chunks_exact(3)
                .flat_map(|c| [c[0], c[1], c[2], 255])
                .collect(),
            other => return Err(err(format!("{other:?} PNG; RGB or RGBA expected"))),
        };
        Ok(Image {
            width: w,
            height: h,
            pixels,
        })
    }
}

/// Length of `[p, p + 1) ∩ [a, b)`.
fn overlap(p: f32, a: f32, b: f32) -> f32 {
    ((p + 1.0).min(b) - p.max(a)).clamp(0.0, 1.0)
}

struct Tables {
    /// sRGB byte → linear.
    to_linear: [f32; 256],
    /// Linear in 4096 steps → sRGB byte.
    to_srgb: Vec<u8>,
}

const SRGB_STEPS: usize = 4096;

fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(|| {
        let mut to_linear = [0f32; 256];
        for (i, v) in to_linear.iter_mut().enumerate() {
            *v = srgb_to_linear(i as f32 / 255.0);
        }
        let to_srgb = (0..=SRGB_STEPS)
            .map(|i| (linear_to_srgb(i as f32 / SRGB_STEPS as f32) * 255.0 + 0.5) as u8)
            .collect();
        Tables { to_linear, to_srgb }
    })
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// One linear channel to an sRGB byte (clamped; NaN gives 0).
#[inline]
pub fn encode_channel(c: f32) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    tables().to_srgb[(c * SRGB_STEPS as f32 + 0.5) as usize]
}

/// A linear colour to sRGB bytes.
#[inline]
pub fn encode(c: Rgb) -> [u8; 3] {
    [
        encode_channel(c[0]),
        encode_channel(c[1]),
        encode_channel(c[2]),
    ]
}

/// An sRGB hex colour (`0xRRGGBB`) in linear light.
pub fn hex(rgb: u32) -> Rgb {
    let t = tables();
    [
        t.to_linear[(rgb >> 16 & 0xff) as usize],
        t.to_linear[(rgb >> 8 & 0xff) as usize],
        t.to_linear[(rgb & 0xff) as usize],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_every_byte() {
        let t = tables();
        for b in 0..=255u8 {
            assert_eq!(encode_channel(t.to_linear[b as usize]), b);
        }
        assert_eq!(encode(hex(0x3a7fd0)), [0x3a, 0x7f, 0xd0]);
    }

    #[test]
    fn png_round_trip_is_exact() {
        let mut img = Image::filled(5, 3, hex(0x808080));
        img.blend(1, 1, [1.0, 0.0, 0.0], 1.0);
        img.fill_rect(2.5, 0.0, 4.0, 3.0, [0.0, 0.0, 1.0], 1.0);
        let bytes = img.to_png().unwrap();
        let back = Image::from_png(&bytes, Path::new("x.png")).unwrap();
        assert_eq!(back, img);
        assert_eq!(img.pixel(1, 1), [255, 0, 0, 255]);
        // Half coverage of pixel 2, full coverage of pixel 3.
        assert_eq!(img.pixel(3, 0), [0, 0, 255, 255]);
        let half = img.pixel(2, 0);
        assert!(half[2] > 0x80 && half[0] < 0x80, "{half:?}");
    }

    #[test]
    fn blending_over_transparent_keeps_the_colour_and_adds_alpha() {
        let mut img = Image {
            width: 1,
            height: 1,
            pixels: vec![0; 4],
        };
        img.blend(0, 0, [1.0, 0.0, 0.0], 0.5);
        assert_eq!(img.pixel(0, 0), [255, 0, 0, 128]);
        img.blend(0, 0, [0.0, 0.0, 1.0], 1.0);
        assert_eq!(img.pixel(0, 0), [0, 0, 255, 255]);
    }

    #[test]
    fn sizes_out_of_range_are_refused() {
        assert!(check_size(0, 10).is_err());
        assert!(check_size(10, MAX_SIDE + 1).is_err());
        assert!(check_size(1, 1).is_ok());
        assert!(Image::from_png(b"not a png", Path::new("x.png")).is_err());
    }
}
