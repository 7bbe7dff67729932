//! `densify info MESH [--json]`.

use densify::mesh::{validate, Topology};
use densify::{Mesh, Result};
use std::fmt::Write as _;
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
    let mut out = String::new();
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
        let _ = writeln!(
            out,
            "{}",
            serde_json::to_string_pretty(&v).expect("JSON of plain values")
        );
        emit(&out);
        return reject_fatal(&name, &report);
    }
    let _ = writeln!(out, "{name}");
    let _ = writeln!(
        out,
        "  vertices        {} ({} with seam copies)",
        mesh.file_vertex_count,
        mesh.vertex_count()
    );
    let _ = writeln!(out, "  faces           {}", mesh.face_count());
    let _ = writeln!(out, "  edges           {}", topo.edges.len());
    let _ = writeln!(
        out,
        "  boundary        {} edges in {} loops",
        topo.boundary_edges.len(),
        topo.boundary_loops.len()
    );
    let _ = writeln!(
        out,
        "  non-manifold    {} edges, {} vertices; {} inconsistently oriented edges",
        topo.non_manifold_edges.len(),
        topo.non_manifold_vertices.len(),
        topo.inconsistent_edges.len()
    );
    let _ = writeln!(out, "  components      {}", topo.component_count);
    let _ = writeln!(out, "  euler           {}", topo.euler_characteristic());
    let _ = match topo.genus() {
        Some(g) => writeln!(out, "  genus           {g}"),
        None => writeln!(
            out,
            "  genus           undefined (not a single manifold surface)"
        ),
    };
    let _ = writeln!(
        out,
        "  bbox            {lo:?} .. {hi:?} (diagonal {:.6})",
        mesh.bbox_diagonal()
    );
    let _ = writeln!(
        out,
        "  attributes      normals: {}, uvs: {}, groups: {}",
        yes(mesh.normals.is_some()),
        yes(mesh.uvs.is_some()),
        mesh.groups.len()
    );
    if report.is_clean() {
        let _ = writeln!(out, "  validation      clean");
    } else {
        let _ = writeln!(out, "  validation");
        for (kind, count) in report.counts() {
            let first = report
                .findings
                .iter()
                .find(|f| f.kind() == kind)
                .expect("counted");
            let _ = writeln!(out, "    {count:>8} × {kind} (first: {first})");
        }
    }
    emit(&out);
    reject_fatal(&name, &report)
}

/// Writes the report to stdout; a closed pipe (`densify info | head`) is not an error.
fn emit(text: &str) {
    use std::io::Write as _;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

/// After the report is printed: a mesh that no algorithm can use (NaN coordinates,
/// bad indices) is invalid input, exit status 1.
fn reject_fatal(name: &str, report: &densify::mesh::Report) -> Result<()> {
    match report.first_fatal() {
        Some(f) => Err(densify::Error::input(format!(
            "{name}: {f} ({} fatal findings)",
            report.findings.iter().filter(|f| f.is_fatal()).count()
        ))),
        None => Ok(()),
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}
