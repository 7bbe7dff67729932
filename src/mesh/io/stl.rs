//! STL reader (ASCII and binary).
//!
//! Reference: 3D Systems, "StereoLithography Interface Specification" (1989).
//! Binary: an 80-byte header, a little-endian `u32` triangle count, then 50 bytes per
//! triangle (normal, three corners, attribute byte count). ASCII:
//! `solid name`, then `facet normal nx ny nz / outer loop / vertex x y z ×3 / endloop /
//! endfacet` blocks, then `endsolid`.
//!
//! A binary file may start with `solid` too; a file is taken as binary when its size is
//! exactly `84 + 50 × count`, or when it does not look like text. STL stores every
//! corner separately; corners with bit-identical positions (`-0.0` = `0.0`) are merged
//! into one vertex, numbered by first appearance, which is what welding by position
//! would give. Facet normals are dropped (the mesh keeps per-vertex normals only).

use super::parse_error;
use super::text::{self, Ctx};
use crate::{Mesh, Result};
use std::collections::HashMap;
use std::path::Path;

/// Whether `bytes` has the shape of a binary STL (size matches the triangle count).
pub(crate) fn is_binary(bytes: &[u8]) -> bool {
    if bytes.len() < 84 {
        return false;
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    84 + 50 * n == bytes.len() as u64
}

/// Reads an STL file.
pub(crate) fn read(bytes: &[u8], path: &Path) -> Result<Mesh> {
    let starts_solid = super::trim_start(bytes).starts_with(b"solid");
    let corners = if is_binary(bytes) || !starts_solid {
        read_binary(bytes, path)?
    } else {
        read_ascii(bytes, path)?
    };
    Ok(merge(corners))
}

fn read_binary(bytes: &[u8], path: &Path) -> Result<Vec<[f32; 3]>> {
    if bytes.len() < 84 {
        return Err(parse_error(
            path,
            None,
            format!(
                "binary STL needs an 84-byte header, the file has {} bytes",
                bytes.len()
            ),
        ));
    }
    let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
    let room = (bytes.len() as u64 - 84) / 50;
    if n > room {
        return Err(parse_error(
            path,
            None,
            format!("binary STL claims {n} triangles, but the file has room for {room}"),
        ));
    }
    let mut corners = Vec::with_capacity(n as usize * 3);
    for rec in bytes[84..84 + 50 * n as usize].chunks_exact(50) {
        for k in 0..3 {
            let o = 12 + 12 * k;
            let c = |i: usize| {
                let b = &rec[o + 4 * i..o + 4 * i + 4];
                f32::from_le_bytes([b[0], b[1], b[2], b[3]])
            };
            corners.push([c(0), c(1), c(2)]);
        }
    }
    Ok(corners)
}

fn read_ascii(bytes: &[u8], path: &Path) -> Result<Vec<[f32; 3]>> {
    let mut corners = Vec::new();
    let mut in_loop = 0usize;
    let mut saw_end = false;
    let mut last_line = 0;
    for (no, line) in text::lines(bytes) {
        last_line = no;
        let ctx = Ctx { path, line: no };
        let mut t = text::tokens(line);
        let Some(kw) = t.next() else { continue };
        match kw {
            b"solid" | b"facet" | b"endfacet" => {}
            b"outer" => {
                if in_loop != 0 {
                    return Err(ctx.err("`outer loop` inside a loop"));
                }
                in_loop = 1;
            }
            b"vertex" => {
                if in_loop == 0 {
                    return Err(ctx.err("`vertex` outside `outer loop`"));
                }
                if in_loop > 3 {
                    return Err(ctx.err("a facet with more than three vertices"));
                }
                corners.push([
                    ctx.f32(t.next(), "x")?,
                    ctx.f32(t.next(), "y")?,
                    ctx.f32(t.next(), "z")?,
                ]);
                in_loop += 1;
            }
            b"endloop" => {
                if in_loop != 4 {
                    return Err(ctx.err(format!(
                        "a facet with {} vertices (need 3)",
                        in_loop.saturating_sub(1)
                    )));
                }
                in_loop = 0;
            }
            b"endsolid" => {
                saw_end = true;
                break;
            }
            other => {
                return Err(ctx.err(format!("unexpected `{}` in ASCII STL", text::show(other))))
            }
        }
    }
    if in_loop != 0 || !saw_end {
        return Err(parse_error(
            path,
            Some(last_line),
            "ASCII STL ends without `endsolid` (truncated?)",
        ));
    }
    Ok(corners)
}

/// Merges bit-identical corner positions into vertices numbered by first appearance.
fn merge(corners: Vec<[f32; 3]>) -> Mesh {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::with_capacity(corners.len() / 2);
    let mut positions = Vec::with_capacity(corners.len() / 2);
    let mut faces = Vec::with_capacity(corners.len() / 3);
    for tri in corners.chunks_exact(3) {
        let mut f = [0u32; 3];
        for (k, p) in tri.iter().enumerate() {
            let key = p.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
            f[k] = *ids.entry(key).or_insert_with(|| {
                positions.push(*p);
                positions.len() as u32 - 1
            });
        }
        faces.push(f);
    }
    Mesh::from_triangles(positions, faces)
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "solid t\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n   vertex 0 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n  outer loop\n   vertex 1 0 0\n   vertex 1 1 0\n   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n";

    fn binary(tris: &[[[f32; 3]; 3]], claim: u32) -> Vec<u8> {
        let mut b = vec![0u8; 80];
        b[..5].copy_from_slice(b"solid");
        b.extend_from_slice(&claim.to_le_bytes());
        for t in tris {
            b.extend_from_slice(&[0u8; 12]);
            for c in t {
                for x in c {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0, 0]);
        }
        b
    }

    #[test]
    fn ascii_square_merges_shared_corners() {
        let m = read(ASCII.as_bytes(), Path::new("t.stl")).unwrap();
        assert_eq!(m.vertex_count(), 4);
        assert_eq!(m.faces, vec![[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn binary_starting_with_solid_is_binary() {
        let tris = [
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-0.0, 1.0, 0.0]],
        ];
        let m = read(&binary(&tris, 2), Path::new("t.stl")).unwrap();
        assert_eq!(m.vertex_count(), 4);
        assert_eq!(m.faces, vec![[0, 1, 2], [1, 3, 2]]);
    }

    #[test]
    fn lying_binary_count_fails_fast() {
        let tris = [[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]];
        let mut b = binary(&tris, 4_000_000_000);
        b[0] = b'x';
        let e = read(&b, Path::new("t.stl")).unwrap_err().to_string();
        assert!(e.contains("claims 4000000000 triangles"), "{e}");
    }

    #[test]
    fn truncated_ascii_fails() {
        let cut = &ASCII[..ASCII.len() / 2];
        assert!(read(cut.as_bytes(), Path::new("t.stl")).is_err());
    }
}
