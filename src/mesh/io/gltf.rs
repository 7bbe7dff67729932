//! glTF 2.0 and GLB reader and writer.
//!
//! Reference: Khronos, "glTF 2.0 Specification"
//! (<https://registry.khronos.org/glTF/specs/2.0/glTF-2.0.html>). The `gltf` crate
//! parses and validates the JSON and the GLB container; accessor data is decoded here,
//! with every offset, stride and count checked against the buffer it points into.
//!
//! Reading, in outline:
//! 1. buffers: the GLB binary chunk, `data:` URIs (base64), or files relative to the
//!    glTF's folder (no absolute paths, no `..`);
//! 2. every primitive of every mesh, in document order, whose mode is triangles,
//!    triangle strip or triangle fan (points and lines are skipped with a warning);
//!    POSITION (float VEC3), NORMAL (float VEC3), TEXCOORD_0 (float or normalised
//!    unsigned VEC2) and indices (unsigned scalar) are read;
//! 3. vertices are concatenated in that order, so vertex `i` is element `i` of the
//!    concatenated POSITION accessors. Primitives that share the same attribute
//!    accessors (one vertex buffer, several index ranges, as engines and this writer
//!    store material groups) share one copy of the vertices;
//! 4. node transforms are **applied**: each mesh is transformed by the world matrix of
//!    the first node that instances it in the default scene (depth-first); a mesh no
//!    node instances keeps its coordinates, and further instances are not duplicated.
//!    Normals get the inverse-transpose, and winding is flipped under mirroring;
//! 5. one face group per primitive (mesh name, material name); then vertices are
//!    welded by exact position, since glTF stores seams by duplication only.
//!
//! Writing stores the mesh in one buffer (a `data:` URI for `.gltf`, the binary chunk
//! for `.glb`), with shared POSITION/NORMAL/TEXCOORD_0 accessors and one mesh per face
//! group, each instanced by an untransformed node.

use super::parse_error;
use crate::mesh::material::{AlphaMode, ImageSet, Material, Materials, Sampler, Texture};
use crate::mesh::Group;
use crate::{Error, Mesh, Result};
use base64::Engine as _;
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;
use gltf::Semantic;
use std::collections::HashMap;
use std::path::{Component, Path};

type M4 = [[f64; 4]; 4];

const IDENTITY: M4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

/// Reads glTF JSON or GLB. `base` is the folder for external buffers.
pub(crate) fn read(bytes: &[u8], path: &Path, base: Option<&Path>) -> Result<Mesh> {
    let (doc, buffers) = parse(bytes, path, base)?;
    build(&doc, &buffers, path, |_| true)
}

/// Reads every mesh of a glTF JSON or GLB file as a mesh of its own, in document
/// order (each with the transform of the first node instancing it in the default
/// scene, as [`read`] applies it).
pub(crate) fn read_meshes(bytes: &[u8], path: &Path, base: Option<&Path>) -> Result<Vec<Mesh>> {
    let (doc, buffers) = parse(bytes, path, base)?;
    (0..doc.meshes().len())
        .map(|i| build(&doc, &buffers, path, |m| m == i))
        .collect()
}

/// The document and its buffers, checked.
fn parse(bytes: &[u8], path: &Path, base: Option<&Path>) -> Result<(gltf::Document, Vec<Vec<u8>>)> {
    let err = |m: String| parse_error(path, None, m);
    // The gltf crate (1.4) underflows on a GLB whose declared length is below the
    // 12-byte header; check that here.
    if let Some(len) = bytes.strip_prefix(b"glTF").and_then(|b| b.get(4..8)) {
        let len = u32::from_le_bytes([len[0], len[1], len[2], len[3]]);
        if len < 12 {
            return Err(err(format!(
                "GLB header declares a length of {len} bytes, less than the header itself"
            )));
        }
    }
    let g = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| err(format!("invalid glTF: {e}")))?;
    // gltf-json (1.4) validation indexes the accessor list with a primitive's POSITION
    // index before checking it (found by fuzzing); check it first.
    let root = g.document.as_json();
    for (mi, m) in root.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            for acc in p.attributes.values() {
                if acc.value() >= root.accessors.len() {
                    return Err(err(format!(
                        "mesh {mi} primitive {pi}: an attribute refers to accessor {}, but there are {}",
                        acc.value(),
                        root.accessors.len()
                    )));
                }
            }
        }
    }
    let blob = g.blob;
    let doc = gltf::Document::from_json(g.document.into_json())
        .map_err(|e| err(format!("invalid glTF: {e}")))?;
    let buffers = load_buffers(&doc, blob.as_deref(), path, base)?;
    Ok((doc, buffers))
}

/// One mesh from the glTF meshes `select` picks (by index), concatenated.
fn build(
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    path: &Path,
    select: impl Fn(usize) -> bool,
) -> Result<Mesh> {
    let err = |m: String| parse_error(path, None, m);
    let transforms = mesh_transforms(doc);
    let mut mesh = Mesh::default();
    let mut normals: Vec<[f32; 3]> = Vec::new();
    let mut uvs: Vec<[f32; 2]> = Vec::new();
    let (mut all_n, mut all_uv) = (true, true);
    let mut face_groups = Vec::new();
    // Vertex ranges already read, by (attribute accessors, transform): primitives that
    // share both share the vertices.
    type Key = (usize, Option<usize>, Option<usize>, [u64; 16]);
    let mut shared: HashMap<Key, u32> = HashMap::new();
    for m in doc.meshes().filter(|m| select(m.index())) {
        let xf = transforms[m.index()];
        let flip = det3(&xf) < 0.0;
        let nxf = normal_matrix(&xf);
        for prim in m.primitives() {
            let what = format!("mesh {} primitive {}", m.index(), prim.index());
            let mode = prim.mode();
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                log::warn!("{}: {what}: skipping {mode:?} primitive", path.display());
                continue;
            }
            let Some(pa) = prim.get(&Semantic::Positions) else {
                return Err(err(format!("{what} has no POSITION attribute")));
            };
            let na = prim.get(&Semantic::Normals);
            let ta = prim.get(&Semantic::TexCoords(0));
            let key = (
                pa.index(),
                na.as_ref().map(|a| a.index()),
                ta.as_ref().map(|a| a.index()),
                std::array::from_fn(|i| xf[i / 4][i % 4].to_bits()),
            );
            let count = pa.count();
            let base = match shared.get(&key) {
                Some(&b) => b,
                None => {
                    let b = mesh.positions.len();
                    if b + count > u32::MAX as usize {
                        return Err(err(format!("{what}: too many vertices")));
                    }
                    let p = read_vec3(&pa, buffers, &format!("{what} POSITION"), path)?;
                    mesh.positions
                        .extend(p.iter().map(|v| transform_point(&xf, *v)));
                    match &na {
                        Some(a) => {
                            let n = read_vec3(a, buffers, &format!("{what} NORMAL"), path)?;
                            if n.len() != count {
                                return Err(err(format!(
                                    "{what}: NORMAL count differs from POSITION"
                                )));
                            }
                            normals.extend(n.iter().map(|v| transform_normal(&nxf, *v)));
                        }
                        None => {
                            all_n = false;
                            normals.resize(b + count, [0.0; 3]);
                        }
                    }
                    match &ta {
                        Some(a) => {
                            let t = read_uv(a, buffers, &format!("{what} TEXCOORD_0"), path)?;
                            if t.len() != count {
                                return Err(err(format!(
                                    "{what}: TEXCOORD_0 count differs from POSITION"
                                )));
                            }
                            uvs.extend(t);
                        }
                        None => {
                            all_uv = false;
                            uvs.resize(b + count, [0.0; 2]);
                        }
                    }
                    shared.insert(key, b as u32);
                    b as u32
                }
            };
            let idx: Vec<u32> = match prim.indices() {
                Some(a) => read_indices(&a, buffers, &format!("{what} indices"), path)?,
                None => (0..count as u32).collect(),
            };
            if let Some(&bad) = idx.iter().find(|&&i| i as usize >= count) {
                return Err(err(format!(
                    "{what}: index {bad} out of range ({count} vertices)"
                )));
            }
            let group = mesh.groups.len() as u32;
            mesh.groups.push(Group {
                name: m.name().unwrap_or_default().to_string(),
                material: prim.material().index().map(|i| {
                    prim.material()
                        .name()
                        .map_or(format!("material{i}"), str::to_string)
                }),
            });
            let before = mesh.faces.len();
            let mut push = |a: u32, b: u32, c: u32| {
                let f = [base + a, base + b, base + c];
                mesh.faces.push(if flip { [f[0], f[2], f[1]] } else { f });
            };
            match mode {
                Mode::Triangles => {
                    if idx.len() % 3 != 0 {
                        return Err(err(format!(
                            "{what}: {} indices is not a multiple of 3",
                            idx.len()
                        )));
                    }
                    for t in idx.chunks_exact(3) {
                        push(t[0], t[1], t[2]);
                    }
                }
                Mode::TriangleStrip => {
                    for i in 0..idx.len().saturating_sub(2) {
                        if i % 2 == 0 {
                            push(idx[i], idx[i + 1], idx[i + 2]);
                        } else {
                            push(idx[i + 1], idx[i], idx[i + 2]);
                        }
                    }
                }
                _ => {
                    for i in 1..idx.len().saturating_sub(1) {
                        push(idx[0], idx[i], idx[i + 1]);
                    }
                }
            }
            face_groups.resize(before + (mesh.faces.len() - before), group);
        }
    }
    let n = mesh.positions.len();
    if n > 0 && all_n {
        mesh.normals = Some(normals);
    }
    if n > 0 && all_uv {
        mesh.uvs = Some(uvs);
    }
    let trivial = mesh.groups.len() == 1 && mesh.groups[0] == Group::default();
    if !trivial && !mesh.groups.is_empty() {
        mesh.face_groups = Some(face_groups);
    } else {
        mesh.groups.clear();
    }
    mesh.file_vertex_count = n;
    mesh.weld_by_position();
    Ok(mesh)
}

/// The materials of a glTF/GLB (see [`crate::mesh::material`]), named as [`read`]
/// names the face groups' materials (the name, or `material{i}` without one). Core
/// metallic-roughness properties, textures with their samplers and images are kept;
/// a texture read with another set than TEXCOORD_0 (the one the reader keeps), an
/// image that cannot be read or is neither PNG nor JPEG, and material extensions are
/// left out with a warning.
pub(crate) fn read_materials(bytes: &[u8], path: &Path, base: Option<&Path>) -> Result<Materials> {
    let (doc, buffers) = parse(bytes, path, base)?;
    let root = serde_json::to_value(doc.as_json())
        .map_err(|e| parse_error(path, None, format!("glTF JSON: {e}")))?;
    let list = |k: &str| root[k].as_array().cloned().unwrap_or_default();
    let (textures, images_json, samplers, views) = (
        list("textures"),
        list("images"),
        list("samplers"),
        list("bufferViews"),
    );
    let mut images = ImageSet::default();
    let mut out = Vec::new();
    for (i, m) in list("materials").iter().enumerate() {
        let name = m["name"]
            .as_str()
            .map_or(format!("material{i}"), str::to_string);
        let warn = |what: String| log::warn!("{}: material {name}: {what}", path.display());
        if m.get("extensions")
            .is_some_and(|e| e.as_object().is_some_and(|o| !o.is_empty()))
        {
            warn("material extensions are not carried over".into());
        }
        let mut texture =
            |info: &serde_json::Value, slot: &str, scale_key: &str| -> Result<Option<Texture>> {
                if info.is_null() {
                    return Ok(None);
                }
                if info["texCoord"].as_u64().unwrap_or(0) != 0 {
                    warn(format!(
                        "{slot} reads TEXCOORD_{}; left out",
                        info["texCoord"]
                    ));
                    return Ok(None);
                }
                let t = info["index"]
                    .as_u64()
                    .and_then(|t| textures.get(t as usize));
                let Some(t) = t else {
                    return Err(parse_error(
                        path,
                        None,
                        format!("material {i}: {slot} has no valid texture index"),
                    ));
                };
                let Some(src) = t["source"].as_u64() else {
                    warn(format!(
                        "{slot}: texture without a core image source; left out"
                    ));
                    return Ok(None);
                };
                let Some(img) = images_json.get(src as usize) else {
                    return Err(parse_error(
                        path,
                        None,
                        format!("texture refers to image {src}, which does not exist"),
                    ));
                };
                let what = format!("image {src}");
                let file_name = img["name"].as_str().map(str::to_string).or_else(|| {
                    img["uri"]
                        .as_str()
                        .filter(|u| !u.starts_with("data:"))
                        .map(|u| {
                            let d = percent_decode(u);
                            d.rsplit('/').next().unwrap_or("image").to_string()
                        })
                });
                let got = images.get_or_add(&what, || {
                    let bytes = match (img["bufferView"].as_u64(), img["uri"].as_str()) {
                        (Some(v), _) => {
                            let view = views.get(v as usize).ok_or_else(|| {
                                parse_error(path, None, format!("{what}: no buffer view {v}"))
                            })?;
                            let b = view["buffer"].as_u64().unwrap_or(u64::MAX) as usize;
                            let off = view["byteOffset"].as_u64().unwrap_or(0) as usize;
                            let len = view["byteLength"].as_u64().unwrap_or(0) as usize;
                            buffers
                                .get(b)
                                .and_then(|data| data.get(off..off.checked_add(len)?))
                                .ok_or_else(|| {
                                    parse_error(
                                        path,
                                        None,
                                        format!("{what}: its buffer view runs past its buffer"),
                                    )
                                })?
                                .to_vec()
                        }
                        (None, Some(uri)) => uri_bytes(uri, &what, path, base)?,
                        (None, None) => {
                            return Err(parse_error(
                                path,
                                None,
                                format!("{what} has neither a buffer view nor a URI"),
                            ))
                        }
                    };
                    Ok((file_name.unwrap_or_else(|| format!("image{src}")), bytes))
                });
                // An image that cannot be read leaves the texture out, as for an MTL;
                // the mesh itself is fine.
                let got = match got {
                    Ok(g) => g,
                    Err(e) => {
                        warn(format!("{slot}: {e}; left out"));
                        return Ok(None);
                    }
                };
                let Some(image) = got else {
                    warn(format!("{slot}: {what} is neither PNG nor JPEG; left out"));
                    return Ok(None);
                };
                let smp = t["sampler"].as_u64().and_then(|k| samplers.get(k as usize));
                let field = |k: &str| smp.and_then(|s| s[k].as_u64()).map(|x| x as u32);
                Ok(Some(Texture {
                    image,
                    sampler: Sampler {
                        mag_filter: field("magFilter"),
                        min_filter: field("minFilter"),
                        wrap_s: field("wrapS"),
                        wrap_t: field("wrapT"),
                    },
                    scale: if scale_key.is_empty() {
                        1.0
                    } else {
                        info[scale_key].as_f64().unwrap_or(1.0) as f32
                    },
                }))
            };
        let pbr = &m["pbrMetallicRoughness"];
        let factors = |v: &serde_json::Value, default: &[f32]| -> Vec<f32> {
            match v.as_array() {
                Some(a) if a.len() == default.len() => a
                    .iter()
                    .zip(default)
                    .map(|(x, d)| (x.as_f64().map_or(*d, |x| x as f32)).clamp(0.0, 1.0))
                    .collect(),
                _ => default.to_vec(),
            }
        };
        let unit = |v: &serde_json::Value| v.as_f64().map(|x| (x as f32).clamp(0.0, 1.0));
        let mut mat = Material::new(name.clone());
        let c = factors(&pbr["baseColorFactor"], &[1.0; 4]);
        mat.base_color = [c[0], c[1], c[2], c[3]];
        mat.base_color_texture = texture(&pbr["baseColorTexture"], "baseColorTexture", "")?;
        mat.metallic = unit(&pbr["metallicFactor"]).unwrap_or(1.0);
        mat.roughness = unit(&pbr["roughnessFactor"]).unwrap_or(1.0);
        mat.metallic_roughness_texture = texture(
            &pbr["metallicRoughnessTexture"],
            "metallicRoughnessTexture",
            "",
        )?;
        mat.normal_texture = texture(&m["normalTexture"], "normalTexture", "scale")?;
        mat.occlusion_texture = texture(&m["occlusionTexture"], "occlusionTexture", "strength")?;
        let e = factors(&m["emissiveFactor"], &[0.0; 3]);
        mat.emissive = [e[0], e[1], e[2]];
        mat.emissive_texture = texture(&m["emissiveTexture"], "emissiveTexture", "")?;
        mat.alpha_mode = match m["alphaMode"].as_str() {
            Some("MASK") => AlphaMode::Mask {
                cutoff: m["alphaCutoff"].as_f64().unwrap_or(0.5) as f32,
            },
            Some("BLEND") => AlphaMode::Blend,
            _ => AlphaMode::Opaque,
        };
        mat.double_sided = m["doubleSided"].as_bool().unwrap_or(false);
        out.push(mat);
    }
    Ok(Materials {
        materials: out,
        images: images.images,
    })
}

fn load_buffers(
    doc: &gltf::Document,
    blob: Option<&[u8]>,
    path: &Path,
    base: Option<&Path>,
) -> Result<Vec<Vec<u8>>> {
    let err = |m: String| parse_error(path, None, m);
    let mut out = Vec::new();
    for b in doc.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => blob
                .ok_or_else(|| {
                    err(format!(
                        "buffer {} refers to a missing GLB binary chunk",
                        b.index()
                    ))
                })?
                .to_vec(),
            gltf::buffer::Source::Uri(uri) => {
                uri_bytes(uri, &format!("buffer {}", b.index()), path, base)?
            }
        };
        if data.len() < b.length() {
            return Err(err(format!(
                "buffer {} declares {} bytes but holds {}",
                b.index(),
                b.length(),
                data.len()
            )));
        }
        out.push(data);
    }
    Ok(out)
}

/// The bytes a buffer or image URI names: a base64 `data:` URI, or a file relative to
/// the glTF's folder `base` (no absolute paths, no `..`). `what` names it in errors.
fn uri_bytes(uri: &str, what: &str, path: &Path, base: Option<&Path>) -> Result<Vec<u8>> {
    let err = |m: String| parse_error(path, None, m);
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest
            .split_once(";base64,")
            .ok_or_else(|| err(format!("{what}: only base64 data URIs are supported")))?;
        return base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| err(format!("{what}: bad base64 data: {e}")));
    }
    let rel = percent_decode(uri);
    let rel = Path::new(&rel);
    if uri.contains(':')
        || !rel
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return Err(err(format!(
            "{what}: URI `{uri}` is not a relative path inside the glTF's folder"
        )));
    }
    let dir = base.ok_or_else(|| {
        err(format!(
            "{what}: external file `{uri}` cannot be resolved for a glTF read from memory"
        ))
    })?;
    let full = dir.join(rel);
    std::fs::read(&full).map_err(|source| Error::Io { path: full, source })
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = std::str::from_utf8(&b[i + 1..i + 3]).unwrap_or("");
            if let Ok(v) = u8::from_str_radix(hex, 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The bytes of each element of an accessor, bounds-checked.
fn elements<'b>(
    acc: &gltf::Accessor,
    buffers: &'b [Vec<u8>],
    what: &str,
    path: &Path,
) -> Result<(Vec<&'b [u8]>, DataType, Dimensions)> {
    let err = |m: String| parse_error(path, None, format!("{what}: {m}"));
    if acc.sparse().is_some() {
        return Err(err("sparse accessors are not supported".into()));
    }
    let view = acc
        .view()
        .ok_or_else(|| err("accessor has no buffer view".into()))?;
    let data = &buffers[view.buffer().index()];
    let view_end = view
        .offset()
        .checked_add(view.length())
        .filter(|&e| e <= data.len())
        .ok_or_else(|| err(format!("buffer view {} runs past its buffer", view.index())))?;
    let view_bytes = &data[view.offset()..view_end];
    let size = acc.size();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(err(format!(
            "byte stride {stride} is smaller than the element size {size}"
        )));
    }
    let count = acc.count();
    if count == 0 {
        return Ok((Vec::new(), acc.data_type(), acc.dimensions()));
    }
    let last = (count - 1)
        .checked_mul(stride)
        .and_then(|x| x.checked_add(acc.offset()))
        .and_then(|x| x.checked_add(size))
        .filter(|&e| e <= view_bytes.len())
        .ok_or_else(|| {
            err(format!(
                "accessor {} ({count} elements) runs past buffer view {}",
                acc.index(),
                view.index()
            ))
        })?;
    debug_assert!(last <= view_bytes.len());
    let els = (0..count)
        .map(|i| {
            let o = acc.offset() + i * stride;
            &view_bytes[o..o + size]
        })
        .collect();
    Ok((els, acc.data_type(), acc.dimensions()))
}

fn f32_at(b: &[u8], i: usize) -> f32 {
    f32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]])
}

fn read_vec3(
    acc: &gltf::Accessor,
    buffers: &[Vec<u8>],
    what: &str,
    path: &Path,
) -> Result<Vec<[f32; 3]>> {
    let (els, dt, dim) = elements(acc, buffers, what, path)?;
    if dt != DataType::F32 || dim != Dimensions::Vec3 {
        return Err(parse_error(
            path,
            None,
            format!("{what}: expected float VEC3, found {dt:?} {dim:?}"),
        ));
    }
    Ok(els
        .iter()
        .map(|b| [f32_at(b, 0), f32_at(b, 1), f32_at(b, 2)])
        .collect())
}

fn read_uv(
    acc: &gltf::Accessor,
    buffers: &[Vec<u8>],
    what: &str,
    path: &Path,
) -> Result<Vec<[f32; 2]>> {
    let (els, dt, dim) = elements(acc, buffers, what, path)?;
    if dim != Dimensions::Vec2 {
        return Err(parse_error(
            path,
            None,
            format!("{what}: expected VEC2, found {dim:?}"),
        ));
    }
    Ok(match dt {
        DataType::F32 => els.iter().map(|b| [f32_at(b, 0), f32_at(b, 1)]).collect(),
        DataType::U8 if acc.normalized() => els
            .iter()
            .map(|b| [b[0] as f32 / 255.0, b[1] as f32 / 255.0])
            .collect(),
        DataType::U16 if acc.normalized() => els
            .iter()
            .map(|b| {
                [
                    u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
                    u16::from_le_bytes([b[2], b[3]]) as f32 / 65535.0,
                ]
            })
            .collect(),
        _ => {
            return Err(parse_error(
                path,
                None,
                format!(
                "{what}: expected float or normalised unsigned texture coordinates, found {dt:?}"
            ),
            ))
        }
    })
}

fn read_indices(
    acc: &gltf::Accessor,
    buffers: &[Vec<u8>],
    what: &str,
    path: &Path,
) -> Result<Vec<u32>> {
    let (els, dt, dim) = elements(acc, buffers, what, path)?;
    if dim != Dimensions::Scalar {
        return Err(parse_error(
            path,
            None,
            format!("{what}: expected SCALAR, found {dim:?}"),
        ));
    }
    Ok(match dt {
        DataType::U8 => els.iter().map(|b| b[0] as u32).collect(),
        DataType::U16 => els
            .iter()
            .map(|b| u16::from_le_bytes([b[0], b[1]]) as u32)
            .collect(),
        DataType::U32 => els
            .iter()
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect(),
        _ => {
            return Err(parse_error(
                path,
                None,
                format!("{what}: expected unsigned integer indices, found {dt:?}"),
            ))
        }
    })
}

/// The world matrix applied to each mesh (see the module docs).
fn mesh_transforms(doc: &gltf::Document) -> Vec<M4> {
    let mut out: Vec<Option<M4>> = vec![None; doc.meshes().len()];
    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    if let Some(scene) = scene {
        // Depth-first with an explicit stack; `seen` guards against cyclic hierarchies,
        // which validation does not rule out.
        let mut seen = vec![false; doc.nodes().len()];
        let mut stack: Vec<(gltf::Node, M4)> = scene.nodes().map(|n| (n, IDENTITY)).collect();
        stack.reverse();
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut seen[node.index()], true) {
                continue;
            }
            let local = node.transform().matrix().map(|c| c.map(f64::from));
            let world = mul(&parent, &local);
            if let Some(m) = node.mesh() {
                if out[m.index()].is_none() {
                    out[m.index()] = Some(world);
                } else {
                    log::warn!(
                        "mesh {} is instanced more than once; using its first instance",
                        m.index()
                    );
                }
            }
            let children: Vec<_> = node.children().collect();
            for c in children.into_iter().rev() {
                stack.push((c, world));
            }
        }
    }
    out.into_iter().map(|m| m.unwrap_or(IDENTITY)).collect()
}

/// Column-major product `a * b`.
fn mul(a: &M4, b: &M4) -> M4 {
    let mut r = [[0.0; 4]; 4];
    for (c, col) in r.iter_mut().enumerate() {
        for (row, x) in col.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[k][row] * b[c][k]).sum();
        }
    }
    r
}

fn transform_point(m: &M4, p: [f32; 3]) -> [f32; 3] {
    if *m == IDENTITY {
        return p;
    }
    let p = p.map(f64::from);
    let mut r = [0f32; 3];
    for (row, x) in r.iter_mut().enumerate() {
        *x = (m[0][row] * p[0] + m[1][row] * p[1] + m[2][row] * p[2] + m[3][row]) as f32;
    }
    r
}

fn det3(m: &M4) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2])
        - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2])
}

/// Inverse-transpose of the upper 3×3 (as rows), or `None` for the identity.
fn normal_matrix(m: &M4) -> Option<[[f64; 3]; 3]> {
    if *m == IDENTITY {
        return None;
    }
    // Cofactor matrix = det * inverse-transpose; the scale does not matter as normals
    // are renormalised. a[r][c] = m[c][r].
    let a = |r: usize, c: usize| m[c][r];
    let mut cof = [[0.0; 3]; 3];
    for (r, row) in cof.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
            *x = a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1);
        }
    }
    Some(cof)
}

fn transform_normal(m: &Option<[[f64; 3]; 3]>, n: [f32; 3]) -> [f32; 3] {
    let Some(m) = m else { return n };
    let v = n.map(f64::from);
    let r: [f64; 3] =
        std::array::from_fn(|row| m[row][0] * v[0] + m[row][1] * v[1] + m[row][2] * v[2]);
    let l = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    if l > 0.0 {
        r.map(|x| (x / l) as f32)
    } else {
        [0.0; 3]
    }
}

/// Writes glTF (`glb = false`, buffer as a data URI) or GLB.
pub(crate) fn write(mesh: &Mesh, glb: bool) -> Result<Vec<u8>> {
    use serde_json::json;
    let n = mesh.positions.len();
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut add_view = |bin: &mut Vec<u8>, data: &[u8], target: u32| -> usize {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        views.push(json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": data.len(), "target": target}));
        bin.extend_from_slice(data);
        views.len() - 1
    };
    let floats =
        |it: &mut dyn Iterator<Item = f32>| -> Vec<u8> { it.flat_map(f32::to_le_bytes).collect() };

    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for k in 0..3 {
            if p[k].is_finite() {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
    }
    if lo[0] > hi[0] {
        (lo, hi) = ([0.0; 3], [0.0; 3]);
    }
    let mut attributes = serde_json::Map::new();
    if n > 0 {
        let v = add_view(
            &mut bin,
            &floats(&mut mesh.positions.iter().flatten().copied()),
            34962,
        );
        accessors.push(json!({"bufferView": v, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi}));
        attributes.insert("POSITION".into(), json!(accessors.len() - 1));
        if let Some(ns) = &mesh.normals {
            let v = add_view(&mut bin, &floats(&mut ns.iter().flatten().copied()), 34962);
            accessors
                .push(json!({"bufferView": v, "componentType": 5126, "count": n, "type": "VEC3"}));
            attributes.insert("NORMAL".into(), json!(accessors.len() - 1));
        }
        if let Some(ts) = &mesh.uvs {
            let v = add_view(&mut bin, &floats(&mut ts.iter().flatten().copied()), 34962);
            accessors
                .push(json!({"bufferView": v, "componentType": 5126, "count": n, "type": "VEC2"}));
            attributes.insert("TEXCOORD_0".into(), json!(accessors.len() - 1));
        }
    }
    // One mesh per face group, in group order; faces keep their order within a group.
    let groups: Vec<Group> = match &mesh.face_groups {
        Some(_) => mesh.groups.clone(),
        None => vec![Group::default()],
    };
    let mut per_group: Vec<Vec<u32>> = vec![Vec::new(); groups.len()];
    for (fi, f) in mesh.faces.iter().enumerate() {
        let g = mesh.face_groups.as_ref().map_or(0, |g| g[fi] as usize);
        per_group[g].extend_from_slice(f);
    }
    let mut materials: Vec<serde_json::Value> = Vec::new();
    let mut material_ids: HashMap<String, usize> = HashMap::new();
    let mut meshes = Vec::new();
    for (g, idx) in groups.iter().zip(&per_group) {
        if idx.is_empty() || n == 0 {
            continue;
        }
        let bytes: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
        let v = add_view(&mut bin, &bytes, 34963);
        accessors.push(
            json!({"bufferView": v, "componentType": 5125, "count": idx.len(), "type": "SCALAR"}),
        );
        let mut prim = json!({"attributes": attributes, "indices": accessors.len() - 1, "mode": 4});
        if let Some(m) = &g.material {
            let id = *material_ids.entry(m.clone()).or_insert_with(|| {
                materials.push(json!({"name": m}));
                materials.len() - 1
            });
            prim["material"] = json!(id);
        }
        let mut me = json!({"primitives": [prim]});
        if !g.name.is_empty() {
            me["name"] = json!(g.name);
        }
        meshes.push(me);
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let nodes: Vec<_> = (0..meshes.len()).map(|i| json!({"mesh": i})).collect();
    let mut root = json!({
        "asset": {"version": "2.0", "generator": "densify"},
        "scene": 0,
        "scenes": [{"nodes": (0..meshes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
    });
    if !meshes.is_empty() {
        root["meshes"] = json!(meshes);
        root["accessors"] = json!(accessors);
        root["bufferViews"] = json!(views);
        let mut buffer = json!({"byteLength": bin.len()});
        if !glb {
            buffer["uri"] = json!(format!(
                "data:application/octet-stream;base64,{}",
                base64::engine::general_purpose::STANDARD.encode(&bin)
            ));
        }
        root["buffers"] = json!([buffer]);
    }
    if !materials.is_empty() {
        root["materials"] = json!(materials);
    }
    let mut text =
        serde_json::to_vec(&root).map_err(|e| Error::input(format!("glTF JSON: {e}")))?;
    if !glb {
        text.push(b'\n');
        return Ok(text);
    }
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let has_bin = !meshes.is_empty();
    let total = 12 + 8 + text.len() + if has_bin { 8 + bin.len() } else { 0 };
    let total =
        u32::try_from(total).map_err(|_| Error::input("mesh too large for GLB (4 GiB limit)"))?;
    let mut out = Vec::with_capacity(total as usize);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total.to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    if has_bin {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri_mesh() -> Mesh {
        Mesh::from_triangles(
            vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    #[test]
    fn glb_and_gltf_round_trip() {
        let m = tri_mesh();
        for glb in [false, true] {
            let b = write(&m, glb).unwrap();
            let back = read(&b, Path::new("t"), None).unwrap();
            assert_eq!(back, m, "glb={glb}");
        }
    }

    #[test]
    fn node_transform_is_applied_and_mirroring_flips_winding() {
        let m = tri_mesh();
        let b = write(&m, false).unwrap();
        let mut j: serde_json::Value = serde_json::from_slice(&b).unwrap();
        j["nodes"][0]["translation"] = serde_json::json!([10.0, 0.0, 0.0]);
        j["nodes"][0]["scale"] = serde_json::json!([-1.0, 1.0, 1.0]);
        let back = read(&serde_json::to_vec(&j).unwrap(), Path::new("t"), None).unwrap();
        assert_eq!(back.positions[1], [9.0, 0.0, 0.0]);
        assert_eq!(back.faces[0], [0, 1, 2]);
    }

    #[test]
    fn meshes_sharing_accessors_under_different_transforms_get_their_own_vertices() {
        let mut m = tri_mesh();
        m.face_groups = Some(vec![0, 0, 1, 1]);
        m.groups = vec![
            Group {
                name: "a".into(),
                material: None,
            },
            Group {
                name: "b".into(),
                material: None,
            },
        ];
        let b = write(&m, false).unwrap();
        let back = read(&b, Path::new("t"), None).unwrap();
        assert_eq!(
            back.vertex_count(),
            4,
            "shared accessors, same transform: shared"
        );
        let mut j: serde_json::Value = serde_json::from_slice(&b).unwrap();
        j["nodes"][1]["translation"] = serde_json::json!([0.0, 0.0, 5.0]);
        let back = read(&serde_json::to_vec(&j).unwrap(), Path::new("t"), None).unwrap();
        assert_eq!(back.vertex_count(), 8);
        assert_eq!(back.faces[2], [4 + 1, 4 + 2, 4 + 3]);
        assert_eq!(back.positions[7], [0.0, 0.0, 6.0]);
    }

    #[test]
    fn cyclic_nodes_do_not_hang() {
        let b = write(&tri_mesh(), false).unwrap();
        let mut j: serde_json::Value = serde_json::from_slice(&b).unwrap();
        j["nodes"][0]["children"] = serde_json::json!([0]);
        // Either rejected by validation or read once; never a hang or overflow.
        let _ = read(&serde_json::to_vec(&j).unwrap(), Path::new("t"), None);
    }

    #[test]
    fn accessor_past_its_view_is_an_error() {
        let b = write(&tri_mesh(), false).unwrap();
        let mut j: serde_json::Value = serde_json::from_slice(&b).unwrap();
        j["accessors"][0]["count"] = serde_json::json!(1000);
        let e = read(&serde_json::to_vec(&j).unwrap(), Path::new("t"), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("runs past"), "{e}");
    }
}
