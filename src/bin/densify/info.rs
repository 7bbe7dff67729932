//! `densify info MESH [--json]`.

use densify::mesh::{validate, Topology};
use densify::{Mesh, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Mesh file (OBJ, glTF/GLB, PLY, OFF, STL). Without it, the embedded sample mesh.
    mesh: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: Args) -> Result<()> {
    let (name, mesh): (String, Mesh) = match args.mesh.as_deref() {
        Some(p) => (p.display().to_string(), densify::mesh::io::read(p)?),
        None => (
            "embedded sample: Stanford bunny".to_string(),
            densify::sample::bunny(),
        ),
    };
    let topo = Topology::build(&mesh)?;
    let report = validate(&mesh);
    let (lo, hi) = mesh.bbox().unwrap_or(([0.0; 3], [0.0; 3]));
    if args.json {
        let v = serde_json::json!({
            "file": name,
            "vertices": mesh.file_vertex_count,
            "render_vertices": mesh.vertex_count(),
            "faces": mesh.face_count(),
            "edges": topo.edges.len(),
            "boundary_edges": topo.boundary_edges.len(),
            "boundary_loops": topo.boundary_loops.len(),
            "non_manifold_edges": topo.non_manifold_edges.len(),
            "non_manifold_vertices": topo.non_manifold_vertices.len(),
            "inconsistent_edges": topo.inconsistent_edges.len(),
            "components": topo.component_count,
            "euler_characteristic": topo.euler_characteristic(),
            "genus": topo.genus(),
            "bbox_min": lo,
            "bbox_max": hi,
            "bbox_diagonal": mesh.bbox_diagonal(),
            "area": mesh.area(),
            "has_normals": mesh.normals.is_some(),
            "has_uvs": mesh.uvs.is_some(),
            "groups": mesh.groups.len(),
            "findings": report.counts().into_iter().collect::<std::collections::BTreeMap<_, _>>(),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&v).expect("JSON of plain values")
        );
        return Ok(());
    }
    println!("{name}");
    println!(
        "  vertices        {} ({} with seam copies)",
        mesh.file_vertex_count,
        mesh.vertex_count()
    );
    println!("  faces           {}", mesh.face_count());
    println!("  edges           {}", topo.edges.len());
    println!(
        "  boundary        {} edges in {} loops",
        topo.boundary_edges.len(),
        topo.boundary_loops.len()
    );
    println!(
        "  non-manifold    {} edges, {} vertices; {} inconsistently oriented edges",
        topo.non_manifold_edges.len(),
        topo.non_manifold_vertices.len(),
        topo.inconsistent_edges.len()
    );
    println!("  components      {}", topo.component_count);
    println!("  euler           {}", topo.euler_characteristic());
    match topo.genus() {
        Some(g) => println!("  genus           {g}"),
        None => println!("  genus           undefined (not a single manifold surface)"),
    }
    println!(
        "  bbox            {lo:?} .. {hi:?} (diagonal {:.6})",
        mesh.bbox_diagonal()
    );
    println!(
        "  attributes      normals: {}, uvs: {}, groups: {}",
        yes(mesh.normals.is_some()),
        yes(mesh.uvs.is_some()),
        mesh.groups.len()
    );
    if report.is_clean() {
        println!("  validation      clean");
    } else {
        println!("  validation");
        for (kind, count) in report.counts() {
            let first = report
                .findings
                .iter()
                .find(|f| f.kind() == kind)
                .expect("counted");
            println!("    {count:>8} × {kind} (first: {first})");
        }
    }
    Ok(())
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}
