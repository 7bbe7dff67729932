//! Wavefront OBJ reader and writer.
//!
//! Reference: the Wavefront OBJ specification (Appendix B1 of the Advanced Visualizer
//! manual, <https://paulbourke.net/dataformats/obj/>). Supported statements: `v`
//! (extra components such as vertex colours are ignored), `vt`, `vn`, `f` with
//! `v`, `v/vt`, `v//vn`, `v/vt/vn` corners and negative (relative) indices, `g`/`o`
//! (group name) and `usemtl` (material). `l`, `p`, `s`, `mtllib` and other statements
//! are skipped.
//!
//! Outline: one pass collects `v`/`vt`/`vn` rows and face corners; then render
//! vertices are built so that vertex `i` is the `i`-th `v` line (unreferenced ones
//! included). The first corner that uses a position lends it its UV and normal; a later
//! corner with a different `vt`/`vn` pair gets a seam copy appended after all file
//! vertices, whose weld id points back at the `v` line. Polygons are fan-triangulated
//! as `(c0, c_{k-1}, c_k)`. Face groups are `(group name, material)` pairs, numbered by
//! first use.
//!
//! This is a hand-written parser rather than `tobj`: tobj numbers vertices by first use
//! in a face (single-index mode) or per object (multi-index mode), drops unreferenced
//! `v` lines, and reports errors without a line. The tests cross-check it against tobj.

use super::text::{self, Ctx};
use crate::mesh::Group;
use crate::{Mesh, Result};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

const NONE: u32 = u32::MAX;

/// One face corner: indices into the `v`, `vt` and `vn` tables (`NONE` if absent).
#[derive(Clone, Copy)]
struct Corner {
    v: u32,
    vt: u32,
    vn: u32,
}

/// Reads an OBJ file.
pub(crate) fn read(bytes: &[u8], path: &Path) -> Result<Mesh> {
    let mut pos: Vec<[f32; 3]> = Vec::new();
    let mut tex: Vec<[f32; 2]> = Vec::new();
    let mut nrm: Vec<[f32; 3]> = Vec::new();
    let mut corners: Vec<Corner> = Vec::new();
    // Polygons as (first corner, corner count, group id).
    let mut polys: Vec<(u32, u32, u32)> = Vec::new();
    let mut groups: Vec<Group> = Vec::new();
    let mut group_ids: HashMap<(String, Option<String>), u32> = HashMap::new();
    let mut cur_name = String::new();
    let mut cur_mtl: Option<String> = None;
    let mut cur_group = NONE;
    let mut any_group_statement = false;
    // The largest positive index of each kind and the line it was on, checked at the
    // end (an OBJ may refer forward).
    let mut max_ref = [(0u32, 0usize); 3];

    for (no, line) in text::lines(bytes) {
        let ctx = Ctx { path, line: no };
        let line = text::strip_comment(line);
        let mut t = text::tokens(line);
        let Some(kw) = t.next() else { continue };
        match kw {
            b"v" => pos.push([
                ctx.f32(t.next(), "x")?,
                ctx.f32(t.next(), "y")?,
                ctx.f32(t.next(), "z")?,
            ]),
            b"vt" => {
                let u = ctx.f32(t.next(), "u")?;
                let v = match t.next() {
                    Some(tok) => ctx.f32(Some(tok), "v")?,
                    None => 0.0,
                };
                tex.push([u, v]);
            }
            b"vn" => nrm.push([
                ctx.f32(t.next(), "nx")?,
                ctx.f32(t.next(), "ny")?,
                ctx.f32(t.next(), "nz")?,
            ]),
            b"f" => {
                if cur_group == NONE {
                    let key = (cur_name.clone(), cur_mtl.clone());
                    cur_group = *group_ids.entry(key).or_insert_with(|| {
                        groups.push(Group {
                            name: cur_name.clone(),
                            material: cur_mtl.clone(),
                        });
                        groups.len() as u32 - 1
                    });
                }
                let start = corners.len();
                let counts = [pos.len(), tex.len(), nrm.len()];
                for tok in t {
                    let mut parts = tok.split(|&b| b == b'/');
                    let mut idx = [NONE; 3];
                    for (k, slot) in idx.iter_mut().enumerate() {
                        match parts.next() {
                            None => break,
                            Some(p) if p.is_empty() && k > 0 => {}
                            Some(p) => {
                                let (i, positive) = resolve(&ctx, p, counts[k], k)?;
                                if positive && i >= max_ref[k].0 {
                                    max_ref[k] = (i + 1, no);
                                }
                                *slot = i;
                            }
                        }
                    }
                    if parts.next().is_some() {
                        return Err(ctx.err(format!(
                            "face corner `{}` has more than three indices",
                            text::show(tok)
                        )));
                    }
                    corners.push(Corner {
                        v: idx[0],
                        vt: idx[1],
                        vn: idx[2],
                    });
                }
                let n = corners.len() - start;
                if n < 3 {
                    return Err(ctx.err(format!("face with {n} corners (need at least 3)")));
                }
                if corners.len() > u32::MAX as usize {
                    return Err(ctx.err("too many face corners"));
                }
                polys.push((start as u32, n as u32, cur_group));
            }
            b"g" | b"o" => {
                any_group_statement = true;
                let name = t
                    .map(|s| String::from_utf8_lossy(s).into_owned())
                    .collect::<Vec<_>>()
                    .join(" ");
                if name != cur_name {
                    cur_name = name;
                    cur_group = NONE;
                }
            }
            b"usemtl" => {
                any_group_statement = true;
                let m = t
                    .map(|s| String::from_utf8_lossy(s).into_owned())
                    .collect::<Vec<_>>()
                    .join(" ");
                let m = (!m.is_empty()).then_some(m);
                if m != cur_mtl {
                    cur_mtl = m;
                    cur_group = NONE;
                }
            }
            _ => {}
        }
    }
    let names = ["vertex", "texture coordinate", "normal"];
    let counts = [pos.len(), tex.len(), nrm.len()];
    for k in 0..3 {
        let (need, line) = max_ref[k];
        if need as usize > counts[k] {
            return Err(super::parse_error(
                path,
                Some(line),
                format!(
                    "{} index {need} out of range (the file has {})",
                    names[k], counts[k]
                ),
            ));
        }
    }
    if pos.len() > u32::MAX as usize / 2 {
        return Err(super::parse_error(path, None, "too many vertices"));
    }

    // Render vertices: file vertices first, seam copies after.
    let has_uv = corners.iter().any(|c| c.vt != NONE);
    let has_n = corners.iter().any(|c| c.vn != NONE);
    let nv = pos.len();
    let mut claim: Vec<(u32, u32)> = vec![(NONE, NONE); nv];
    let mut claimed = vec![false; nv];
    let mut copies: HashMap<(u32, u32, u32), u32> = HashMap::new();
    let mut positions = pos.clone();
    let mut weld: Vec<u32> = Vec::new();
    let mut render = Vec::with_capacity(corners.len());
    for c in &corners {
        let key = (
            if has_uv { c.vt } else { NONE },
            if has_n { c.vn } else { NONE },
        );
        let v = c.v as usize;
        let r = if !claimed[v] {
            claimed[v] = true;
            claim[v] = key;
            c.v
        } else if claim[v] == key {
            c.v
        } else {
            *copies.entry((c.v, key.0, key.1)).or_insert_with(|| {
                if weld.is_empty() {
                    weld = (0..nv as u32).collect();
                }
                positions.push(pos[v]);
                weld.push(c.v);
                claim.push(key);
                positions.len() as u32 - 1
            })
        };
        render.push(r);
    }
    let uvs = has_uv.then(|| {
        claim
            .iter()
            .map(|&(t, _)| if t == NONE { [0.0; 2] } else { tex[t as usize] })
            .collect()
    });
    let normals = has_n.then(|| {
        claim
            .iter()
            .map(|&(_, n)| if n == NONE { [0.0; 3] } else { nrm[n as usize] })
            .collect()
    });
    let mut faces = Vec::with_capacity(corners.len().saturating_sub(2 * polys.len()));
    let mut face_groups = Vec::new();
    for &(start, n, g) in &polys {
        let c = &render[start as usize..(start + n) as usize];
        for k in 2..c.len() {
            faces.push([c[0], c[k - 1], c[k]]);
            face_groups.push(g);
        }
    }
    Ok(Mesh {
        positions,
        normals,
        uvs,
        faces,
        face_groups: any_group_statement.then_some(face_groups),
        groups: if any_group_statement {
            groups
        } else {
            Vec::new()
        },
        weld,
        file_vertex_count: nv,
    })
}

/// Resolves a 1-based or negative OBJ index to a 0-based one. Returns whether it was
/// positive (checked against the final count later).
fn resolve(ctx: &Ctx, tok: &[u8], count: usize, kind: usize) -> Result<(u32, bool)> {
    let what = ["vertex", "texture coordinate", "normal"][kind];
    let i: i64 = std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| {
            let digits = tok.strip_prefix(b"-").unwrap_or(tok);
            if !digits.is_empty() && digits.iter().all(u8::is_ascii_digit) {
                ctx.err(format!("{what} index {} out of range", text::show(tok)))
            } else {
                ctx.err(format!(
                    "{what} index `{}` is not an integer",
                    text::show(tok)
                ))
            }
        })?;
    if i > 0 {
        if i > u32::MAX as i64 / 2 {
            return Err(ctx.err(format!("{what} index {i} out of range")));
        }
        Ok((i as u32 - 1, true))
    } else if i < 0 && i.unsigned_abs() <= count as u64 {
        Ok(((count as i64 + i) as u32, false))
    } else if i == 0 {
        Err(ctx.err(format!("{what} index 0 (OBJ indices start at 1)")))
    } else {
        Err(ctx.err(format!(
            "relative {what} index {i} reaches before the first of {count}"
        )))
    }
}

/// Writes OBJ. One `v` line per welded position (in vertex order), one `vt`/`vn` line
/// per render vertex, so that reading the file back gives the same vertices, seams and
/// order.
pub(crate) fn write(mesh: &Mesh) -> Vec<u8> {
    let n = mesh.positions.len();
    let weld = mesh.weld_ids();
    // A vertex is written as a `v` line when it represents its position.
    let is_rep = |v: usize| weld[v] as usize == v || weld[weld[v] as usize] != weld[v];
    let mut v_index = vec![0u32; n];
    let mut s = String::with_capacity(n * 40 + mesh.faces.len() * 30);
    s.push_str("# written by densify\n");
    let mut k = 0u32;
    for (v, (slot, p)) in v_index.iter_mut().zip(&mesh.positions).enumerate() {
        if is_rep(v) {
            let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
            k += 1;
            *slot = k;
        }
    }
    for v in (0..n).filter(|&v| !is_rep(v)) {
        v_index[v] = v_index[weld[v] as usize];
    }
    if let Some(ts) = &mesh.uvs {
        for t in ts {
            let _ = writeln!(s, "vt {} {}", t[0], t[1]);
        }
    }
    if let Some(ns) = &mesh.normals {
        for nn in ns {
            let _ = writeln!(s, "vn {} {} {}", nn[0], nn[1], nn[2]);
        }
    }
    let mut cur: Option<u32> = None;
    let mut cur_name = "";
    let mut cur_mtl: Option<&str> = None;
    for (fi, f) in mesh.faces.iter().enumerate() {
        if let Some(g) = mesh.face_groups.as_ref().map(|g| g[fi]) {
            if cur != Some(g) {
                cur = Some(g);
                let grp = &mesh.groups[g as usize];
                if grp.name != cur_name {
                    cur_name = &grp.name;
                    let _ = writeln!(s, "g {}", grp.name);
                }
                if grp.material.as_deref() != cur_mtl {
                    if let Some(m) = &grp.material {
                        let _ = writeln!(s, "usemtl {m}");
                    }
                    cur_mtl = grp.material.as_deref();
                }
            }
        }
        s.push('f');
        for &v in f {
            let p = v_index[v as usize];
            let r = v + 1;
            let _ = match (mesh.uvs.is_some(), mesh.normals.is_some()) {
                (false, false) => write!(s, " {p}"),
                (true, false) => write!(s, " {p}/{r}"),
                (false, true) => write!(s, " {p}//{r}"),
                (true, true) => write!(s, " {p}/{r}/{r}"),
            };
        }
        s.push('\n');
    }
    s.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rd(s: &str) -> Result<Mesh> {
        read(s.as_bytes(), Path::new("t.obj"))
    }

    #[test]
    fn vertices_keep_v_line_order_not_first_use() {
        // Faces use v3 first; v4 is unreferenced.
        let m = rd("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 5 5 5\nf 3 1 2\n").unwrap();
        assert_eq!(m.positions[0], [0.0, 0.0, 0.0]);
        assert_eq!(m.positions[3], [5.0, 5.0, 5.0]);
        assert_eq!(m.faces, vec![[2, 0, 1]]);
        assert_eq!(m.file_vertex_count, 4);
        assert!(m.weld.is_empty());
    }

    #[test]
    fn uv_seam_appends_a_copy_welded_to_its_v_line() {
        // Two triangles sharing edge v1-v3 (1-based), with different vt on v3.
        let m = rd("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\
             vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\n\
             f 1/1 2/2 3/3\nf 1/1 3/4 4/1\n")
        .unwrap();
        assert_eq!(m.vertex_count(), 5);
        assert_eq!(m.file_vertex_count, 4);
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 4, 3]]);
        assert_eq!(m.weld, vec![0, 1, 2, 3, 2]);
        let uv = m.uvs.unwrap();
        assert_eq!(uv[2], [1.0, 1.0]);
        assert_eq!(uv[4], [0.5, 0.5]);
        assert_eq!(uv[3], [0.0, 0.0]);
    }

    #[test]
    fn negative_indices_polygons_and_groups() {
        let m = rd(
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng a\nusemtl red\nf -4 -3 -2 -1\ng b\nf 1 2 3\n",
        )
        .unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3], [0, 1, 2]]);
        assert_eq!(m.face_groups, Some(vec![0, 0, 1]));
        assert_eq!(m.groups[0].name, "a");
        assert_eq!(m.groups[0].material.as_deref(), Some("red"));
        assert_eq!(m.groups[1].name, "b");
        assert_eq!(m.groups[1].material.as_deref(), Some("red"));
    }

    #[test]
    fn errors_carry_the_line() {
        let e = rd("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.obj:4") && e.contains("out of range"), "{e}");
        let e = rd("v 0 0 0\nf 0 1 1\n").unwrap_err().to_string();
        assert!(e.contains("t.obj:2") && e.contains("index 0"), "{e}");
        let e = rd("v 0 0 0\nf -2 1 1\n").unwrap_err().to_string();
        assert!(e.contains("t.obj:2"), "{e}");
        let e = rd("v 0 zero 0\n").unwrap_err().to_string();
        assert!(e.contains("t.obj:1") && e.contains("not a number"), "{e}");
        let e = rd("v 0 0 0\nv 1 0 0\nf 1 2\n").unwrap_err().to_string();
        assert!(e.contains("t.obj:3") && e.contains("2 corners"), "{e}");
    }

    #[test]
    fn write_then_read_keeps_seams_and_order() {
        let m = rd("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 9 9 9\n\
             vt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\nvn 0 0 1\n\
             g top\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/4/1 4/1/1\n")
        .unwrap();
        let back = read(&write(&m), Path::new("w.obj")).unwrap();
        assert_eq!(back, m);
    }
}
