//! OFF (Object File Format, Geomview) reader and writer.
//!
//! Reference: the Geomview manual, "OFF files"
//! (<http://www.geomview.org/docs/html/OFF.html>). Outline of the format:
//! an optional keyword `[ST][C][N][4][n]OFF`, then `vertex_count face_count edge_count`
//! (on the keyword line or the next non-comment line), then one vertex per line
//! (`x y z`, followed by `nx ny nz` with `N`, a colour with `C`, `s t` with `ST`),
//! then one face per line (`n i0 … i(n-1)`, optionally followed by a colour).
//! `#` starts a comment. Polygons are fan-triangulated; homogeneous (`4OFF`) and
//! n-dimensional (`nOFF`) files are rejected. Extra numbers on a vertex line (colours
//! in a file that did not announce them) are ignored, as most tools do.

use super::parse_error;
use super::text::{self, Ctx};
use crate::{Mesh, Result};
use std::fmt::Write as _;
use std::path::Path;

/// Whether `tok` is an OFF keyword this reader accepts or recognises.
pub(crate) fn is_off_keyword(tok: &[u8]) -> bool {
    tok.len() >= 3 && tok.ends_with(b"OFF") && parse_keyword(tok).is_some()
}

#[derive(Debug, Default, Clone, Copy)]
struct Keyword {
    uv: bool,
    colour: bool,
    normal: bool,
    homogeneous: bool,
    n_dim: bool,
}

fn parse_keyword(mut tok: &[u8]) -> Option<Keyword> {
    let mut k = Keyword::default();
    tok = tok.strip_suffix(b"OFF")?;
    if let Some(t) = tok.strip_prefix(b"ST") {
        k.uv = true;
        tok = t;
    }
    if let Some(t) = tok.strip_prefix(b"C") {
        k.colour = true;
        tok = t;
    }
    if let Some(t) = tok.strip_prefix(b"N") {
        k.normal = true;
        tok = t;
    }
    if let Some(t) = tok.strip_prefix(b"4") {
        k.homogeneous = true;
        tok = t;
    }
    if let Some(t) = tok.strip_prefix(b"n") {
        k.n_dim = true;
        tok = t;
    }
    tok.is_empty().then_some(k)
}

/// Reads an OFF file.
pub(crate) fn read(bytes: &[u8], path: &Path) -> Result<Mesh> {
    let mut lines = text::lines(bytes)
        .map(|(n, l)| (n, text::strip_comment(l)))
        .filter(|(_, l)| text::tokens(l).next().is_some());
    let (first_no, first) = lines
        .next()
        .ok_or_else(|| parse_error(path, None, "empty file (expected an OFF header)"))?;
    let mut ctx = Ctx {
        path,
        line: first_no,
    };
    let mut toks = text::tokens(first).peekable();
    let kw = match toks.peek() {
        Some(t) if t.ends_with(b"OFF") => {
            let t = toks.next().unwrap_or_default();
            parse_keyword(t)
                .ok_or_else(|| ctx.err(format!("unknown OFF keyword `{}`", text::show(t))))?
        }
        _ => Keyword::default(),
    };
    if kw.homogeneous || kw.n_dim {
        return Err(ctx.err("homogeneous (4OFF) and n-dimensional (nOFF) files are not supported"));
    }
    let mut counts: Vec<&[u8]> = toks.collect();
    if counts.is_empty() {
        let (no, l) = lines
            .next()
            .ok_or_else(|| parse_error(path, None, "missing vertex and face counts"))?;
        ctx.line = no;
        counts = text::tokens(l).collect();
    }
    let nv = ctx.usize(counts.first().copied(), "vertex count")?;
    let nf = ctx.usize(counts.get(1).copied(), "face count")?;
    // Every vertex and face takes a line: a count beyond the lines left is a lie.
    let lines_left = text::count_lines(bytes).saturating_sub(ctx.line);
    if nv.saturating_add(nf) > lines_left {
        return Err(ctx.err(format!(
            "header claims {nv} vertices and {nf} faces, but the file has only {lines_left} more lines"
        )));
    }
    if nv > u32::MAX as usize {
        return Err(ctx.err(format!(
            "{nv} vertices are more than 32-bit indices can address"
        )));
    }

    let mut positions = Vec::with_capacity(nv);
    let mut normals = kw.normal.then(|| Vec::with_capacity(nv));
    let mut uvs = kw.uv.then(|| Vec::with_capacity(nv));
    for i in 0..nv {
        let (no, l) = lines.next().ok_or_else(|| {
            parse_error(path, None, format!("file ends after {i} of {nv} vertices"))
        })?;
        ctx.line = no;
        let t: Vec<&[u8]> = text::tokens(l).collect();
        let num = |k: usize, what: &str| ctx.f32(t.get(k).copied(), what);
        positions.push([num(0, "x")?, num(1, "y")?, num(2, "z")?]);
        let mut k = 3;
        if let Some(ns) = &mut normals {
            ns.push([num(3, "nx")?, num(4, "ny")?, num(5, "nz")?]);
            k = 6;
        }
        if let Some(ts) = &mut uvs {
            // The colour sits between normal and texture coordinates and has 3 or 4
            // components (or 1 colour-map index): the texture coordinates are last.
            if kw.colour {
                if t.len() < k + 3 {
                    return Err(ctx.err("missing texture coordinates"));
                }
                k = t.len() - 2;
            }
            ts.push([num(k, "s")?, num(k + 1, "t")?]);
        }
    }

    let mut faces = Vec::with_capacity(nf);
    for i in 0..nf {
        let (no, l) = lines
            .next()
            .ok_or_else(|| parse_error(path, None, format!("file ends after {i} of {nf} faces")))?;
        ctx.line = no;
        let mut t = text::tokens(l);
        let n = ctx.usize(t.next(), "face vertex count")?;
        if n < 3 {
            return Err(ctx.err(format!("face with {n} vertices (need at least 3)")));
        }
        let mut first = 0u32;
        let mut prev = 0u32;
        for k in 0..n {
            let v = ctx.usize(t.next(), "vertex index")?;
            if v >= nv {
                return Err(ctx.err(format!(
                    "vertex index {v} out of range (the file has {nv} vertices)"
                )));
            }
            let v = v as u32;
            match k {
                0 => first = v,
                1 => {}
                _ => faces.push([first, prev, v]),
            }
            prev = v;
        }
    }
    Ok(Mesh {
        positions,
        normals,
        uvs,
        faces,
        file_vertex_count: nv,
        ..Mesh::default()
    })
}

/// Writes OFF (`NOFF`/`STOFF`/`STNOFF` when the mesh has normals or UVs).
pub(crate) fn write(mesh: &Mesh) -> Vec<u8> {
    let mut s = String::with_capacity(mesh.positions.len() * 30 + mesh.faces.len() * 20);
    if mesh.uvs.is_some() {
        s.push_str("ST");
    }
    if mesh.normals.is_some() {
        s.push('N');
    }
    s.push_str("OFF\n");
    let _ = writeln!(s, "{} {} 0", mesh.positions.len(), mesh.faces.len());
    for (i, p) in mesh.positions.iter().enumerate() {
        let _ = write!(s, "{} {} {}", p[0], p[1], p[2]);
        if let Some(ns) = &mesh.normals {
            let n = ns[i];
            let _ = write!(s, " {} {} {}", n[0], n[1], n[2]);
        }
        if let Some(ts) = &mesh.uvs {
            let t = ts[i];
            let _ = write!(s, " {} {}", t[0], t[1]);
        }
        s.push('\n');
    }
    for f in &mesh.faces {
        let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
    }
    s.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rd(s: &str) -> Result<Mesh> {
        read(s.as_bytes(), Path::new("t.off"))
    }

    #[test]
    fn quad_is_fanned_and_comments_skipped() {
        let m = rd("OFF\n# c\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0 # trailing\n4 0 1 2 3\n").unwrap();
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.file_vertex_count, 4);
    }

    #[test]
    fn counts_on_keyword_line_and_noff_normals() {
        let m = rd("NOFF 3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n").unwrap();
        assert_eq!(m.normals.unwrap()[2], [0.0, 0.0, 1.0]);
    }

    #[test]
    fn coff_colours_are_ignored_and_stcoff_uvs_are_last() {
        let m = rd(
            "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2 9 9 9\n",
        )
        .unwrap();
        assert!(m.normals.is_none() && m.uvs.is_none());
        let m =
            rd("STCOFF\n3 1 0\n0 0 0 1 1 1 0.5 0.25\n1 0 0 1 1 1 1 0\n0 1 0 1 1 1 0 1\n3 0 1 2\n")
                .unwrap();
        assert_eq!(m.uvs.unwrap()[0], [0.5, 0.25]);
    }

    #[test]
    fn bad_inputs_name_the_line() {
        let e = rd("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.off:6") && e.contains("out of range"), "{e}");
        let e = rd("OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.off:4") && e.contains("not a number"), "{e}");
        let e = rd("OFF\n1000000000000 1 0\n").unwrap_err().to_string();
        assert!(e.contains("header claims"), "{e}");
        assert!(rd("").is_err());
        assert!(rd("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n").is_err());
    }
}
