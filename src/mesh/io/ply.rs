//! PLY (Stanford polygon file format) reader and writer: ASCII, binary little endian
//! and binary big endian.
//!
//! Reference: Greg Turk, "The PLY Polygon File Format" (1994),
//! <https://paulbourke.net/dataformats/ply/>. Outline: a text header
//! (`ply`, `format …`, `element NAME COUNT` each followed by its `property TYPE NAME` or
//! `property list COUNT_TYPE ITEM_TYPE NAME` lines, `end_header`), then the rows of
//! every element in header order, as text tokens or packed binary values.
//!
//! The reader takes `x y z`, `nx ny nz` and the first of `u v`, `s t`, `texture_u
//! texture_v`, `texture_s texture_t` from `vertex`, and the `vertex_indices` (or
//! `vertex_index`) list from `face`; every other element and property is parsed past.
//! Before an element is read, its row count is checked against what the rest of the
//! file can hold (every binary row takes at least the size of its scalars and list
//! counts, every ASCII row at least one token per property), so a lying header fails
//! before anything is allocated by it.

use super::parse_error;
use super::text;
use crate::{Mesh, Result};
use std::fmt::Write as _;
use std::path::Path;

/// How a PLY file's data is encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Whitespace-separated text.
    Ascii,
    /// Packed little-endian binary.
    BinaryLittleEndian,
    /// Packed big-endian binary.
    BinaryBigEndian,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ty {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Ty {
    fn parse(s: &[u8]) -> Option<Ty> {
        Some(match s {
            b"char" | b"int8" => Ty::I8,
            b"uchar" | b"uint8" => Ty::U8,
            b"short" | b"int16" => Ty::I16,
            b"ushort" | b"uint16" => Ty::U16,
            b"int" | b"int32" => Ty::I32,
            b"uint" | b"uint32" => Ty::U32,
            b"float" | b"float32" => Ty::F32,
            b"double" | b"float64" => Ty::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Ty::I8 | Ty::U8 => 1,
            Ty::I16 | Ty::U16 => 2,
            Ty::I32 | Ty::U32 | Ty::F32 => 4,
            Ty::F64 => 8,
        }
    }
    fn is_int(self) -> bool {
        !matches!(self, Ty::F32 | Ty::F64)
    }
}

#[derive(Debug, Clone)]
struct Property {
    name: Vec<u8>,
    /// `Some(count type)` for a list.
    list: Option<Ty>,
    ty: Ty,
}

#[derive(Debug, Clone)]
struct Element {
    name: Vec<u8>,
    count: usize,
    props: Vec<Property>,
    line: usize,
}

struct Header {
    encoding: PlyEncoding,
    elements: Vec<Element>,
    /// Byte offset of the data.
    data_start: usize,
    /// 1-based line on which the data starts (ASCII).
    data_line: usize,
}

fn parse_header(bytes: &[u8], path: &Path) -> Result<Header> {
    let err = |line: usize, msg: String| parse_error(path, Some(line), msg);
    let mut offset = 0usize;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut line_no = 0usize;
    loop {
        line_no += 1;
        let rest = &bytes[offset..];
        let Some(nl) = rest.iter().position(|&b| b == b'\n') else {
            return Err(err(line_no, "header ends without `end_header`".into()));
        };
        let line = &rest[..nl];
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        offset += nl + 1;
        let mut t = text::tokens(line);
        let kw = t.next();
        if line_no == 1 {
            if line != b"ply" {
                return Err(err(1, "not a PLY file (first line is not `ply`)".into()));
            }
            continue;
        }
        match kw {
            None | Some(b"comment" | b"obj_info") => {}
            Some(b"format") => {
                let f = t.next().unwrap_or_default();
                encoding = Some(match f {
                    b"ascii" => PlyEncoding::Ascii,
                    b"binary_little_endian" => PlyEncoding::BinaryLittleEndian,
                    b"binary_big_endian" => PlyEncoding::BinaryBigEndian,
                    _ => {
                        return Err(err(
                            line_no,
                            format!("unknown PLY format `{}`", text::show(f)),
                        ))
                    }
                });
                if t.next() != Some(b"1.0") {
                    return Err(err(
                        line_no,
                        "unsupported PLY version (expected 1.0)".into(),
                    ));
                }
            }
            Some(b"element") => {
                let name = t
                    .next()
                    .ok_or_else(|| err(line_no, "element without a name".into()))?;
                let count = t
                    .next()
                    .and_then(|c| std::str::from_utf8(c).ok()?.parse::<usize>().ok())
                    .ok_or_else(|| {
                        err(
                            line_no,
                            format!("element `{}` has no valid count", text::show(name)),
                        )
                    })?;
                elements.push(Element {
                    name: name.to_vec(),
                    count,
                    props: Vec::new(),
                    line: line_no,
                });
            }
            Some(b"property") => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| err(line_no, "property before any element".into()))?;
                let first = t.next().unwrap_or_default();
                let (list, ty) = if first == b"list" {
                    let ct = t.next().unwrap_or_default();
                    let count_ty = Ty::parse(ct).ok_or_else(|| {
                        err(
                            line_no,
                            format!("unknown list count type `{}`", text::show(ct)),
                        )
                    })?;
                    if !count_ty.is_int() {
                        return Err(err(
                            line_no,
                            "a list count type must be an integer type".into(),
                        ));
                    }
                    let it = t.next().unwrap_or_default();
                    let ty = Ty::parse(it).ok_or_else(|| {
                        err(
                            line_no,
                            format!("unknown property type `{}`", text::show(it)),
                        )
                    })?;
                    (Some(count_ty), ty)
                } else {
                    let ty = Ty::parse(first).ok_or_else(|| {
                        err(
                            line_no,
                            format!("unknown property type `{}`", text::show(first)),
                        )
                    })?;
                    (None, ty)
                };
                let name = t
                    .next()
                    .ok_or_else(|| err(line_no, "property without a name".into()))?;
                el.props.push(Property {
                    name: name.to_vec(),
                    list,
                    ty,
                });
            }
            Some(b"end_header") => break,
            Some(other) => {
                return Err(err(
                    line_no,
                    format!("unexpected `{}` in PLY header", text::show(other)),
                ))
            }
        }
    }
    let encoding =
        encoding.ok_or_else(|| parse_error(path, None, "PLY header has no `format` line"))?;
    Ok(Header {
        encoding,
        elements,
        data_start: offset,
        data_line: line_no + 1,
    })
}

/// Where property values come from: text tokens or packed binary.
trait Source {
    /// The next value of type `ty`, as f64 (exact for every PLY integer type).
    fn value(&mut self, ty: Ty) -> std::result::Result<f64, String>;
    /// Bytes (binary) or tokens (ASCII) left, for bounding row counts.
    fn budget(&self) -> usize;
    /// The current line, for ASCII error messages.
    fn line(&self) -> Option<usize>;
}

struct Binary<'a> {
    data: &'a [u8],
    pos: usize,
    big: bool,
}

impl Source for Binary<'_> {
    fn value(&mut self, ty: Ty) -> std::result::Result<f64, String> {
        let n = ty.size();
        let b = self
            .data
            .get(self.pos..self.pos + n)
            .ok_or_else(|| "file ends in the middle of the data (truncated?)".to_string())?;
        self.pos += n;
        let mut a = [0u8; 8];
        a[..n].copy_from_slice(b);
        if self.big {
            a[..n].reverse();
        }
        Ok(match ty {
            Ty::I8 => a[0] as i8 as f64,
            Ty::U8 => a[0] as f64,
            Ty::I16 => i16::from_le_bytes([a[0], a[1]]) as f64,
            Ty::U16 => u16::from_le_bytes([a[0], a[1]]) as f64,
            Ty::I32 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Ty::U32 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Ty::F32 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Ty::F64 => f64::from_le_bytes(a),
        })
    }
    fn budget(&self) -> usize {
        self.data.len() - self.pos
    }
    fn line(&self) -> Option<usize> {
        None
    }
}

struct Ascii<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl Source for Ascii<'_> {
    fn value(&mut self, ty: Ty) -> std::result::Result<f64, String> {
        let d = self.data;
        while self.pos < d.len() && d[self.pos].is_ascii_whitespace() {
            if d[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < d.len() && !d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        let tok = &d[start..self.pos];
        if tok.is_empty() {
            return Err("file ends in the middle of the data (truncated?)".into());
        }
        let s = std::str::from_utf8(tok)
            .map_err(|_| format!("`{}` is not a number", text::show(tok)))?;
        if ty.is_int() {
            s.parse::<i64>()
                .map(|v| v as f64)
                .map_err(|_| format!("`{}` is not an integer", text::show(tok)))
        } else {
            s.parse::<f64>()
                .map_err(|_| format!("`{}` is not a number", text::show(tok)))
        }
    }
    fn budget(&self) -> usize {
        // Every token takes at least one byte and one separator.
        (self.data.len() - self.pos).div_ceil(2)
    }
    fn line(&self) -> Option<usize> {
        Some(self.line)
    }
}

/// Reads a PLY file.
pub(crate) fn read(bytes: &[u8], path: &Path) -> Result<Mesh> {
    let h = parse_header(bytes, path)?;
    let data = &bytes[h.data_start..];
    match h.encoding {
        PlyEncoding::Ascii => read_data(
            &h,
            Ascii {
                data,
                pos: 0,
                line: h.data_line,
            },
            path,
        ),
        PlyEncoding::BinaryLittleEndian | PlyEncoding::BinaryBigEndian => read_data(
            &h,
            Binary {
                data,
                pos: 0,
                big: h.encoding == PlyEncoding::BinaryBigEndian,
            },
            path,
        ),
    }
}

fn find(props: &[Property], names: &[&[u8]]) -> Option<usize> {
    names
        .iter()
        .find_map(|n| props.iter().position(|p| p.name == *n && p.list.is_none()))
}

fn read_data<S: Source>(h: &Header, mut src: S, path: &Path) -> Result<Mesh> {
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut normals: Option<Vec<[f32; 3]>> = None;
    let mut uvs: Option<Vec<[f32; 2]>> = None;
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut nv: Option<usize> = None;
    let mut weld: Vec<u32> = Vec::new();
    let mut poly: Vec<u32> = Vec::new();
    for el in &h.elements {
        let header_err = |msg: String| parse_error(path, Some(el.line), msg);
        let min_row: usize = match src.line() {
            Some(_) => el.props.len(),
            None => el
                .props
                .iter()
                .map(|p| p.list.map_or(p.ty.size(), Ty::size))
                .sum(),
        };
        if min_row == 0 {
            if el.name == b"vertex" {
                return Err(header_err("vertex element has no properties".into()));
            }
            // Rows without properties take no room: nothing to read.
            continue;
        }
        if el.count > src.budget() / min_row {
            return Err(header_err(format!(
                "element `{}` claims {} rows, more than the rest of the file can hold",
                text::show(&el.name),
                el.count
            )));
        }
        let data_err = |src: &S, row: usize, msg: String| match src.line() {
            Some(l) => parse_error(path, Some(l), msg),
            None => parse_error(
                path,
                None,
                format!("element `{}` row {row}: {msg}", text::show(&el.name)),
            ),
        };
        match el.name.as_slice() {
            b"vertex" if nv.is_none() => {
                let xyz = [b"x".as_slice(), b"y", b"z"].map(|n| find(&el.props, &[n]));
                let [Some(x), Some(y), Some(z)] = xyz else {
                    return Err(header_err(
                        "vertex element lacks an x, y or z property".into(),
                    ));
                };
                let nxyz = [b"nx".as_slice(), b"ny", b"nz"].map(|n| find(&el.props, &[n]));
                let uv = [
                    find(&el.props, &[b"u", b"s", b"texture_u", b"texture_s"]),
                    find(&el.props, &[b"v", b"t", b"texture_v", b"texture_t"]),
                ];
                if el.count > u32::MAX as usize {
                    return Err(header_err(
                        "more vertices than 32-bit indices can address".into(),
                    ));
                }
                positions.reserve_exact(el.count);
                let want_n = nxyz.iter().all(Option::is_some);
                let want_uv = uv.iter().all(Option::is_some);
                let mut ns = Vec::with_capacity(if want_n { el.count } else { 0 });
                let mut ts = Vec::with_capacity(if want_uv { el.count } else { 0 });
                // densify's own extension: `weld`, the weld id of a seam copy.
                let weld_prop = el
                    .props
                    .iter()
                    .position(|p| p.name == b"weld" && p.list.is_none() && p.ty.is_int());
                let mut welds = Vec::with_capacity(if weld_prop.is_some() { el.count } else { 0 });
                let mut row_vals = vec![0f64; el.props.len()];
                for row in 0..el.count {
                    for (k, p) in el.props.iter().enumerate() {
                        row_vals[k] = match p.list {
                            None => src.value(p.ty).map_err(|m| data_err(&src, row, m))?,
                            Some(ct) => {
                                skip_list(&mut src, ct, p.ty)
                                    .map_err(|m| data_err(&src, row, m))?;
                                0.0
                            }
                        };
                    }
                    positions.push([row_vals[x] as f32, row_vals[y] as f32, row_vals[z] as f32]);
                    if want_n {
                        ns.push(nxyz.map(|i| row_vals[i.unwrap_or(0)] as f32));
                    }
                    if want_uv {
                        ts.push(uv.map(|i| row_vals[i.unwrap_or(0)] as f32));
                    }
                    if let Some(w) = weld_prop {
                        let w = row_vals[w];
                        if !(w >= 0.0 && w < el.count as f64) {
                            return Err(data_err(
                                &src,
                                row,
                                format!("weld id {w} out of range ({} vertices)", el.count),
                            ));
                        }
                        welds.push(w as u32);
                    }
                }
                if welds.iter().enumerate().any(|(i, &w)| w as usize != i) {
                    weld = welds;
                }
                nv = Some(el.count);
                normals = want_n.then_some(ns);
                uvs = want_uv.then_some(ts);
            }
            b"face" if faces.is_empty() => {
                let Some(vi) = el.props.iter().position(|p| {
                    (p.name == b"vertex_indices" || p.name == b"vertex_index") && p.list.is_some()
                }) else {
                    return Err(header_err(
                        "face element lacks a `vertex_indices` list property".into(),
                    ));
                };
                if !el.props[vi].ty.is_int() {
                    return Err(header_err(
                        "face vertex indices must have an integer type".into(),
                    ));
                }
                let Some(nv) = nv else {
                    return Err(header_err(
                        "face element comes before the vertex element".into(),
                    ));
                };
                faces.reserve(el.count);
                for row in 0..el.count {
                    for (k, p) in el.props.iter().enumerate() {
                        match p.list {
                            None => {
                                src.value(p.ty).map_err(|m| data_err(&src, row, m))?;
                            }
                            Some(ct) if k == vi => {
                                let n =
                                    list_len(&mut src, ct).map_err(|m| data_err(&src, row, m))?;
                                if n < 3 {
                                    return Err(data_err(
                                        &src,
                                        row,
                                        format!("face with {n} vertices (need at least 3)"),
                                    ));
                                }
                                poly.clear();
                                for _ in 0..n {
                                    let v = src.value(p.ty).map_err(|m| data_err(&src, row, m))?;
                                    if !(v >= 0.0 && v < nv as f64) {
                                        return Err(data_err(
                                            &src,
                                            row,
                                            format!(
                                                "vertex index {v} out of range (the file has {nv} vertices)"
                                            ),
                                        ));
                                    }
                                    poly.push(v as u32);
                                }
                                for k in 2..poly.len() {
                                    faces.push([poly[0], poly[k - 1], poly[k]]);
                                }
                            }
                            Some(ct) => {
                                skip_list(&mut src, ct, p.ty)
                                    .map_err(|m| data_err(&src, row, m))?;
                            }
                        }
                    }
                }
            }
            _ => {
                for row in 0..el.count {
                    for p in &el.props {
                        match p.list {
                            None => {
                                src.value(p.ty).map_err(|m| data_err(&src, row, m))?;
                            }
                            Some(ct) => {
                                skip_list(&mut src, ct, p.ty)
                                    .map_err(|m| data_err(&src, row, m))?;
                            }
                        }
                    }
                }
            }
        }
    }
    let Some(nv) = nv else {
        return Err(parse_error(path, None, "PLY file has no vertex element"));
    };
    Ok(Mesh {
        positions,
        normals,
        uvs,
        faces,
        weld,
        file_vertex_count: nv,
        ..Mesh::default()
    })
}

fn list_len<S: Source>(src: &mut S, ct: Ty) -> std::result::Result<usize, String> {
    let n = src.value(ct)?;
    if n < 0.0 {
        return Err(format!("negative list length {n}"));
    }
    let n = n as usize;
    // Each item takes at least one byte or token: a longer list is a lie.
    if n > src.budget() {
        return Err(format!("list of {n} items runs past the end of the file"));
    }
    Ok(n)
}

fn skip_list<S: Source>(src: &mut S, ct: Ty, ty: Ty) -> std::result::Result<(), String> {
    let n = list_len(src, ct)?;
    for _ in 0..n {
        src.value(ty)?;
    }
    Ok(())
}

/// Writes PLY: `x y z`, `nx ny nz` and `s t` as float, faces as
/// `list uchar int vertex_indices`. A mesh with seams also gets a `uint weld` vertex
/// property (each vertex's weld id), which other tools ignore and this reader uses.
pub(crate) fn write(mesh: &Mesh, encoding: PlyEncoding) -> Vec<u8> {
    let mut h = String::from("ply\n");
    h.push_str(match encoding {
        PlyEncoding::Ascii => "format ascii 1.0\n",
        PlyEncoding::BinaryLittleEndian => "format binary_little_endian 1.0\n",
        PlyEncoding::BinaryBigEndian => "format binary_big_endian 1.0\n",
    });
    h.push_str("comment written by densify\n");
    let _ = writeln!(h, "element vertex {}", mesh.positions.len());
    h.push_str("property float x\nproperty float y\nproperty float z\n");
    if mesh.normals.is_some() {
        h.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    if mesh.uvs.is_some() {
        h.push_str("property float s\nproperty float t\n");
    }
    let welded = !mesh.weld.is_empty();
    if welded {
        h.push_str("property uint weld\n");
    }
    let _ = writeln!(h, "element face {}", mesh.faces.len());
    h.push_str("property list uchar int vertex_indices\nend_header\n");
    let mut out = h.into_bytes();
    let row = |v: usize| -> Vec<f32> {
        let mut r = mesh.positions[v].to_vec();
        if let Some(ns) = &mesh.normals {
            r.extend_from_slice(&ns[v]);
        }
        if let Some(ts) = &mesh.uvs {
            r.extend_from_slice(&ts[v]);
        }
        r
    };
    match encoding {
        PlyEncoding::Ascii => {
            let mut s = String::new();
            for v in 0..mesh.positions.len() {
                let r = row(v);
                let mut strs: Vec<String> = r.iter().map(|x| x.to_string()).collect();
                if welded {
                    strs.push(mesh.weld[v].to_string());
                }
                s.push_str(&strs.join(" "));
                s.push('\n');
            }
            for f in &mesh.faces {
                let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
            }
            out.extend_from_slice(s.as_bytes());
        }
        PlyEncoding::BinaryLittleEndian | PlyEncoding::BinaryBigEndian => {
            let big = encoding == PlyEncoding::BinaryBigEndian;
            let f32b = |x: f32| {
                if big {
                    x.to_be_bytes()
                } else {
                    x.to_le_bytes()
                }
            };
            let i32b = |x: i32| {
                if big {
                    x.to_be_bytes()
                } else {
                    x.to_le_bytes()
                }
            };
            for v in 0..mesh.positions.len() {
                for x in row(v) {
                    out.extend_from_slice(&f32b(x));
                }
                if welded {
                    let w = mesh.weld[v];
                    out.extend_from_slice(&if big {
                        w.to_be_bytes()
                    } else {
                        w.to_le_bytes()
                    });
                }
            }
            for f in &mesh.faces {
                out.push(3);
                for &v in f {
                    out.extend_from_slice(&i32b(v as i32));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "ply\nformat ascii 1.0\ncomment c\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nproperty uchar flags\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3 7\n0 1\n";

    #[test]
    fn ascii_quad_with_extra_properties_and_elements() {
        let m = read(ASCII.as_bytes(), Path::new("t.ply")).unwrap();
        assert_eq!(m.positions[2], [1.0, 1.0, 0.0]);
        assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
        assert!(m.normals.is_none());
    }

    #[test]
    fn big_endian_double_and_ushort_indices() {
        let mut b = b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nelement face 1\nproperty list uchar ushort vertex_indices\nend_header\n".to_vec();
        for p in [[0.0f64, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
            for x in p {
                b.extend_from_slice(&x.to_be_bytes());
            }
        }
        b.push(3);
        for i in [2u16, 1, 0] {
            b.extend_from_slice(&i.to_be_bytes());
        }
        let m = read(&b, Path::new("t.ply")).unwrap();
        assert_eq!(m.positions[1], [1.0, 0.0, 0.0]);
        assert_eq!(m.faces, vec![[2, 1, 0]]);
    }

    #[test]
    fn absurd_count_fails_before_allocating() {
        let s = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
        let e = read(s.as_bytes(), Path::new("t.ply"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.ply:3") && e.contains("claims 1000000000000 rows"),
            "{e}"
        );
    }

    #[test]
    fn ascii_errors_name_the_line() {
        let bad = ASCII.replace("1 1 0 9", "1 q 0 9");
        let e = read(bad.as_bytes(), Path::new("t.ply"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.ply:18") && e.contains("`q`"), "{e}");
        let bad = ASCII.replace("4 0 1 2 3 7", "4 0 1 2 8 7");
        let e = read(bad.as_bytes(), Path::new("t.ply"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.ply:20") && e.contains("out of range"), "{e}");
    }
}
