//! Mesh loading for the subcommands. Until the library's file formats land this reads
//! ASCII OFF only.

use densify::{Error, Mesh, Result};
use std::path::Path;

/// Reads a mesh file.
pub fn read(path: &Path) -> Result<Mesh> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let bad = |m: &str| Error::Parse {
        path: path.to_path_buf(),
        line: None,
        message: m.to_string(),
    };
    let mut tok = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .flat_map(|l| l.split_whitespace());
    let head = tok.next().ok_or_else(|| bad("empty file"))?;
    if head != "OFF" {
        return Err(bad("only ASCII OFF is supported by this build"));
    }
    let mut num = || -> Result<f64> {
        tok.next()
            .ok_or_else(|| bad("unexpected end of file"))?
            .parse::<f64>()
            .map_err(|_| bad("malformed number"))
    };
    let (nv, nf, _) = (num()? as usize, num()? as usize, num()?);
    let mut positions = Vec::with_capacity(nv);
    for _ in 0..nv {
        positions.push([num()? as f32, num()? as f32, num()? as f32]);
    }
    let mut faces = Vec::with_capacity(nf);
    for _ in 0..nf {
        let k = num()? as usize;
        let idx: Vec<u32> = (0..k)
            .map(|_| num().map(|v| v as u32))
            .collect::<Result<_>>()?;
        if idx.iter().any(|&i| i as usize >= nv) {
            return Err(bad("face index out of range"));
        }
        for j in 1..k.saturating_sub(1) {
            faces.push([idx[0], idx[j], idx[j + 1]]);
        }
    }
    Ok(Mesh::from_triangles(positions, faces))
}
