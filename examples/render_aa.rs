//! Anti-aliasing error of each coverage sample count: a `SIZE`-pixel picture at 1 to 4
//! samples per pixel axis against a reference with 32 × 32 samples per pixel (the
//! picture rendered 8 times larger at 4 × 4 samples, box-filtered down in linear
//! light). Prints, per sample count, the RMS and largest difference in 8-bit sRGB
//! levels over the pixels where the reference is neither pure background nor
//! interior (the silhouette and creases: where anti-aliasing matters).
//!
//!     cargo run --release --example render_aa -- MESH [SIZE] [--view iso] [--flat]

use densify::render::{self, Overlays, RenderOptions, Shading, View};

fn to_linear(b: u8) -> f64 {
    let c = b as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn to_srgb(c: f64) -> f64 {
    let c = c.clamp(0.0, 1.0);
    255.0
        * if c <= 0.003_130_8 {
            c * 12.92
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        }
}

fn main() -> densify::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .ok_or_else(|| densify::Error::input("usage: render_aa MESH [SIZE] [--view V] [--flat]"))?;
    let size: u32 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(128);
    let view = match args.iter().position(|a| a == "--view") {
        Some(i) => View::parse(args.get(i + 1).map_or("", |s| s.as_str()))?,
        None => View::Iso,
    };
    let shading = if args.iter().any(|a| a == "--flat") {
        Shading::Flat
    } else {
        Shading::Smooth
    };
    let mesh = densify::mesh::io::read(std::path::Path::new(path))?;
    let base = RenderOptions {
        width: size,
        height: size,
        view,
        shading,
        ..RenderOptions::default()
    };
    let camera = render::frame(&[&mesh], &base, 0)?;
    const K: u32 = 8;
    let big = render::render(
        &mesh,
        &RenderOptions {
            width: size * K,
            height: size * K,
            samples: 4,
            camera: Some(camera.scaled(K as f64)),
            ..base.clone()
        },
        &Overlays::default(),
    )?;
    // Box filter in linear light; also the sample coverage of each pixel, to find
    // the pixels on edges (neither all background nor all surface in the big image).
    let n = (size * size) as usize;
    let mut reference = vec![[0f64; 3]; n];
    let mut edge = vec![false; n];
    let plain = render::render(
        &mesh,
        &RenderOptions {
            width: size * K,
            height: size * K,
            samples: 1,
            background: render::Background::Transparent,
            camera: Some(camera.scaled(K as f64)),
            ..base.clone()
        },
        &Overlays::default(),
    )?;
    for y in 0..size {
        for x in 0..size {
            let mut acc = [0f64; 3];
            let mut covered = 0;
            for j in 0..K {
                for i in 0..K {
                    let p = big.pixel(x * K + i, y * K + j);
                    for c in 0..3 {
                        acc[c] += to_linear(p[c]);
                    }
                    covered += (plain.pixel(x * K + i, y * K + j)[3] > 0) as u32;
                }
            }
            let i = (y * size + x) as usize;
            reference[i] = acc.map(|a| to_srgb(a / (K * K) as f64));
            edge[i] = covered > 0 && covered < K * K;
        }
    }
    let edges = edge.iter().filter(|&&e| e).count();
    for ss in 1..=4 {
        let img = render::render(
            &mesh,
            &RenderOptions {
                samples: ss,
                camera: Some(camera),
                ..base.clone()
            },
            &Overlays::default(),
        )?;
        let (mut sum, mut worst) = (0f64, 0f64);
        for i in 0..n {
            if !edge[i] {
                continue;
            }
            let p = img.pixel(i as u32 % size, i as u32 / size);
            for c in 0..3 {
                let d = p[c] as f64 - reference[i][c];
                sum += d * d;
                worst = worst.max(d.abs());
            }
        }
        println!(
            "{}",
            serde_json::json!({
                "mesh": path,
                "size": size,
                "samples_per_pixel": ss * ss,
                "edge_pixels": edges,
                "rms_levels": (sum / (3 * edges.max(1)) as f64).sqrt(),
                "max_levels": worst,
            })
        );
    }
    Ok(())
}
