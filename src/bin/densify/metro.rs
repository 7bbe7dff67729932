//! `densify metro A B [--samples K] [--json]`: Metro error of B against the reference A.

use densify::metro::{metro, sample_points, Distances, MetroOptions, MetroReport, Sampling};
use densify::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The reference mesh (the original).
    a: PathBuf,
    /// The mesh to measure (e.g. a simplified version of A).
    b: PathBuf,
    /// Target number of samples per direction [default: 10 × the larger face count].
    #[arg(long, value_name = "K")]
    samples: Option<u64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Do not sample vertices (Metro's -v).
    #[arg(long)]
    no_vertex_samples: bool,
    /// Do not sample edges (Metro's -e).
    #[arg(long)]
    no_edge_samples: bool,
    /// Do not sample faces (Metro's -f).
    #[arg(long)]
    no_face_samples: bool,
    /// Also write the sample points, one `x y z` line each, to PREFIX.forward.xyz
    /// (samples of A) and PREFIX.backward.xyz (samples of B).
    #[arg(long, value_name = "PREFIX")]
    write_samples: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<()> {
    let a = crate::read_mesh(&args.a)?;
    let b = crate::read_mesh(&args.b)?;
    let options = MetroOptions {
        samples: args.samples,
        sampling: Sampling {
            vertices: !args.no_vertex_samples,
            edges: !args.no_edge_samples,
            faces: !args.no_face_samples,
        },
        ..MetroOptions::default()
    };
    let report = metro(&a, &b, &options).map_err(|e| match e {
        // Name the file the library's message is about.
        Error::Input(m) => Error::Input(
            m.replace(
                "reference mesh",
                &format!("reference mesh {}", args.a.display()),
            )
            .replace(
                "compared mesh",
                &format!("compared mesh {}", args.b.display()),
            ),
        ),
        e => e,
    })?;
    if let Some(prefix) = &args.write_samples {
        for (dir, mesh) in [("forward", &a), ("backward", &b)] {
            let pts = sample_points(mesh, report.target_samples, options.sampling)?;
            let mut path = prefix.clone().into_os_string();
            path.push(format!(".{dir}.xyz"));
            write_points(Path::new(&path), &pts)?;
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("JSON of plain values")
        );
    } else {
        print_text(&args, &report);
    }
    Ok(())
}

/// Writes to a temporary file next to `path` and renames it, so a failure never
/// leaves a partial file.
fn write_points(path: &Path, pts: &[[f64; 3]]) -> Result<()> {
    let io_err = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let result = (|| {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        for p in pts {
            writeln!(w, "{:e} {:e} {:e}", p[0], p[1], p[2])?;
        }
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io_err)
}

fn print_text(args: &Args, r: &MetroReport) {
    let line = |name: &str, d: &Distances, rel: &Distances, n: u64| {
        println!("{name}");
        println!("  max   {:.6e}  ({:.6e} of the diagonal)", d.max, rel.max);
        println!("  mean  {:.6e}  ({:.6e})", d.mean, rel.mean);
        println!("  rms   {:.6e}  ({:.6e})", d.rms, rel.rms);
        println!("  samples {n}");
    };
    println!("A (reference) {}", args.a.display());
    println!("B             {}", args.b.display());
    println!("bbox diagonal of A {:.6e}", r.bbox_diagonal);
    line(
        "forward  A -> B",
        &r.forward,
        &r.relative.forward,
        r.samples.forward,
    );
    line(
        "backward B -> A",
        &r.backward,
        &r.relative.backward,
        r.samples.backward,
    );
    println!(
        "hausdorff {:.6e}  ({:.6e} of the diagonal)",
        r.hausdorff, r.relative.hausdorff
    );
}
