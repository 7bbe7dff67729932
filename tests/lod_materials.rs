//! Materials survive the trip to glTF: an OBJ's MTL (`Kd`, `d`, `Ns`, `map_Kd`, a
//! normal map) becomes `pbrMetallicRoughness` with its images embedded in the GLB or
//! written beside the `.gltf`, and a glTF input's materials are kept. The test command
//! runs the Khronos glTF-Validator on the files written here.

mod common;

use densify::lod::export::parse_glb;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const CHECKER: &[u8] = include_bytes!("data/materials/checker.png");
const NORMAL: &[u8] = include_bytes!("data/materials/normal.png");

/// A bumpy n × n height field with UVs (7200 faces for n = 60) and a material library:
/// `paint` is fully described, `bare` is named by the OBJ but not in the library.
fn textured_obj(dir: &Path) -> PathBuf {
    let n = 60;
    let mut s = String::from("# textured height field\nmtllib paint.mtl\n");
    for j in 0..=n {
        for i in 0..=n {
            let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
            let z = 0.1 * (6.0 * x).sin() * (5.0 * y).cos();
            s.push_str(&format!("v {x} {y} {z}\nvt {x} {y}\n"));
        }
    }
    let id = |i: usize, j: usize| j * (n + 1) + i + 1;
    for j in 0..n {
        s.push_str(if j < n / 2 {
            "usemtl paint\n"
        } else {
            "usemtl bare\n"
        });
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            s.push_str(&format!(
                "f {a}/{a} {b}/{b} {c}/{c}\nf {a}/{a} {c}/{c} {d}/{d}\n"
            ));
        }
    }
    let obj = dir.join("field.obj");
    std::fs::write(&obj, s).unwrap();
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    std::fs::write(dir.join("maps/checker.png"), CHECKER).unwrap();
    std::fs::write(dir.join("maps/flat normal.png"), NORMAL).unwrap();
    std::fs::write(
        dir.join("paint.mtl"),
        "newmtl paint\nKa 0.1 0.1 0.1\nKd 0.8 0.5 0.25\nKs 0.5 0.5 0.5\nNs 100\nd 0.75\n\
         illum 2\nmap_Kd maps/checker.png\nnorm -bm 0.5 maps/flat normal.png\n",
    )
    .unwrap();
    obj
}

fn lod(input: &Path, out: &Path, format: &str) {
    let o = Command::new(env!("CARGO_BIN_EXE_densify"))
        .args(["lod", input.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(["--format", format, "--faces", "3000,1500", "--nodes", "100"])
        .args(["--metro-samples", "5000"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The bytes of image `i` of a GLB's document.
fn glb_image(doc: &Value, bin: &[u8], i: usize) -> Vec<u8> {
    let img = &doc["images"][i];
    assert_eq!(img["mimeType"], "image/png");
    let v = &doc["bufferViews"][img["bufferView"].as_u64().unwrap() as usize];
    assert!(v.get("target").is_none(), "image views have no target");
    let off = v["byteOffset"].as_u64().unwrap() as usize;
    bin[off..off + v["byteLength"].as_u64().unwrap() as usize].to_vec()
}

/// The image index behind a material's texture slot.
fn image_of(doc: &Value, info: &Value) -> usize {
    let t = &doc["textures"][info["index"].as_u64().unwrap() as usize];
    t["source"].as_u64().unwrap() as usize
}

fn close(a: &Value, want: &[f64]) {
    let a: Vec<f64> = a
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(a.len(), want.len(), "{a:?}");
    assert!(
        a.iter().zip(want).all(|(x, y)| (x - y).abs() < 1e-6),
        "{a:?} vs {want:?}"
    );
}

/// Checks the `paint` material converted from the MTL, and `bare` (name only).
fn check_materials(doc: &Value, image: &dyn Fn(usize) -> Vec<u8>) {
    let mats = doc["materials"].as_array().unwrap();
    assert_eq!(mats.len(), 2);
    let paint = &mats[0];
    assert_eq!(paint["name"], "paint");
    let pbr = &paint["pbrMetallicRoughness"];
    close(&pbr["baseColorFactor"], &[0.8, 0.5, 0.25, 0.75]);
    assert_eq!(pbr["metallicFactor"], 0.0);
    // Ns 100: roughness (2 / 102)^(1/4).
    close(
        &serde_json::json!([pbr["roughnessFactor"]]),
        &[(2.0f64 / 102.0).powf(0.25)],
    );
    assert_eq!(paint["alphaMode"], "BLEND");
    assert_eq!(image(image_of(doc, &pbr["baseColorTexture"])), CHECKER);
    assert_eq!(paint["normalTexture"]["scale"], 0.5);
    assert_eq!(image(image_of(doc, &paint["normalTexture"])), NORMAL);
    assert_eq!(mats[1], serde_json::json!({ "name": "bare" }));
    assert_eq!(doc["images"].as_array().unwrap().len(), 2);
    // Every level's primitives name the materials and carry the UVs they need.
    for m in doc["meshes"].as_array().unwrap() {
        let prims = m["primitives"].as_array().unwrap();
        let mut used: Vec<u64> = prims
            .iter()
            .map(|p| p["material"].as_u64().unwrap())
            .collect();
        used.dedup();
        // (An LOD file read back as input holds every level's groups: [0, 1, 0, 1].)
        assert!(
            used.starts_with(&[0, 1]) && used.iter().all(|&m| m < 2),
            "{used:?}"
        );
        assert!(prims.iter().all(|p| p["attributes"]["TEXCOORD_0"].is_u64()));
    }
}

#[test]
fn obj_materials_and_textures_go_into_the_glb() {
    let dir = common::scratch("glb");
    let obj = textured_obj(&dir);
    let out = dir.join("out");
    lod(&obj, &out, "glb");
    let (doc, bin) = parse_glb(&std::fs::read(out.join("field.glb")).unwrap()).unwrap();
    check_materials(&doc, &|i| glb_image(&doc, &bin, i));
    // The GLB is self-contained: only it and the manifest were written.
    let mut files: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(files, ["field.glb", "field.lod.json"]);

    // A glTF input keeps its materials: the GLB as input gives the same ones back.
    let again = dir.join("again");
    lod(&out.join("field.glb"), &again, "glb");
    let (doc2, bin2) = parse_glb(&std::fs::read(again.join("field.glb")).unwrap()).unwrap();
    assert_eq!(doc2["materials"], doc["materials"]);
    check_materials(&doc2, &|i| glb_image(&doc2, &bin2, i));
    common::finish(&dir);
}

#[test]
fn gltf_output_writes_the_images_beside_it() {
    let dir = common::scratch("gltf");
    let obj = textured_obj(&dir);
    let out = dir.join("out");
    lod(&obj, &out, "gltf");
    let doc: Value =
        serde_json::from_slice(&std::fs::read(out.join("field.gltf")).unwrap()).unwrap();
    let uris: Vec<&str> = doc["images"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["uri"].as_str().unwrap())
        .collect();
    // File names are made URI-safe.
    assert_eq!(uris, ["checker.png", "flat_normal.png"]);
    check_materials(&doc, &|i| std::fs::read(out.join(uris[i])).unwrap());
    let manifest: Value =
        serde_json::from_slice(&std::fs::read(out.join("field.lod.json")).unwrap()).unwrap();
    assert_eq!(
        manifest["files"],
        serde_json::json!(["field.gltf", "field.bin", "checker.png", "flat_normal.png"])
    );
    // ... and a .gltf input (with external images) keeps them too.
    let again = dir.join("again");
    lod(&out.join("field.gltf"), &again, "glb");
    let (doc2, bin2) = parse_glb(&std::fs::read(again.join("field.glb")).unwrap()).unwrap();
    check_materials(&doc2, &|i| glb_image(&doc2, &bin2, i));
    // A .gltf whose image file is gone still reads; that texture is left out. (The
    // broken copy goes to the temporary folder: the kept outputs are all valid.)
    let broken = std::env::temp_dir().join(format!("densify-broken-gltf-{}", std::process::id()));
    std::fs::create_dir_all(&broken).unwrap();
    for f in ["field.gltf", "field.bin", "checker.png"] {
        std::fs::copy(out.join(f), broken.join(f)).unwrap();
    }
    let third = dir.join("third");
    lod(&broken.join("field.gltf"), &third, "glb");
    std::fs::remove_dir_all(&broken).unwrap();
    let (doc3, bin3) = parse_glb(&std::fs::read(third.join("field.glb")).unwrap()).unwrap();
    assert!(doc3["materials"][0].get("normalTexture").is_none());
    let base = &doc3["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"];
    assert_eq!(glb_image(&doc3, &bin3, image_of(&doc3, base)), CHECKER);
    common::finish(&dir);
}

#[test]
fn a_missing_texture_leaves_the_colour() {
    let dir = common::scratch("missing");
    let obj = textured_obj(&dir);
    std::fs::remove_file(dir.join("maps/checker.png")).unwrap();
    let out = dir.join("out");
    lod(&obj, &out, "glb");
    let (doc, _) = parse_glb(&std::fs::read(out.join("field.glb")).unwrap()).unwrap();
    let pbr = &doc["materials"][0]["pbrMetallicRoughness"];
    close(&pbr["baseColorFactor"], &[0.8, 0.5, 0.25, 0.75]);
    assert!(pbr.get("baseColorTexture").is_none());
    assert!(doc["materials"][0]["normalTexture"].is_object());
    assert_eq!(doc["images"].as_array().unwrap().len(), 1);
    common::finish(&dir);
}

#[test]
fn a_malformed_library_is_an_error_naming_its_line() {
    let dir = common::scratch("malformed");
    let obj = textured_obj(&dir);
    std::fs::write(dir.join("paint.mtl"), "newmtl paint\nKd 0.8 half 0.25\n").unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_densify"))
        .args([
            "lod",
            obj.to_str().unwrap(),
            "-o",
            dir.join("out").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("paint.mtl:2: green: `half` is not a number"),
        "{err}"
    );
    assert!(!dir.join("out").exists());
    common::finish(&dir);
}
