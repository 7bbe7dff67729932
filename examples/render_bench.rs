//! Rendering speed: median time of `render::render` (framing, rasterising, shading;
//! no file I/O) and of the PNG encoding, for each coverage sample count.
//!
//!     cargo run --release --example render_bench -- MESH [--size 1024x1024]
//!         [--samples 1,2,3,4] [--repeat 7] [--view iso] [--wireframe]
//!
//! Prints one JSON line per sample count. Set `RAYON_NUM_THREADS` to fix the threads.

use densify::render::{self, Overlays, RenderOptions, View};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> densify::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut mesh_path = None;
    let (mut size, mut samples, mut repeat) = ((1024, 1024), vec![1, 2, 3, 4], 7);
    let (mut view, mut wireframe) = (View::Iso, false);
    let mut i = 0;
    while i < args.len() {
        let value = |i: usize| args.get(i + 1).cloned().unwrap_or_default();
        match args[i].as_str() {
            "--size" => size = render::parse_size(&value(i))?,
            "--samples" => {
                samples = value(i)
                    .split(',')
                    .map(|s| {
                        s.parse()
                            .map_err(|_| densify::Error::input("bad --samples"))
                    })
                    .collect::<densify::Result<_>>()?
            }
            "--repeat" => {
                repeat = value(i)
                    .parse()
                    .map_err(|_| densify::Error::input("bad --repeat"))?
            }
            "--view" => view = View::parse(&value(i))?,
            "--wireframe" => {
                wireframe = true;
                i -= 1;
            }
            p => {
                mesh_path = Some(p.to_string());
                i -= 1;
            }
        }
        i += 2;
    }
    let path = mesh_path.ok_or_else(|| densify::Error::input("usage: render_bench MESH [...]"))?;
    let mesh = densify::mesh::io::read(std::path::Path::new(&path))?;
    for &ss in &samples {
        let opts = RenderOptions {
            width: size.0,
            height: size.1,
            samples: ss,
            view,
            wireframe,
            ..RenderOptions::default()
        };
        let mut times = Vec::new();
        let mut png_times = Vec::new();
        let mut bytes = 0;
        for _ in 0..repeat {
            let t = Instant::now();
            let img = render::render(&mesh, &opts, &Overlays::default())?;
            times.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            bytes = img.to_png()?.len();
            png_times.push(t.elapsed().as_secs_f64());
        }
        println!(
            "{}",
            serde_json::json!({
                "mesh": path,
                "faces": mesh.face_count(),
                "size": format!("{}x{}", size.0, size.1),
                "samples_per_pixel": ss * ss,
                "threads": rayon::current_num_threads(),
                "render_median_s": median(times),
                "png_median_s": median(png_times),
                "png_bytes": bytes,
                "repeat": repeat,
            })
        );
    }
    Ok(())
}
