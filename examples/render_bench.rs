//! Rendering speed: median time of `render::render` (framing, rasterising, shading;
//! no file I/O), its CPU time, and the PNG encoding, for each coverage sample count;
//! parsing the mesh file from memory is timed in the same run as a yardstick.
//!
//!     cargo run --release --example render_bench -- MESH [--size 1024x1024]
//!         [--samples 1,2,3,4] [--repeat 7] [--view iso] [--wireframe]
//!
//! Prints one JSON line per sample count. Set `RAYON_NUM_THREADS` to fix the threads.

use densify::render::{self, Overlays, RenderOptions, View};
use std::time::Instant;

/// CPU seconds of this process so far (user + system, all threads; Linux).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name, which is in parentheses.
    let rest = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|x| x.parse().unwrap_or(0.0))
        .collect();
    // utime and stime are fields 14 and 15 of the whole line, in clock ticks (100/s).
    (f.get(11).unwrap_or(&0.0) + f.get(12).unwrap_or(&0.0)) / 100.0
}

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
    let path_ref = std::path::Path::new(&path);
    let bytes = std::fs::read(path_ref).map_err(|source| densify::Error::Io {
        path: path_ref.to_path_buf(),
        source,
    })?;
    // Yardstick measured in the same run: parsing the file from memory.
    let mut parse = Vec::new();
    let mut mesh = None;
    for _ in 0..repeat {
        let t = Instant::now();
        mesh = Some(densify::mesh::io::read_bytes(&bytes, path_ref)?);
        parse.push(t.elapsed().as_secs_f64());
    }
    let parse = median(parse);
    let mesh = mesh.ok_or_else(|| densify::Error::input("--repeat must be at least 1"))?;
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
        let mut cpu = 0.0;
        for _ in 0..repeat {
            let t = Instant::now();
            let c = cpu_seconds();
            let img = render::render(&mesh, &opts, &Overlays::default())?;
            cpu += cpu_seconds() - c;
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
                "render_cpu_mean_s": cpu / repeat as f64,
                "load_average": std::fs::read_to_string("/proc/loadavg").unwrap_or_default().split_whitespace().next().unwrap_or("").to_string(),
                "png_median_s": median(png_times),
                "parse_median_s": parse,
                "png_bytes": bytes,
                "repeat": repeat,
            })
        );
    }
    Ok(())
}
