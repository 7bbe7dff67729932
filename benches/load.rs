//! Loading and adjacency: reads a mesh file (default: ogre.obj of the shared meshes)
//! with densify and builds its `Topology`, interleaved with tobj loading the same bytes
//! as the peer; prints the median of each over the runs.
//!
//!     cargo bench --bench load -- [MESH] [RUNS]
//!
//! Timings are of in-memory parsing (the file is read once up front), so the disk
//! does not enter into it.

use densify::mesh::io::{self, Format};
use densify::mesh::Topology;
use std::path::PathBuf;
use std::time::Instant;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    let path = PathBuf::from(
        args.first()
            .cloned()
            .unwrap_or_else(|| "/work/shared/meshes/ogre.obj".into()),
    );
    let runs: usize = args.get(1).and_then(|r| r.parse().ok()).unwrap_or(9);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("load bench: cannot read {}: {e}", path.display());
            std::process::exit(1);
        }
    };
    let format = io::detect(&path, &bytes).expect("a mesh file");
    let (mut parse, mut topo, mut total, mut peer) = (vec![], vec![], vec![], vec![]);
    let mut faces = 0;
    for _ in 0..runs {
        let t0 = Instant::now();
        let mesh = io::parse(&bytes, format, &path).expect("parses");
        let t1 = Instant::now();
        let t = Topology::build(&mesh).expect("topology");
        let t2 = Instant::now();
        faces = mesh.face_count();
        std::hint::black_box(&t);
        parse.push((t1 - t0).as_secs_f64() * 1e3);
        topo.push((t2 - t1).as_secs_f64() * 1e3);
        total.push((t2 - t0).as_secs_f64() * 1e3);
        if format == Format::Obj {
            let opts = tobj::LoadOptions {
                single_index: false,
                triangulate: true,
                ignore_points: true,
                ignore_lines: true,
            };
            let t3 = Instant::now();
            let r = tobj::load_obj_buf(&mut &bytes[..], &opts, |_| {
                Ok((Vec::new(), Default::default()))
            })
            .expect("tobj parses");
            peer.push(t3.elapsed().as_secs_f64() * 1e3);
            let _ = std::hint::black_box(r);
        }
    }
    println!("{} ({faces} faces, {runs} runs, median ms)", path.display());
    println!("  densify parse            {:8.1}", median(&mut parse));
    println!("  densify Topology::build  {:8.1}", median(&mut topo));
    println!("  densify parse + topology {:8.1}", median(&mut total));
    if !peer.is_empty() {
        let p = median(&mut peer);
        println!("  tobj load_obj_buf (peer) {p:8.1}");
        println!("  densify parse / tobj     {:8.2}", median(&mut parse) / p);
    }
}
