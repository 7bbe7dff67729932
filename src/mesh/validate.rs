//! Validation and explicit repair.
//!
//! [`validate`] reports every problem with what it is and where; it never changes the
//! mesh. Callers choose to reject or to call [`repair`] with the steps they want —
//! repair is never silent.

use super::Mesh;
use std::collections::HashMap;
use std::fmt;

/// One problem found in a mesh.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Finding {
    /// A position has a NaN or infinite coordinate.
    NonFinitePosition {
        /// Vertex index.
        vertex: u32,
    },
    /// A normal or UV has a NaN or infinite component.
    NonFiniteAttribute {
        /// Vertex index.
        vertex: u32,
        /// "normal" or "uv".
        attribute: &'static str,
    },
    /// An attribute array or the face-group array has the wrong length.
    AttributeLength {
        /// Which array.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// The length it should have.
        expected: usize,
    },
    /// A face refers to a vertex that does not exist.
    IndexOutOfRange {
        /// Face index.
        face: u32,
        /// The offending vertex index.
        index: u32,
    },
    /// A face names the same (welded) vertex twice.
    RepeatedIndex {
        /// Face index.
        face: u32,
    },
    /// A face with distinct vertices but zero area (collinear or coincident positions).
    ZeroArea {
        /// Face index.
        face: u32,
    },
    /// A face with the same three (welded) vertices as an earlier face.
    DuplicateFace {
        /// Face index.
        face: u32,
        /// The earlier face.
        first: u32,
    },
    /// A vertex that no face uses.
    UnreferencedVertex {
        /// Vertex index.
        vertex: u32,
    },
    /// A weld id outside the vertex range.
    WeldOutOfRange {
        /// Vertex index.
        vertex: u32,
    },
    /// The mesh has no faces (an empty file, or vertices only): no command or entry
    /// point works on it.
    NoFaces,
}

impl Finding {
    /// A short stable name of the kind of problem.
    pub fn kind(&self) -> &'static str {
        match self {
            Finding::NonFinitePosition { .. } => "non_finite_position",
            Finding::NonFiniteAttribute { .. } => "non_finite_attribute",
            Finding::AttributeLength { .. } => "attribute_length",
            Finding::IndexOutOfRange { .. } => "index_out_of_range",
            Finding::RepeatedIndex { .. } => "repeated_index",
            Finding::ZeroArea { .. } => "zero_area",
            Finding::DuplicateFace { .. } => "duplicate_face",
            Finding::UnreferencedVertex { .. } => "unreferenced_vertex",
            Finding::WeldOutOfRange { .. } => "weld_out_of_range",
            Finding::NoFaces => "no_faces",
        }
    }

    /// Whether algorithms cannot run on a mesh with this problem at all (as opposed to
    /// a blemish they tolerate).
    pub fn is_fatal(&self) -> bool {
        matches!(
            self,
            Finding::NonFinitePosition { .. }
                | Finding::NonFiniteAttribute { .. }
                | Finding::AttributeLength { .. }
                | Finding::IndexOutOfRange { .. }
                | Finding::WeldOutOfRange { .. }
                | Finding::NoFaces
        )
    }
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Finding::NonFinitePosition { vertex } => {
                write!(f, "vertex {vertex} has a NaN or infinite coordinate")
            }
            Finding::NonFiniteAttribute { vertex, attribute } => {
                write!(f, "vertex {vertex} has a NaN or infinite {attribute}")
            }
            Finding::AttributeLength {
                attribute,
                len,
                expected,
            } => {
                write!(f, "{attribute} has {len} entries, expected {expected}")
            }
            Finding::IndexOutOfRange { face, index } => {
                write!(
                    f,
                    "face {face} refers to vertex {index}, which does not exist"
                )
            }
            Finding::RepeatedIndex { face } => write!(f, "face {face} repeats a vertex"),
            Finding::ZeroArea { face } => write!(f, "face {face} has zero area"),
            Finding::DuplicateFace { face, first } => {
                write!(f, "face {face} duplicates face {first}")
            }
            Finding::UnreferencedVertex { vertex } => {
                write!(f, "vertex {vertex} is used by no face")
            }
            Finding::WeldOutOfRange { vertex } => {
                write!(f, "vertex {vertex} has a weld id out of range")
            }
            Finding::NoFaces => write!(f, "the mesh has no faces"),
        }
    }
}

/// All findings of one validation run.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct Report {
    /// Every finding, in mesh order.
    pub findings: Vec<Finding>,
}

impl Report {
    /// Whether nothing was found.
    pub fn is_clean(&self) -> bool {
        self.findings.is_empty()
    }

    /// Whether any finding makes the mesh unusable.
    pub fn has_fatal(&self) -> bool {
        self.findings.iter().any(Finding::is_fatal)
    }

    /// The first fatal finding, if any.
    pub fn first_fatal(&self) -> Option<&Finding> {
        self.findings.iter().find(|f| f.is_fatal())
    }

    /// `(kind, count)` for each kind present, in a fixed order.
    pub fn counts(&self) -> Vec<(&'static str, usize)> {
        let mut out: Vec<(&'static str, usize)> = Vec::new();
        for f in &self.findings {
            match out.iter_mut().find(|(k, _)| *k == f.kind()) {
                Some((_, c)) => *c += 1,
                None => out.push((f.kind(), 1)),
            }
        }
        out
    }
}

/// Checks a mesh for NaN/inf data, bad indices, repeated indices, zero-area and
/// duplicate faces, and unreferenced vertices.
pub fn validate(mesh: &Mesh) -> Report {
    scan(mesh, false)
}

/// The first fatal problem [`validate`] would report (the same as
/// `validate(mesh).first_fatal()`), without the work for the non-fatal ones
/// (duplicate faces, zero areas, unreferenced vertices): a cheap gate for algorithms.
pub fn first_fatal(mesh: &Mesh) -> Option<Finding> {
    scan(mesh, true).findings.into_iter().next()
}

/// The first face (in order) with an index of `n` or more, and that index: one serial
/// streaming pass (measured 5 times faster than rayon's `position_first` over 1.1M
/// faces, 2 against 10 ms).
pub(crate) fn index_out_of_range(faces: &[[u32; 3]], n: usize) -> Option<(usize, u32)> {
    faces
        .iter()
        .enumerate()
        .find_map(|(fi, f)| f.iter().find(|&&v| v as usize >= n).map(|&v| (fi, v)))
}

/// [`Finding::NoFaces`] if the mesh has no faces: the first check of [`validate`] and
/// [`first_fatal`], and the one check of the entry points that do not run them
/// (detection), so an empty mesh is refused everywhere with the same message.
pub fn no_faces(mesh: &Mesh) -> Option<Finding> {
    mesh.faces.is_empty().then_some(Finding::NoFaces)
}

/// All findings, or with `fatal_only` just the fatal ones (in the same order).
fn scan(mesh: &Mesh, fatal_only: bool) -> Report {
    let n = mesh.positions.len();
    let mut findings: Vec<Finding> = no_faces(mesh).into_iter().collect();
    for (name, len, want) in [
        ("normals", mesh.normals.as_ref().map(Vec::len), n),
        ("uvs", mesh.uvs.as_ref().map(Vec::len), n),
        (
            "face_groups",
            mesh.face_groups.as_ref().map(Vec::len),
            mesh.faces.len(),
        ),
        (
            "weld",
            (!mesh.weld.is_empty()).then_some(mesh.weld.len()),
            n,
        ),
    ] {
        if let Some(len) = len {
            if len != want {
                findings.push(Finding::AttributeLength {
                    attribute: name,
                    len,
                    expected: want,
                });
            }
        }
    }
    if findings.iter().any(|f| {
        matches!(
            f,
            Finding::AttributeLength {
                attribute: "weld",
                ..
            }
        )
    }) {
        return Report { findings };
    }
    for (v, p) in mesh.positions.iter().enumerate() {
        if p.iter().any(|c| !c.is_finite()) {
            findings.push(Finding::NonFinitePosition { vertex: v as u32 });
        }
    }
    if let Some(ns) = &mesh.normals {
        for (v, p) in ns.iter().enumerate() {
            if p.iter().any(|c| !c.is_finite()) {
                findings.push(Finding::NonFiniteAttribute {
                    vertex: v as u32,
                    attribute: "normal",
                });
            }
        }
    }
    if let Some(ts) = &mesh.uvs {
        for (v, p) in ts.iter().enumerate() {
            if p.iter().any(|c| !c.is_finite()) {
                findings.push(Finding::NonFiniteAttribute {
                    vertex: v as u32,
                    attribute: "uv",
                });
            }
        }
    }
    for (v, &w) in mesh.weld.iter().enumerate() {
        if w as usize >= n {
            findings.push(Finding::WeldOutOfRange { vertex: v as u32 });
        }
    }
    let weld_ok = !findings
        .iter()
        .any(|f| matches!(f, Finding::WeldOutOfRange { .. }));
    let mut used = vec![false; n];
    let mut seen: HashMap<[u32; 3], u32> = HashMap::new();
    for (fi, f) in mesh.faces.iter().enumerate() {
        let fi = fi as u32;
        if let Some(&bad) = f.iter().find(|&&v| v as usize >= n) {
            findings.push(Finding::IndexOutOfRange {
                face: fi,
                index: bad,
            });
            continue;
        }
        if fatal_only {
            continue;
        }
        for &v in f {
            used[v as usize] = true;
        }
        let w = if weld_ok {
            f.map(|v| mesh.weld_id(v))
        } else {
            *f
        };
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
            findings.push(Finding::RepeatedIndex { face: fi });
            continue;
        }
        if mesh.face_area(f) == 0.0 {
            findings.push(Finding::ZeroArea { face: fi });
        }
        let mut key = w;
        key.sort_unstable();
        match seen.get(&key) {
            Some(&first) => findings.push(Finding::DuplicateFace { face: fi, first }),
            None => {
                seen.insert(key, fi);
            }
        }
    }
    for (v, &u) in used.iter().enumerate() {
        if !u && !fatal_only {
            findings.push(Finding::UnreferencedVertex { vertex: v as u32 });
        }
    }
    Report { findings }
}

/// Repair steps, each opt-in.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Repair {
    /// Weld vertices with bit-identical positions (sets weld ids; keeps render vertices).
    pub weld: bool,
    /// Drop faces that repeat a vertex or have zero area.
    pub drop_degenerate: bool,
    /// Drop faces whose vertex set equals an earlier face's.
    pub drop_duplicates: bool,
    /// Drop vertices no face uses, renumbering the rest in order.
    pub drop_unreferenced: bool,
}

/// What a repair did.
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize)]
pub struct RepairLog {
    /// Faces removed as degenerate.
    pub degenerate_faces: usize,
    /// Faces removed as duplicates.
    pub duplicate_faces: usize,
    /// Vertices removed as unreferenced.
    pub unreferenced_vertices: usize,
    /// For each remaining vertex, its index before the repair (identity when no vertex
    /// was removed).
    #[serde(skip)]
    pub vertex_origin: Vec<u32>,
}

/// Applies the chosen repairs. Fails on fatal findings (non-finite data, bad indices),
/// which no repair can fix without inventing data.
pub fn repair(mesh: &mut Mesh, steps: Repair) -> crate::Result<RepairLog> {
    let report = validate(mesh);
    if let Some(f) = report.first_fatal() {
        return Err(crate::Error::input(format!("cannot repair: {f}")));
    }
    let mut log = RepairLog::default();
    if steps.weld {
        mesh.weld_by_position();
    }
    if steps.drop_degenerate || steps.drop_duplicates {
        let mut seen: HashMap<[u32; 3], ()> = HashMap::new();
        let mut keep = Vec::with_capacity(mesh.faces.len());
        for f in &mesh.faces {
            let w = f.map(|v| mesh.weld_id(v));
            let degenerate =
                w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || mesh.face_area(f) == 0.0;
            if degenerate && steps.drop_degenerate {
                log.degenerate_faces += 1;
                keep.push(false);
                continue;
            }
            let mut key = w;
            key.sort_unstable();
            if steps.drop_duplicates && seen.insert(key, ()).is_some() {
                log.duplicate_faces += 1;
                keep.push(false);
                continue;
            }
            keep.push(true);
        }
        let mut k = keep.iter();
        mesh.faces.retain(|_| *k.next().unwrap_or(&true));
        if let Some(g) = &mut mesh.face_groups {
            let mut k = keep.iter();
            g.retain(|_| *k.next().unwrap_or(&true));
        }
    }
    let n = mesh.positions.len();
    log.vertex_origin = (0..n as u32).collect();
    if steps.drop_unreferenced {
        let mut used = vec![false; n];
        for f in &mesh.faces {
            for &v in f {
                used[v as usize] = true;
            }
        }
        let mut new_index = vec![u32::MAX; n];
        let mut origin = Vec::new();
        for v in 0..n {
            if used[v] {
                new_index[v] = origin.len() as u32;
                origin.push(v as u32);
            }
        }
        log.unreferenced_vertices = n - origin.len();
        if log.unreferenced_vertices > 0 {
            // Seam copies weld to a file vertex, which is referenced whenever a copy is;
            // if the representative went, the first surviving copy stands in.
            let old_weld = mesh.weld_ids();
            let mut rep_new: HashMap<u32, u32> = HashMap::new();
            let mut weld = Vec::with_capacity(origin.len());
            for (i, &o) in origin.iter().enumerate() {
                let w = old_weld[o as usize];
                let id = if used[w as usize] {
                    new_index[w as usize]
                } else {
                    *rep_new.entry(w).or_insert(i as u32)
                };
                weld.push(id);
            }
            mesh.positions = origin.iter().map(|&o| mesh.positions[o as usize]).collect();
            if let Some(ns) = &mesh.normals {
                mesh.normals = Some(origin.iter().map(|&o| ns[o as usize]).collect());
            }
            if let Some(ts) = &mesh.uvs {
                mesh.uvs = Some(origin.iter().map(|&o| ts[o as usize]).collect());
            }
            for f in &mut mesh.faces {
                *f = f.map(|v| new_index[v as usize]);
            }
            let identity = weld.iter().enumerate().all(|(i, &w)| w == i as u32);
            mesh.weld = if identity { Vec::new() } else { weld };
            mesh.file_vertex_count = origin
                .iter()
                .take_while(|&&o| (o as usize) < mesh.file_vertex_count)
                .count();
            log.vertex_origin = origin;
        }
    }
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri_pair() -> Mesh {
        Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [5.0, 5.0, 5.0],
            ],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn clean_mesh_only_reports_the_stray_vertex() {
        let r = validate(&tri_pair());
        assert_eq!(r.findings, vec![Finding::UnreferencedVertex { vertex: 4 }]);
        assert!(!r.has_fatal());
    }

    #[test]
    fn every_kind_is_found_where_it_is() {
        let mut m = tri_pair();
        m.positions[3][1] = f32::NAN;
        m.faces.push([0, 0, 1]); // face 2: repeated index
        m.faces.push([0, 1, 7]); // face 3: out of range
        m.faces.push([2, 1, 0]); // face 4: duplicate of face 0
        m.positions.push([2.0, 0.0, 0.0]); // vertex 5: collinear with 0 and 1
        m.faces.push([0, 1, 5]); // face 5: zero area
        let r = validate(&m);
        assert!(r
            .findings
            .contains(&Finding::NonFinitePosition { vertex: 3 }));
        assert!(r.findings.contains(&Finding::RepeatedIndex { face: 2 }));
        assert!(r
            .findings
            .contains(&Finding::IndexOutOfRange { face: 3, index: 7 }));
        assert!(r
            .findings
            .contains(&Finding::DuplicateFace { face: 4, first: 0 }));
        assert!(r.findings.contains(&Finding::ZeroArea { face: 5 }));
        assert!(r
            .findings
            .contains(&Finding::UnreferencedVertex { vertex: 4 }));
        assert!(r.has_fatal());
        assert_eq!(
            first_fatal(&m),
            Some(Finding::NonFinitePosition { vertex: 3 })
        );
        m.positions[3][1] = 0.0;
        assert_eq!(
            first_fatal(&m),
            Some(Finding::IndexOutOfRange { face: 3, index: 7 })
        );
        assert_eq!(first_fatal(&m).as_ref(), validate(&m).first_fatal());
        m.faces.remove(3);
        assert_eq!(first_fatal(&m), None);
        assert!(validate(&m).has_fatal() == first_fatal(&m).is_some());
        m.faces.push([0, 1, 7]);
        assert!(repair(&mut m, Repair::default()).is_err());
    }

    #[test]
    fn repair_drops_what_it_is_asked_to_and_nothing_else() {
        let mut m = tri_pair();
        m.faces.push([0, 2, 2]);
        m.faces.push([3, 0, 2]);
        let before = m.clone();
        let log = repair(
            &mut m,
            Repair {
                drop_degenerate: true,
                ..Repair::default()
            },
        )
        .unwrap();
        assert_eq!(log.degenerate_faces, 1);
        assert_eq!(m.faces.len(), 3);
        assert_eq!(m.positions, before.positions);
        let log = repair(
            &mut m,
            Repair {
                drop_duplicates: true,
                drop_unreferenced: true,
                ..Repair::default()
            },
        )
        .unwrap();
        assert_eq!(log.duplicate_faces, 1);
        assert_eq!(log.unreferenced_vertices, 1);
        assert_eq!(log.vertex_origin, vec![0, 1, 2, 3]);
        assert!(validate(&m).is_clean());
    }
}
