//! `densify simplify MESH (--faces N | --ratio R | --max-error E) [--error-stat S]
//! [--metro-samples N] [--lock-vertices FILE | --detector NAME] [--ring auto|0..4]
//! [--strict-freeze] [--normal-weight W] [--uv-weight W] [--block-faces N]
//! [--block-share S] -o OUT [--json]`.

use densify::detect;
use densify::mesh::{frozen_faces, io, Topology};
use densify::simplify::bounded::{metro_options, simplify_within_error, ErrorStat};
use densify::simplify::{simplify, SimplifyOptions};
use densify::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args)]
#[command(group(
    clap::ArgGroup::new("budget")
        .required(true)
        .multiple(true)
        .args(["faces", "ratio", "max_error"])
))]
pub struct Args {
    /// Input mesh (OBJ, glTF/GLB, PLY, OFF, STL).
    mesh: PathBuf,
    /// Face budget, frozen faces included (with --max-error: the fewest faces allowed).
    #[arg(long, conflicts_with = "ratio")]
    faces: Option<usize>,
    /// Face budget as a fraction of the input faces, in (0, 1].
    #[arg(long)]
    ratio: Option<f64>,
    /// Stop at the fewest faces whose Metro error (both directions, see --error-stat)
    /// stays within this fraction of the bounding-box diagonal, e.g. 0.001.
    #[arg(long, value_name = "E")]
    max_error: Option<f64>,
    /// The error --max-error bounds: mean, rms or max (Hausdorff, measured with Metro's
    /// vertex, edge and face samples).
    #[arg(long, default_value = "mean", value_name = "S")]
    error_stat: String,
    /// Metro samples per direction for --max-error.
    #[arg(long, default_value_t = densify::simplify::bounded::DEFAULT_METRO_SAMPLES, value_name = "N")]
    metro_samples: u64,
    /// JSON file with the vertices of interest: an array of input vertex indices, or an
    /// object with a `vertices` array (as `densify detect --json` prints). The n-ring
    /// faces around them are frozen.
    #[arg(long, value_name = "FILE", conflicts_with = "detector")]
    lock_vertices: Option<PathBuf>,
    /// Detect the vertices of interest with this detector (`ng`, `random`, `ms`, `sp`,
    /// `3dh`, `3ds`, `sdc`, `hks`) and freeze their n-ring faces, in one go.
    #[arg(long, value_name = "NAME")]
    detector: Option<String>,
    /// Seed of the detector.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Number of points the `random` detector draws.
    #[arg(long, default_value_t = 100)]
    random_points: usize,
    /// Ring size n of the frozen faces: 0 (nothing frozen) to 4, or `auto`: 1 below 3500
    /// target faces, 2 for 3500–5500, 3 above (1 with --max-error and no budget).
    #[arg(long, default_value = "auto")]
    ring: String,
    /// Collapse only edges with both ends free (default: free vertices may also
    /// collapse onto the frozen border, which stays in place).
    #[arg(long)]
    strict_freeze: bool,
    /// Weight of normal errors in the costs (0: geometry only, normals interpolated).
    /// A unit normal change costs like this many bounding-box diagonals of distance.
    #[arg(long, default_value_t = densify::simplify::DEFAULT_NORMAL_WEIGHT)]
    normal_weight: f64,
    /// Weight of UV errors in the costs (0: geometry only, UVs interpolated). A change
    /// of the whole UV extent costs like this many bounding-box diagonals.
    #[arg(long, default_value_t = densify::simplify::DEFAULT_UV_WEIGHT)]
    uv_weight: f64,
    /// Faces per parallel block, about: meshes of at least twice this many faces are
    /// cut into blocks whose interiors collapse in parallel, in two rounds, before one
    /// global pass (0: always one piece).
    #[arg(long, default_value_t = densify::simplify::Partition::default().block_faces, value_name = "N")]
    block_faces: usize,
    /// How far the parallel blocks go: the first round to S times the budget, the
    /// second to 1 + (S - 1) / 10 times (at least 1; higher leaves more to the global
    /// pass).
    /// Above an eighth of the faces, the part above the budget is scaled down to a
    /// seventh of the faces to remove.
    #[arg(long, default_value_t = densify::simplify::Partition::default().share, value_name = "S")]
    block_share: f64,
    /// Output mesh; the format follows the extension.
    #[arg(short, long)]
    output: PathBuf,
    /// Print one JSON object with the counts and timing.
    #[arg(long)]
    json: bool,
}

/// The paper's ring rule.
fn auto_ring(target: usize) -> usize {
    if target < 3500 {
        1
    } else if target <= 5500 {
        2
    } else {
        3
    }
}

fn read_vertices(path: &Path) -> Result<Vec<u32>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let parse_err = |message: String| Error::Parse {
        path: path.to_path_buf(),
        line: None,
        message,
    };
    let v: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| parse_err(format!("not JSON: {e}")))?;
    let arr = match &v {
        serde_json::Value::Array(a) => a,
        serde_json::Value::Object(o) => match o.get("vertices") {
            Some(serde_json::Value::Array(a)) => a,
            _ => return Err(parse_err("object has no `vertices` array".into())),
        },
        _ => {
            return Err(parse_err(
                "expected an array of vertex indices or an object with `vertices`".into(),
            ))
        }
    };
    arr.iter()
        .map(|x| {
            x.as_u64()
                .and_then(|i| u32::try_from(i).ok())
                .ok_or_else(|| parse_err(format!("{x} is not a vertex index")))
        })
        .collect()
}

pub fn run(args: Args) -> Result<()> {
    let mesh = crate::read_mesh(&args.mesh)?;
    let nf = mesh.faces.len();
    let mut opts = SimplifyOptions::default()
        .strict_freeze(args.strict_freeze)
        .attribute_weights(args.normal_weight, args.uv_weight);
    opts.partition = densify::simplify::Partition {
        block_faces: args.block_faces,
        share: args.block_share,
    };
    opts = match (args.faces, args.ratio) {
        (Some(n), _) => opts.faces(n),
        (None, Some(r)) if r > 0.0 && r <= 1.0 => opts.ratio(r),
        (None, Some(r)) => return Err(Error::input(format!("--ratio {r} is not in (0, 1]"))),
        // Only an error bound: no floor.
        (None, None) => opts.faces(0),
    };
    let stat = ErrorStat::parse(&args.error_stat)?;
    if args.metro_samples == 0 {
        return Err(Error::input("--metro-samples must be at least 1"));
    }
    let target = opts.target_faces(nf);
    let ring = match args.ring.as_str() {
        "auto" => auto_ring(target),
        s => match s.parse::<usize>() {
            Ok(n) if n <= 4 => n,
            _ => {
                return Err(Error::input(format!(
                    "--ring {s}: expected auto or 0, 1, 2, 3, 4"
                )))
            }
        },
    };
    let seeds = match (&args.lock_vertices, &args.detector) {
        (Some(p), _) => {
            let seeds = read_vertices(p)?;
            if let Some(&bad) = seeds
                .iter()
                .find(|&&s| s as usize >= mesh.file_vertex_count)
            {
                return Err(Error::input(format!(
                    "{}: vertex {bad} out of range (the mesh has {} vertices)",
                    p.display(),
                    mesh.file_vertex_count
                )));
            }
            Some(seeds)
        }
        (None, Some(name)) => {
            let detector = detect::by_name(name, args.seed, args.random_points)?;
            let found = detector.detect(&mesh)?;
            log::info!(
                "{name}: {} interest vertices in {:.3} s",
                found.vertices.len(),
                found.seconds
            );
            Some(found.vertices)
        }
        (None, None) => None,
    };
    let frozen = match seeds {
        None => Vec::new(),
        Some(seeds) => {
            let topo = Topology::build(&mesh)?;
            frozen_faces(&topo, &mesh.weld, &seeds, ring)?
        }
    };
    let t0 = Instant::now();
    let (out, bounded) = match args.max_error {
        None => (simplify(&mesh, &frozen, &opts)?, None),
        Some(e) => {
            let metro = metro_options(args.metro_samples, stat);
            let b = simplify_within_error(&mesh, &frozen, &opts, e, stat, &metro)?;
            (b.simplified, Some((e, b.error, b.probes.len())))
        }
    };
    let seconds = t0.elapsed().as_secs_f64();
    io::write(&args.output, &out.mesh)?;
    if args.json {
        let mut v = serde_json::json!({
            "faces_in": out.faces_in,
            "faces_out": out.faces_out,
            "target": out.target,
            "frozen_faces": out.frozen_faces,
            "ring": ring,
            "target_reached": out.target_reached,
            "reason": out.reason,
            "quadric_error": out.error,
            "vertices_out": out.mesh.file_vertex_count,
            "blocks": out.blocks,
            "seconds": seconds,
        });
        if let Some((bound, error, probes)) = bounded {
            v["max_error"] = bound.into();
            v["error_stat"] = serde_json::to_value(stat).unwrap_or_default();
            v["error"] = error.into();
            v["metro_probes"] = probes.into();
        }
        println!("{v}");
    } else {
        println!(
            "{} -> {} faces ({} frozen, ring {}) in {:.3} s",
            out.faces_in, out.faces_out, out.frozen_faces, ring, seconds
        );
        if let Some((bound, error, probes)) = bounded {
            println!(
                "{} error {error:.3e} of the diagonal (bound {bound:.3e}, {probes} Metro probes)",
                args.error_stat
            );
        }
    }
    if let Some(r) = &out.reason {
        eprintln!("densify: target {} not reached: {r}", out.target);
    }
    Ok(())
}
