//! The six comparison detectors on shapes with known features: the tips of a star,
//! the corners of a cube, the extremities of a generated creature. Each must put a
//! detection near every feature without detecting everywhere, give the same vertices
//! when run twice, and the same vertices on a scaled and rotated copy.

use densify::detect::{self, Detection};
use densify::mesh::shapes;
use densify::Mesh;

const NAMES: [&str; 6] = ["ms", "sp", "3dh", "3ds", "sdc", "hks"];

fn run(name: &str, mesh: &Mesh) -> Detection {
    detect::by_name(name, 0, 0)
        .unwrap()
        .detect(mesh)
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f64 {
    (0..3)
        .map(|k| (a[k] as f64 - b[k] as f64).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Every feature vertex has a detection within `radius` · the mesh's extent (twice the
/// largest distance from the centroid), and at most `max_share` of the vertices are
/// detected. 3D-SIFT's extrema are blob centres inside the solid: their nearest vertex
/// is on the side of a limb rather than at its tip, so it gets a wider radius.
fn finds(name: &str, mesh: &Mesh, features: &[u32], radius: f64, max_share: f64) {
    let extent = densify::detect::surface::Surface::new(mesh).unwrap().extent;
    let radius = extent * if name == "3ds" { 0.2 } else { radius };
    let d = run(name, mesh);
    assert!(!d.vertices.is_empty(), "{name}: no detection");
    for &f in features {
        let p = mesh.positions[f as usize];
        let best = d
            .points
            .iter()
            .map(|&q| dist(p, q))
            .fold(f64::INFINITY, f64::min);
        assert!(
            best <= radius,
            "{name}: feature {f} at {p:?}: nearest detection {best:.3} away (> {radius}); {} points",
            d.vertices.len()
        );
    }
    let share = d.vertices.len() as f64 / mesh.vertex_count() as f64;
    assert!(
        share <= max_share,
        "{name}: {} of {} vertices detected",
        d.vertices.len(),
        mesh.vertex_count()
    );
}

#[test]
fn star_tips() {
    // Twelve spikes of height 0.6 on a unit sphere.
    let star = shapes::star(4, 0.6, 0.08);
    let tips: Vec<u32> = (0..12).collect();
    for name in NAMES {
        finds(name, &star, &tips, 0.05, 0.1);
    }
}

#[test]
fn cube_corners() {
    let cube = shapes::cube(16);
    let corners: Vec<u32> = (0..8).collect();
    for name in NAMES {
        finds(name, &cube, &corners, 0.05, 0.15);
    }
}

#[test]
fn creature_extremities() {
    let (creature, tips) = shapes::creature(4);
    for name in NAMES {
        finds(name, &creature, &tips, 0.05, 0.1);
    }
}

#[test]
fn deterministic_and_invariant_to_scale_and_rotation() {
    let (m, _) = shapes::creature(4);
    // Scale by 1000 and rotate about an oblique axis (a proper rotation).
    let (s, c) = (0.6f64.sin(), 0.6f64.cos());
    let axis = [1.0 / 3f64.sqrt(); 3];
    let rot = |p: [f32; 3]| -> [f32; 3] {
        let p = p.map(|x| x as f64);
        let d = axis[0] * p[0] + axis[1] * p[1] + axis[2] * p[2];
        let cr = [
            axis[1] * p[2] - axis[2] * p[1],
            axis[2] * p[0] - axis[0] * p[2],
            axis[0] * p[1] - axis[1] * p[0],
        ];
        [0, 1, 2].map(|k| (1000.0 * (p[k] * c + cr[k] * s + axis[k] * d * (1.0 - c)) + 50.0) as f32)
    };
    let mut moved = m.clone();
    moved.positions = m.positions.iter().map(|&p| rot(p)).collect();
    for name in NAMES {
        let a = run(name, &m);
        let b = run(name, &m);
        assert_eq!(a.vertices, b.vertices, "{name}: two runs differ");
        assert_eq!(a.field, b.field, "{name}: two runs differ");
        let r = run(name, &moved);
        assert_eq!(
            a.vertices, r.vertices,
            "{name}: scaled and rotated copy differs"
        );
        if !a.field.is_empty() {
            assert_eq!(a.field.len(), m.vertex_count());
            let worst = a
                .field
                .iter()
                .zip(&r.field)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max);
            assert!(worst < 1e-3, "{name}: field differs by {worst}");
            assert!(a.field.iter().all(|&x| (0.0..=1.0).contains(&x)));
        }
    }
}

#[test]
fn mesh_saliency_field_covers_seam_copies() {
    // A seam copy of vertex 0 (appended, welded to it) carries vertex 0's value.
    let mut m = shapes::star(3, 0.5, 0.1);
    let n = m.positions.len() as u32;
    m.positions.push(m.positions[0]);
    m.weld = (0..n).chain([0]).collect();
    let f = m.faces.iter().position(|f| f.contains(&0)).unwrap();
    let k = m.faces[f].iter().position(|&v| v == 0).unwrap();
    m.faces[f][k] = n;
    let d = run("ms", &m);
    assert_eq!(d.field.len(), m.positions.len());
    assert_eq!(d.field[n as usize], d.field[0]);
    assert!(d.vertices.iter().all(|&v| v < n));
    // The random baseline and the neural gas have no field.
    assert!(run("random", &m).field.is_empty());
}

#[test]
fn bad_meshes_are_errors_not_panics() {
    let flat = Mesh::from_triangles(vec![[0.0; 3]; 3], vec![[0, 1, 2]]);
    let nan = Mesh::from_triangles(
        vec![[0.0, 0.0, 0.0], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]],
        vec![[0, 1, 2]],
    );
    let empty = Mesh::default();
    for name in NAMES {
        for m in [&flat, &nan, &empty] {
            let det = detect::by_name(name, 0, 0).unwrap();
            assert!(det.detect(m).is_err(), "{name}");
        }
    }
}
