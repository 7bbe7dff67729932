//! Invariant checker for simplification results, used by the tests and available to
//! callers who want to verify a result.
//!
//! Checked: every face index and origin is in range; every coordinate, normal and UV is
//! finite (when the input's are); no output face repeats a vertex;
//! every frozen input face is present with the same corners (same input vertices in the
//! same order) and bit-identical positions, normals and UVs; the face count stays
//! within the reported numbers; and, when the input was manifold, the output is
//! manifold with the same Euler characteristic per the whole mesh.

use super::Simplified;
use crate::mesh::{Mesh, Topology};

/// Checks `out` against the `input` and the frozen flags it was made with.
pub fn check_result(input: &Mesh, frozen: &[bool], out: &Simplified) -> Result<(), String> {
    let m = &out.mesh;
    let nv = m.positions.len();
    if out.vertex_origin.len() != nv {
        return Err("vertex_origin length differs from vertex count".into());
    }
    if out.face_origin.len() != m.faces.len() || out.faces_out != m.faces.len() {
        return Err("face counts disagree".into());
    }
    for (i, &o) in out.vertex_origin.iter().enumerate() {
        if o as usize >= input.positions.len() {
            return Err(format!("vertex {i}: origin {o} out of range"));
        }
    }
    let finite = |m: &Mesh| {
        m.positions.iter().flatten().all(|c| c.is_finite())
            && m.normals.iter().flatten().flatten().all(|c| c.is_finite())
            && m.uvs.iter().flatten().flatten().all(|c| c.is_finite())
    };
    if finite(input) && !finite(m) {
        return Err("a coordinate, normal or UV of the output is not finite".into());
    }
    for (i, f) in m.faces.iter().enumerate() {
        if f.iter().any(|&v| v as usize >= nv) {
            return Err(format!("face {i} index out of range"));
        }
        let w = f.map(|v| m.weld_id(v));
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
            let o = out.face_origin[i] as usize;
            let wi = input.faces[o].map(|v| input.weld_id(v));
            if !(wi[0] == wi[1] || wi[1] == wi[2] || wi[0] == wi[2]) {
                return Err(format!("face {i} became degenerate (repeats a vertex)"));
            }
        }
    }
    let mut present = vec![false; input.faces.len()];
    for (i, &o) in out.face_origin.iter().enumerate() {
        let o = o as usize;
        if present[o] {
            return Err(format!("input face {o} appears twice"));
        }
        present[o] = true;
        if frozen.get(o).copied().unwrap_or(false) {
            let corners = m.faces[i].map(|v| out.vertex_origin[v as usize]);
            if corners != input.faces[o] {
                return Err(format!("frozen face {o} changed its vertices"));
            }
            for (k, &v) in m.faces[i].iter().enumerate() {
                let r = corners[k] as usize;
                let same = m.positions[v as usize].map(f32::to_bits)
                    == input.positions[r].map(f32::to_bits)
                    && m.normals.as_ref().map(|n| n[v as usize].map(f32::to_bits))
                        == input.normals.as_ref().map(|n| n[r].map(f32::to_bits))
                    && m.uvs.as_ref().map(|n| n[v as usize].map(f32::to_bits))
                        == input.uvs.as_ref().map(|n| n[r].map(f32::to_bits));
                if !same {
                    return Err(format!("frozen face {o}: vertex {r} changed"));
                }
            }
        }
    }
    for (f, &z) in frozen.iter().enumerate() {
        if z && !present[f] {
            return Err(format!("frozen face {f} is missing"));
        }
    }
    let ti = Topology::build(input).map_err(|e| e.to_string())?;
    if ti.is_manifold() {
        let to = Topology::build(m).map_err(|e| e.to_string())?;
        if !to.is_manifold() {
            return Err("manifold input gave a non-manifold output".into());
        }
        if to.euler_characteristic() != ti.euler_characteristic() {
            return Err(format!(
                "Euler characteristic changed from {} to {}",
                ti.euler_characteristic(),
                to.euler_characteristic()
            ));
        }
        if to.boundary_loops.len() != ti.boundary_loops.len() {
            return Err("number of boundary loops changed".into());
        }
    }
    Ok(())
}
