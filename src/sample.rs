//! The embedded sample mesh, so that the tool runs with no input file.
//!
//! It is the Stanford Bunny (35,947 vertices, 69,451 triangles) from the Stanford 3D
//! Scanning Repository (Stanford University Computer Graphics Laboratory), converted
//! losslessly from `stanford-bunny.obj` of alecjacobson/common-3d-test-models to binary
//! PLY (`assets/bunny.ply`, see `assets/SOURCES.md`). Positions are the OBJ's values
//! parsed to f32, vertices and faces in file order; the 1,113 vertices that no face
//! uses are kept, as in the source file (`validate` reports them).

use crate::mesh::io::{self, Format};
use crate::Mesh;
use std::path::Path;

/// The sample mesh file as embedded in the binary (binary little-endian PLY).
pub const BUNNY_PLY: &[u8] = include_bytes!("../assets/bunny.ply");

/// The Stanford Bunny, parsed from the embedded PLY.
pub fn bunny() -> Mesh {
    // The embedded bytes are fixed at build time and parsed by a test below, so this
    // cannot fail at run time.
    io::parse(BUNNY_PLY, Format::Ply, Path::new("assets/bunny.ply"))
        .expect("the embedded sample mesh parses")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Topology;

    #[test]
    fn bunny_has_the_published_counts() {
        let m = bunny();
        assert_eq!(m.vertex_count(), 35_947);
        assert_eq!(m.face_count(), 69_451);
        let t = Topology::build(&m).unwrap();
        assert_eq!(t.boundary_loops.len(), 5);
        assert_eq!(t.boundary_edges.len(), 223);
        assert_eq!(m.vertex_count() - t.referenced_vertices, 1_113);
    }
}
