//! Writing an LOD set: one glTF 2.0 file holding every level, linked by the
//! `MSFT_lod` extension, or one OBJ per level; always atomically.
//!
//! glTF layout (Khronos glTF 2.0 specification; `MSFT_lod` and `MSFT_screencoverage`
//! from the KhronosGroup/glTF vendor extension registry):
//! - one mesh per level; one primitive per face group (material) of the level, all
//!   primitives of a level sharing its POSITION / NORMAL / TEXCOORD_0 accessors;
//! - node 0 is the only node of the scene, shows LOD0's mesh, and lists the nodes of
//!   the coarser levels in `extensions.MSFT_lod.ids`; those nodes are not in the scene,
//!   so a viewer without the extension shows LOD0 only;
//! - `extras.MSFT_screencoverage` on node 0 holds one switch point per level: the
//!   screen-height fraction below which the viewer moves to the next coarser level
//!   (the last value is the cull threshold; we write 0, never cull);
//! - `MSFT_lod` is listed in `extensionsUsed` but not `extensionsRequired`;
//! - one binary buffer: the GLB's BIN chunk, or `NAME.bin` beside a `.gltf`;
//! - materials, when the caller has them (an OBJ's MTL, a glTF input's own), as
//!   `pbrMetallicRoughness` with base colour, metallic-roughness, normal, occlusion and
//!   emissive textures, alpha mode and double-sidedness (see [`crate::mesh::material`]);
//!   their images are embedded in the GLB's BIN chunk or written beside a `.gltf`.
//!   All levels share them.
//!
//! Every file is written to a temporary name in the target directory and renamed into
//! place, so a failure never leaves a partial output under the final name.

use crate::mesh::io::write_atomic;
use crate::mesh::material::{AlphaMode, Material, Materials, Sampler, Texture};
use crate::{Error, Mesh, Result};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;

/// Output container for the glTF writer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GltfContainer {
    /// Binary glTF (`.glb`), one self-contained file.
    Glb,
    /// JSON glTF (`.gltf`) plus a `.bin` buffer file.
    Gltf,
}

/// Builds the glTF document and binary buffer for `levels` (finest first) with one
/// screen-coverage switch point per level. `bin_uri` is the buffer's file name for
/// `.gltf` output, `None` for GLB. Materials are written by name only; see
/// [`gltf_document_with`].
pub fn gltf_document(
    name: &str,
    levels: &[Mesh],
    coverage: &[f64],
    bin_uri: Option<&str>,
) -> Result<(Value, Vec<u8>)> {
    gltf_document_with(name, levels, coverage, bin_uri, &Materials::default()).map(|d| (d.0, d.1))
}

/// [`gltf_document`] with the materials the face groups name: each group's material
/// (its material name, or its group name) is looked up in `materials` and written as
/// a `pbrMetallicRoughness` material with its textures, samplers and images (in the
/// GLB's binary chunk, or, for `.gltf` output, referenced by file name); a name not in
/// `materials` gets a material with its name only. Textures are left out when a level
/// has no UVs. Also returns the indices (into `materials.images`) of the images a
/// `.gltf` refers to, to be written beside it.
pub fn gltf_document_with(
    name: &str,
    levels: &[Mesh],
    coverage: &[f64],
    bin_uri: Option<&str>,
    materials: &Materials,
) -> Result<(Value, Vec<u8>, Vec<usize>)> {
    if levels.is_empty() {
        return Err(Error::input("no levels to write"));
    }
    if coverage.len() != levels.len() {
        return Err(Error::input(
            "one screen-coverage value per level is needed",
        ));
    }
    let mut bin: Vec<u8> = Vec::new();
    let mut views: Vec<Value> = Vec::new();
    let mut accessors: Vec<Value> = Vec::new();
    let mut meshes: Vec<Value> = Vec::new();
    // Material names in order of first use; their JSON is written after the geometry.
    let mut material_keys: Vec<String> = Vec::new();

    let push_view =
        |views: &mut Vec<Value>, bin: &mut Vec<u8>, data: &[u8], target: Option<u32>| {
            while bin.len() % 4 != 0 {
                bin.push(0);
            }
            let mut v = json!({
                "buffer": 0,
                "byteOffset": bin.len(),
                "byteLength": data.len(),
            });
            if let Some(t) = target {
                v["target"] = json!(t);
            }
            views.push(v);
            bin.extend_from_slice(data);
            views.len() - 1
        };

    // Normal maps need tangents (MikkTSpace, see `tangents`), written as TANGENT.
    let with_textures = levels.iter().all(|m| m.uvs.is_some());
    let normal_mapped = |m: &Mesh| {
        m.groups.iter().any(|g| {
            let key = g.material.as_deref().unwrap_or(&g.name);
            materials
                .get(key)
                .is_some_and(|mat| mat.normal_texture.is_some())
        })
    };
    for (li, m) in levels.iter().enumerate() {
        check_level(m, li)?;
        let prepared;
        let mut tangents = None;
        let m = if with_textures && normal_mapped(m) {
            let (split, t) = super::tangents::with_tangents(m);
            prepared = split;
            tangents = Some(t);
            &prepared
        } else {
            m
        };
        let n = m.vertex_count();
        let (lo, hi) = m.bbox().unwrap_or(([0.0; 3], [0.0; 3]));
        let v = push_view(
            &mut views,
            &mut bin,
            &f32_bytes(m.positions.iter().flatten()),
            Some(ARRAY_BUFFER),
        );
        accessors.push(json!({
            "bufferView": v, "componentType": FLOAT, "count": n, "type": "VEC3",
            "min": lo, "max": hi,
        }));
        let mut attributes = json!({ "POSITION": accessors.len() - 1 });
        if let Some(nr) = &m.normals {
            let v = push_view(
                &mut views,
                &mut bin,
                &f32_bytes(nr.iter().flatten()),
                Some(ARRAY_BUFFER),
            );
            accessors
                .push(json!({"bufferView": v, "componentType": FLOAT, "count": n, "type": "VEC3"}));
            attributes["NORMAL"] = json!(accessors.len() - 1);
        }
        if let Some(uv) = &m.uvs {
            // glTF's texture origin is the top-left corner: v is flipped.
            let flipped: Vec<f32> = uv.iter().flat_map(|t| [t[0], 1.0 - t[1]]).collect();
            let v = push_view(
                &mut views,
                &mut bin,
                &f32_bytes(flipped.iter()),
                Some(ARRAY_BUFFER),
            );
            accessors
                .push(json!({"bufferView": v, "componentType": FLOAT, "count": n, "type": "VEC2"}));
            attributes["TEXCOORD_0"] = json!(accessors.len() - 1);
        }
        if let Some(t) = &tangents {
            let v = push_view(
                &mut views,
                &mut bin,
                &f32_bytes(t.iter().flatten()),
                Some(ARRAY_BUFFER),
            );
            accessors
                .push(json!({"bufferView": v, "componentType": FLOAT, "count": n, "type": "VEC4"}));
            attributes["TANGENT"] = json!(accessors.len() - 1);
        }
        // Faces per group, in group order; ungrouped faces form one primitive.
        let mut buckets: Vec<(Option<u32>, Vec<u32>)> = Vec::new();
        for (fi, f) in m.faces.iter().enumerate() {
            let g = m.face_groups.as_ref().map(|g| g[fi]);
            let b = match buckets.iter().position(|(k, _)| *k == g) {
                Some(b) => b,
                None => {
                    buckets.push((g, Vec::new()));
                    buckets.len() - 1
                }
            };
            buckets[b].1.extend_from_slice(f);
        }
        let mut primitives = Vec::new();
        for (g, idx) in buckets {
            let v = push_view(
                &mut views,
                &mut bin,
                &u32_bytes(&idx),
                Some(ELEMENT_ARRAY_BUFFER),
            );
            accessors.push(json!({
                "bufferView": v, "componentType": UNSIGNED_INT, "count": idx.len(), "type": "SCALAR",
            }));
            let mut prim = json!({ "attributes": attributes.clone(), "indices": accessors.len() - 1, "mode": 4 });
            if let Some(group) = g.and_then(|g| m.groups.get(g as usize)) {
                let key = group.material.clone().unwrap_or_else(|| group.name.clone());
                let id = match material_keys.iter().position(|k| *k == key) {
                    Some(id) => id,
                    None => {
                        material_keys.push(key);
                        material_keys.len() - 1
                    }
                };
                prim["material"] = json!(id);
            }
            primitives.push(prim);
        }
        meshes.push(json!({ "name": format!("{name}_LOD{li}"), "primitives": primitives }));
    }

    let mut table = TextureTable::default();
    let mut material_json = Vec::new();
    for key in &material_keys {
        let Some(mat) = materials.get(key) else {
            material_json.push(json!({ "name": key }));
            continue;
        };
        if !with_textures && mat.textures().next().is_some() {
            log::warn!("material {key}: the levels have no UVs; its textures are left out");
        }
        material_json.push(material_value(mat, with_textures.then_some(&mut table)));
    }
    // Images: in the binary chunk (GLB) or files beside the .gltf.
    let mut images = Vec::new();
    for &i in &table.images {
        let img = &materials.images[i];
        images.push(match bin_uri {
            None => {
                let v = push_view(&mut views, &mut bin, &img.bytes, None);
                json!({ "bufferView": v, "mimeType": img.kind.mime() })
            }
            Some(_) => json!({ "uri": img.name }),
        });
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }

    let mut nodes = vec![json!({ "name": name, "mesh": 0 })];
    if levels.len() > 1 {
        nodes[0]["extensions"] =
            json!({ "MSFT_lod": { "ids": (1..levels.len()).collect::<Vec<_>>() } });
        nodes[0]["extras"] = json!({ "MSFT_screencoverage": coverage });
        for li in 1..levels.len() {
            nodes.push(json!({ "name": format!("{name}_LOD{li}"), "mesh": li }));
        }
    }
    let mut buffer = json!({ "byteLength": bin.len() });
    if let Some(uri) = bin_uri {
        buffer["uri"] = json!(uri);
    }
    let mut doc = json!({
        "asset": { "version": "2.0", "generator": concat!("densify ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": nodes,
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [buffer],
    });
    if !material_json.is_empty() {
        doc["materials"] = json!(material_json);
    }
    if !images.is_empty() {
        doc["images"] = json!(images);
        doc["textures"] = json!(table
            .textures
            .iter()
            .map(|&(image, sampler)| match sampler {
                Some(s) => json!({ "source": image, "sampler": s }),
                None => json!({ "source": image }),
            })
            .collect::<Vec<_>>());
        if !table.samplers.is_empty() {
            doc["samplers"] = json!(table.samplers.iter().map(sampler_value).collect::<Vec<_>>());
        }
    }
    if levels.len() > 1 {
        doc["extensionsUsed"] = json!(["MSFT_lod"]);
    }
    let external = if bin_uri.is_some() {
        table.images.clone()
    } else {
        Vec::new()
    };
    Ok((doc, bin, external))
}

/// The glTF textures, images and samplers that materials use, each once.
#[derive(Default)]
struct TextureTable {
    /// Indices into `Materials::images`, in glTF image order.
    images: Vec<usize>,
    /// Samplers other than the default (repeat, filters left to the viewer).
    samplers: Vec<Sampler>,
    /// (glTF image, glTF sampler) per glTF texture.
    textures: Vec<(usize, Option<usize>)>,
}

impl TextureTable {
    /// The glTF texture index of `t`.
    fn texture(&mut self, t: &Texture) -> usize {
        let image = index_of(&mut self.images, t.image);
        let sampler =
            (t.sampler != Sampler::default()).then(|| index_of(&mut self.samplers, t.sampler));
        index_of(&mut self.textures, (image, sampler))
    }
}

fn index_of<T: PartialEq>(list: &mut Vec<T>, x: T) -> usize {
    match list.iter().position(|y| *y == x) {
        Some(i) => i,
        None => {
            list.push(x);
            list.len() - 1
        }
    }
}

/// A material's glTF JSON; textures only with a table to register them in. Values at
/// glTF's defaults are left out.
fn material_value(m: &Material, mut table: Option<&mut TextureTable>) -> Value {
    let unit = |x: f32| x.clamp(0.0, 1.0);
    let mut tex = |t: &Option<Texture>, scale_key: &str| -> Option<Value> {
        let (t, table) = (t.as_ref()?, table.as_deref_mut()?);
        let mut v = json!({ "index": table.texture(t) });
        if !scale_key.is_empty() && t.scale != 1.0 {
            v[scale_key] = json!(t.scale);
        }
        Some(v)
    };
    let mut pbr = serde_json::Map::new();
    if m.base_color != [1.0; 4] {
        pbr.insert("baseColorFactor".into(), json!(m.base_color.map(unit)));
    }
    if let Some(t) = tex(&m.base_color_texture, "") {
        pbr.insert("baseColorTexture".into(), t);
    }
    if m.metallic != 1.0 {
        pbr.insert("metallicFactor".into(), json!(unit(m.metallic)));
    }
    if m.roughness != 1.0 {
        pbr.insert("roughnessFactor".into(), json!(unit(m.roughness)));
    }
    if let Some(t) = tex(&m.metallic_roughness_texture, "") {
        pbr.insert("metallicRoughnessTexture".into(), t);
    }
    let mut v = json!({ "name": m.name });
    if !pbr.is_empty() {
        v["pbrMetallicRoughness"] = Value::Object(pbr);
    }
    if let Some(t) = tex(&m.normal_texture, "scale") {
        v["normalTexture"] = t;
    }
    if let Some(t) = tex(&m.occlusion_texture, "strength") {
        v["occlusionTexture"] = t;
    }
    if m.emissive != [0.0; 3] {
        v["emissiveFactor"] = json!(m.emissive.map(unit));
    }
    if let Some(t) = tex(&m.emissive_texture, "") {
        v["emissiveTexture"] = t;
    }
    match m.alpha_mode {
        AlphaMode::Opaque => {}
        AlphaMode::Blend => v["alphaMode"] = json!("BLEND"),
        AlphaMode::Mask { cutoff } => {
            v["alphaMode"] = json!("MASK");
            if cutoff != 0.5 {
                v["alphaCutoff"] = json!(cutoff.max(0.0));
            }
        }
    }
    if m.double_sided {
        v["doubleSided"] = json!(true);
    }
    v
}

fn sampler_value(s: &Sampler) -> Value {
    let mut v = json!({});
    for (k, x) in [
        ("magFilter", s.mag_filter),
        ("minFilter", s.min_filter),
        ("wrapS", s.wrap_s),
        ("wrapT", s.wrap_t),
    ] {
        if let Some(x) = x {
            v[k] = json!(x);
        }
    }
    v
}

/// Writes the levels to `path` (`.glb` or `.gltf`; for `.gltf` also `NAME.bin` beside
/// it). Returns the files written.
pub fn write_gltf(
    path: &Path,
    container: GltfContainer,
    name: &str,
    levels: &[Mesh],
    coverage: &[f64],
) -> Result<Vec<PathBuf>> {
    write_gltf_with(
        path,
        container,
        name,
        levels,
        coverage,
        &Materials::default(),
    )
}

/// [`write_gltf`] with materials (see [`gltf_document_with`]); a `.gltf`'s images are
/// written beside it under their names.
pub fn write_gltf_with(
    path: &Path,
    container: GltfContainer,
    name: &str,
    levels: &[Mesh],
    coverage: &[f64],
    materials: &Materials,
) -> Result<Vec<PathBuf>> {
    match container {
        GltfContainer::Glb => {
            let (doc, bin, _) = gltf_document_with(name, levels, coverage, None, materials)?;
            write_atomic(path, &glb_bytes(&doc, &bin))?;
            Ok(vec![path.to_path_buf()])
        }
        GltfContainer::Gltf => {
            let bin_path = path.with_extension("bin");
            let bin_name = bin_path.file_name().unwrap().to_string_lossy().into_owned();
            let (doc, bin, external) =
                gltf_document_with(name, levels, coverage, Some(&bin_name), materials)?;
            let dir = path.parent().unwrap_or(Path::new(""));
            let mut written = Vec::new();
            for i in external {
                let img = &materials.images[i];
                let p = dir.join(&img.name);
                write_atomic(&p, &img.bytes)?;
                written.push(p);
            }
            write_atomic(&bin_path, &bin)?;
            let text = serde_json::to_vec_pretty(&doc).expect("JSON values serialise");
            write_atomic(path, &text)?;
            Ok([vec![path.to_path_buf(), bin_path], written].concat())
        }
    }
}

/// A GLB container: 12-byte header, JSON chunk padded with spaces, BIN chunk padded
/// with zeros, both to 4 bytes.
pub fn glb_bytes(doc: &Value, bin: &[u8]) -> Vec<u8> {
    let mut js = serde_json::to_vec(doc).expect("JSON values serialise");
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    let mut bn = bin.to_vec();
    while bn.len() % 4 != 0 {
        bn.push(0);
    }
    let total = 12 + 8 + js.len() + if bn.is_empty() { 0 } else { 8 + bn.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    if !bn.is_empty() {
        out.extend_from_slice(&(bn.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bn);
    }
    out
}

/// Splits a GLB file into its JSON document and BIN chunk.
pub fn parse_glb(bytes: &[u8]) -> Result<(Value, Vec<u8>)> {
    let bad = |m: &str| Error::input(format!("not a valid GLB: {m}"));
    let u32_at = |o: usize| -> Result<u32> {
        bytes
            .get(o..o + 4)
            .map(|b| u32::from_le_bytes(b.try_into().unwrap()))
            .ok_or_else(|| bad("truncated"))
    };
    if bytes.get(0..4) != Some(b"glTF") || u32_at(4)? != 2 {
        return Err(bad("wrong magic or version"));
    }
    if u32_at(8)? as usize != bytes.len() {
        return Err(bad("header length differs from the file length"));
    }
    let jl = u32_at(12)? as usize;
    if bytes.get(16..20) != Some(b"JSON") || bytes.len() < 20 + jl {
        return Err(bad("missing JSON chunk"));
    }
    let doc: Value =
        serde_json::from_slice(&bytes[20..20 + jl]).map_err(|e| bad(&e.to_string()))?;
    let mut bin = Vec::new();
    let o = 20 + jl;
    if o < bytes.len() {
        let bl = u32_at(o)? as usize;
        if bytes.get(o + 4..o + 8) != Some(b"BIN\0") || bytes.len() < o + 8 + bl {
            return Err(bad("bad BIN chunk"));
        }
        bin = bytes[o + 8..o + 8 + bl].to_vec();
    }
    Ok((doc, bin))
}

/// Structural check of a glTF document against its buffer lengths: every index
/// (scene → node → mesh → accessor → buffer view → buffer, material, `MSFT_lod` node
/// ids) resolves, accessors fit in their views, views fit in their buffers, and the
/// `MSFT_screencoverage` array has one entry per level. Returns the number of levels
/// (1 + the `MSFT_lod` ids of the scene's first node).
pub fn check_gltf(doc: &Value, buffer_lengths: &[usize]) -> Result<usize> {
    let bad = |m: String| Error::input(format!("glTF check: {m}"));
    let arr = |k: &str| {
        doc.get(k)
            .and_then(Value::as_array)
            .map(Vec::as_slice)
            .unwrap_or(&[])
    };
    let idx = |v: &Value, what: &str, len: usize| -> Result<usize> {
        let i = v
            .as_u64()
            .ok_or_else(|| bad(format!("{what} is not an index")))? as usize;
        if i >= len {
            return Err(bad(format!("{what} = {i} out of range ({len})")));
        }
        Ok(i)
    };
    if doc["asset"]["version"] != "2.0" {
        return Err(bad("asset.version is not 2.0".into()));
    }
    let (buffers, views, accessors) = (arr("buffers"), arr("bufferViews"), arr("accessors"));
    let (meshes, nodes, materials, scenes) =
        (arr("meshes"), arr("nodes"), arr("materials"), arr("scenes"));
    if buffers.len() != buffer_lengths.len() {
        return Err(bad(format!(
            "{} buffers declared, {} given",
            buffers.len(),
            buffer_lengths.len()
        )));
    }
    for (i, b) in buffers.iter().enumerate() {
        let bl = b["byteLength"].as_u64().unwrap_or(u64::MAX) as usize;
        if bl > buffer_lengths[i] {
            return Err(bad(format!(
                "buffer {i} declares {bl} bytes, has {}",
                buffer_lengths[i]
            )));
        }
    }
    for (i, v) in views.iter().enumerate() {
        let b = idx(
            &v["buffer"],
            &format!("bufferViews[{i}].buffer"),
            buffers.len(),
        )?;
        let off = v["byteOffset"].as_u64().unwrap_or(0) as usize;
        let len = v["byteLength"]
            .as_u64()
            .ok_or_else(|| bad(format!("bufferViews[{i}] has no byteLength")))?
            as usize;
        if off + len > buffers[b]["byteLength"].as_u64().unwrap_or(0) as usize {
            return Err(bad(format!("bufferViews[{i}] runs past its buffer")));
        }
    }
    for (i, a) in accessors.iter().enumerate() {
        let v = idx(
            &a["bufferView"],
            &format!("accessors[{i}].bufferView"),
            views.len(),
        )?;
        let comp = match a["componentType"].as_u64() {
            Some(5120) | Some(5121) => 1,
            Some(5122) | Some(5123) => 2,
            Some(5125) | Some(5126) => 4,
            _ => return Err(bad(format!("accessors[{i}] has a bad componentType"))),
        };
        let ncomp = match a["type"].as_str() {
            Some("SCALAR") => 1,
            Some("VEC2") => 2,
            Some("VEC3") => 3,
            Some("VEC4") => 4,
            _ => return Err(bad(format!("accessors[{i}] has a bad type"))),
        };
        let count = a["count"].as_u64().unwrap_or(0) as usize;
        let off = a["byteOffset"].as_u64().unwrap_or(0) as usize;
        if off + count * comp * ncomp > views[v]["byteLength"].as_u64().unwrap_or(0) as usize {
            return Err(bad(format!("accessors[{i}] runs past its buffer view")));
        }
    }
    for (mi, m) in meshes.iter().enumerate() {
        let prims = m["primitives"]
            .as_array()
            .ok_or_else(|| bad(format!("meshes[{mi}] has no primitives")))?;
        for (pi, p) in prims.iter().enumerate() {
            let at = p["attributes"]
                .as_object()
                .ok_or_else(|| bad(format!("meshes[{mi}].primitives[{pi}] has no attributes")))?;
            if !at.contains_key("POSITION") {
                return Err(bad(format!(
                    "meshes[{mi}].primitives[{pi}] has no POSITION"
                )));
            }
            let count = |a: usize| accessors[a]["count"].as_u64().unwrap_or(0);
            let pos = idx(&at["POSITION"], "POSITION", accessors.len())?;
            for (k, v) in at {
                let a = idx(
                    v,
                    &format!("meshes[{mi}].primitives[{pi}].attributes.{k}"),
                    accessors.len(),
                )?;
                if count(a) != count(pos) {
                    return Err(bad(format!(
                        "attribute {k} of meshes[{mi}] has a different count"
                    )));
                }
            }
            if !p["indices"].is_null() {
                idx(
                    &p["indices"],
                    &format!("meshes[{mi}].primitives[{pi}].indices"),
                    accessors.len(),
                )?;
            }
            if !p["material"].is_null() {
                idx(
                    &p["material"],
                    &format!("meshes[{mi}].primitives[{pi}].material"),
                    materials.len(),
                )?;
            }
        }
    }
    for (ni, n) in nodes.iter().enumerate() {
        if !n["mesh"].is_null() {
            idx(&n["mesh"], &format!("nodes[{ni}].mesh"), meshes.len())?;
        }
        if let Some(ids) = n["extensions"]["MSFT_lod"]["ids"].as_array() {
            for id in ids {
                let t = idx(id, &format!("nodes[{ni}].MSFT_lod.ids"), nodes.len())?;
                if t == ni {
                    return Err(bad(format!("nodes[{ni}] lists itself as an LOD")));
                }
            }
            let used = arr("extensionsUsed").iter().any(|e| e == "MSFT_lod");
            if !used {
                return Err(bad("MSFT_lod used but not in extensionsUsed".into()));
            }
            if let Some(cov) = n["extras"]["MSFT_screencoverage"].as_array() {
                if cov.len() != ids.len() + 1 {
                    return Err(bad(format!(
                        "MSFT_screencoverage has {} values for {} levels",
                        cov.len(),
                        ids.len() + 1
                    )));
                }
            }
        }
    }
    let scene = idx(&doc["scene"], "scene", scenes.len())?;
    let roots = scenes[scene]["nodes"]
        .as_array()
        .ok_or_else(|| bad("scene has no nodes".into()))?;
    let mut levels = 0;
    for (k, r) in roots.iter().enumerate() {
        let n = idx(r, "scene node", nodes.len())?;
        if k == 0 {
            levels = 1 + nodes[n]["extensions"]["MSFT_lod"]["ids"]
                .as_array()
                .map_or(0, Vec::len);
        }
    }
    Ok(levels)
}

fn check_level(m: &Mesh, li: usize) -> Result<()> {
    let n = m.vertex_count();
    let bad = |what: &str| Error::input(format!("level {li}: {what}"));
    if m.normals.as_ref().is_some_and(|x| x.len() != n) {
        return Err(bad("normal count differs from vertex count"));
    }
    if m.uvs.as_ref().is_some_and(|x| x.len() != n) {
        return Err(bad("UV count differs from vertex count"));
    }
    if m.faces.iter().flatten().any(|&v| v as usize >= n) {
        return Err(bad("face index out of range"));
    }
    if let Some(g) = &m.face_groups {
        if g.len() != m.faces.len() {
            return Err(bad("face group count differs from face count"));
        }
    }
    Ok(())
}

fn f32_bytes<'a>(it: impl Iterator<Item = &'a f32>) -> Vec<u8> {
    it.flat_map(|x| x.to_le_bytes()).collect()
}

fn u32_bytes(v: &[u32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Group;

    fn quad(z: f32, groups: bool) -> Mesh {
        let mut m = Mesh::from_triangles(
            vec![[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]],
            vec![[0, 1, 2], [0, 2, 3]],
        );
        m.uvs = Some(vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        m.normals = Some(vec![[0.0, 0.0, 1.0]; 4]);
        if groups {
            m.face_groups = Some(vec![0, 1]);
            m.groups = vec![
                Group {
                    name: "a".into(),
                    material: Some("red".into()),
                },
                Group {
                    name: "b".into(),
                    material: Some("blue".into()),
                },
            ];
        }
        m
    }

    #[test]
    fn glb_holds_every_level_and_every_reference_resolves() {
        let levels = vec![quad(0.0, true), quad(1.0, true), quad(2.0, false)];
        let (doc, bin) = gltf_document("thing", &levels, &[0.5, 0.1, 0.0], None).unwrap();
        let glb = glb_bytes(&doc, &bin);
        assert_eq!(glb.len() % 4, 0);
        let (doc2, bin2) = parse_glb(&glb).unwrap();
        assert_eq!(doc2, doc);
        assert_eq!(bin2, bin);
        assert_eq!(check_gltf(&doc2, &[bin2.len()]).unwrap(), 3);
        // Scene shows node 0 = mesh 0; two LOD nodes; two materials shared by levels.
        assert_eq!(doc["scenes"][0]["nodes"], json!([0]));
        assert_eq!(
            doc["nodes"][0]["extensions"]["MSFT_lod"]["ids"],
            json!([1, 2])
        );
        assert_eq!(doc["nodes"][2]["mesh"], json!(2));
        assert_eq!(doc["materials"].as_array().unwrap().len(), 2);
        assert_eq!(doc["meshes"][0]["primitives"].as_array().unwrap().len(), 2);
        assert_eq!(doc["meshes"][2]["primitives"].as_array().unwrap().len(), 1);
        // Per level: positions, normals, uvs, and one index accessor per primitive.
        assert_eq!(doc["accessors"].as_array().unwrap().len(), 5 + 5 + 4);
        // POSITION of level 1 lies at z = 1 and carries min/max.
        let pa = doc["meshes"][1]["primitives"][0]["attributes"]["POSITION"]
            .as_u64()
            .unwrap() as usize;
        assert_eq!(doc["accessors"][pa]["min"], json!([0.0, 0.0, 1.0]));
        // Its bytes: the third vertex (1, 1, 1).
        let view =
            &doc["bufferViews"][doc["accessors"][pa]["bufferView"].as_u64().unwrap() as usize];
        let off = view["byteOffset"].as_u64().unwrap() as usize + 2 * 12;
        let x: Vec<f32> = (0..3)
            .map(|k| f32::from_le_bytes(bin[off + 4 * k..off + 4 * k + 4].try_into().unwrap()))
            .collect();
        assert_eq!(x, vec![1.0, 1.0, 1.0]);
        // UV v is flipped for glTF: the vertex at v = 0 reads 1.
        let ta = doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"]
            .as_u64()
            .unwrap() as usize;
        let view =
            &doc["bufferViews"][doc["accessors"][ta]["bufferView"].as_u64().unwrap() as usize];
        let off = view["byteOffset"].as_u64().unwrap() as usize;
        assert_eq!(
            f32::from_le_bytes(bin[off + 4..off + 8].try_into().unwrap()),
            1.0
        );
    }

    #[test]
    fn structural_check_catches_dangling_references() {
        let levels = vec![quad(0.0, false), quad(1.0, false)];
        let (doc, bin) = gltf_document("q", &levels, &[0.2, 0.0], None).unwrap();
        let ok = check_gltf(&doc, &[bin.len()]);
        assert_eq!(ok.unwrap(), 2);
        let mut d = doc.clone();
        d["nodes"][0]["extensions"]["MSFT_lod"]["ids"] = json!([7]);
        assert!(check_gltf(&d, &[bin.len()]).is_err());
        let mut d = doc.clone();
        d["accessors"][0]["count"] = json!(1000);
        assert!(check_gltf(&d, &[bin.len()]).is_err());
        let mut d = doc.clone();
        d["meshes"][0]["primitives"][0]["indices"] = json!(99);
        assert!(check_gltf(&d, &[bin.len()]).is_err());
        let mut d = doc.clone();
        d["nodes"][0]["extras"]["MSFT_screencoverage"] = json!([0.5]);
        assert!(check_gltf(&d, &[bin.len()]).is_err());
        assert!(check_gltf(&doc, &[bin.len() - 4]).is_err());
        let mut d = doc;
        d["extensionsUsed"] = json!([]);
        assert!(check_gltf(&d, &[bin.len()]).is_err());
    }

    #[test]
    fn atomic_write_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("densify-export-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("x.gltf");
        let files = write_gltf(&p, GltfContainer::Gltf, "x", &[quad(0.0, false)], &[0.0]).unwrap();
        assert_eq!(files.len(), 2);
        let doc: Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
        let bin = std::fs::read(dir.join("x.bin")).unwrap();
        assert_eq!(doc["buffers"][0]["uri"], "x.bin");
        assert_eq!(check_gltf(&doc, &[bin.len()]).unwrap(), 1);
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.contains(".tmp")), "{names:?}");
        // A missing directory is an error, not a panic, and writes nothing.
        assert!(write_atomic(&dir.join("no/such/dir/file"), b"x").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_levels_are_rejected() {
        let mut m = quad(0.0, false);
        m.faces.push([0, 1, 9]);
        assert!(gltf_document("q", &[m], &[0.0], None).is_err());
        assert!(gltf_document("q", &[], &[], None).is_err());
        assert!(gltf_document("q", &[quad(0.0, false)], &[0.1, 0.0], None).is_err());
    }
}
