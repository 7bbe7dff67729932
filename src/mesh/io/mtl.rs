//! Wavefront MTL material libraries, converted to glTF's metallic-roughness model.
//!
//! Reference: Wavefront, "MTL material format" (Lightwave/Alias OBJ appendix), and the
//! PBR extension of the format (`Pr`, `Pm`, `map_Pr`, `map_Pm`, `norm`) as Blender and
//! tinyobjloader read it. The conversion, statement by statement:
//!
//! - `newmtl NAME` starts a material: metallic 0 (OBJ materials are dielectric),
//!   roughness 1, white, opaque;
//! - `Kd r g b` → base colour (the MTL multiplies `map_Kd` by `Kd`, and so does glTF's
//!   `baseColorFactor`); `map_Kd FILE` → base colour texture;
//! - `d a`, or `Tr t` as 1 − t when there is no `d` → base colour alpha; below 1, or
//!   with `map_d` naming the `map_Kd` image (alpha in the colour texture), the
//!   material is alpha-blended. A separate `map_d` image cannot be expressed in core
//!   glTF and is left out with a warning;
//! - `Ns n` → roughness (2 / (n + 2))^¼ (the Blinn-Phong exponent's usual GGX match:
//!   α = √(2 / (n + 2)), roughness = √α); `Pr` → roughness, `Pm` → metallic, and
//!   `map_Pr`/`map_Pm` are left out with a warning (glTF packs both in one image);
//! - `Ke r g b` → emissive factor, `map_Ke FILE` → emissive texture;
//! - `norm FILE`, `map_Bump FILE` or `bump FILE` (`-bm s` → normal scale) → normal
//!   texture: Blender writes normal maps as `map_Bump`;
//! - `-clamp on` → clamp-to-edge sampling; `-o`/`-s` (UV offset and scale) and
//!   unknown texture options are ignored with a warning; `Ka`, `Ks`, `Ni`, `illum` and
//!   the other statements are ignored.
//!
//! Texture files are relative to the library's folder (backslashes read as folder
//! separators). A texture that is missing or not PNG/JPEG (the formats core glTF
//! allows) is left out with a warning naming it; the material keeps its colours. A
//! malformed value is an error naming the file and line.

use super::text::{lines, show, strip_comment, tokens, Ctx};
use crate::mesh::material::{AlphaMode, ImageSet, Material, Sampler, Texture};
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// A material while its statements are read.
struct Pending {
    m: Material,
    has_d: bool,
    alpha_image: Option<String>,
    base_image: Option<String>,
}

/// Parses the MTL file at `path` (content `bytes`), adding its images to `images`.
pub(crate) fn parse(bytes: &[u8], path: &Path, images: &mut ImageSet) -> Result<Vec<Material>> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out: Vec<Pending> = Vec::new();
    for (line_no, raw) in lines(bytes) {
        let ctx = Ctx {
            path,
            line: line_no,
        };
        let line = strip_comment(raw);
        let mut tok = tokens(line);
        let Some(key) = tok.next() else { continue };
        if key == b"newmtl" {
            let name = rest_after(line, key);
            if name.is_empty() {
                return Err(ctx.err("newmtl without a name"));
            }
            let mut m = Material::new(name);
            m.metallic = 0.0;
            out.push(Pending {
                m,
                has_d: false,
                alpha_image: None,
                base_image: None,
            });
            continue;
        }
        let Some(p) = out.last_mut() else {
            // Statements before the first newmtl belong to no material.
            continue;
        };
        let unit = |v: f32, what: &str| -> Result<f32> {
            if !v.is_finite() {
                return Err(ctx.err(format!("{what} is not finite")));
            }
            Ok(v.clamp(0.0, 1.0))
        };
        match key {
            b"Kd" | b"Ke" => {
                let first = tok.next();
                if first == Some(b"spectral".as_slice()) || first == Some(b"xyz".as_slice()) {
                    log::warn!(
                        "{}:{line_no}: {} {} is not supported; ignored",
                        path.display(),
                        show(key),
                        show(first.unwrap_or_default())
                    );
                    continue;
                }
                let r = ctx.f32(first, "red")?;
                // `Kd r` alone means grey.
                let g = match tok.next() {
                    Some(t) => ctx.f32(Some(t), "green")?,
                    None => r,
                };
                let b = match tok.next() {
                    Some(t) => ctx.f32(Some(t), "blue")?,
                    None => g,
                };
                let c = [unit(r, "red")?, unit(g, "green")?, unit(b, "blue")?];
                if key == b"Kd" {
                    p.m.base_color[..3].copy_from_slice(&c);
                } else {
                    p.m.emissive = c;
                }
            }
            b"d" => {
                let mut t = tok.next();
                if t == Some(b"-halo".as_slice()) {
                    t = tok.next();
                }
                p.m.base_color[3] = unit(ctx.f32(t, "dissolve")?, "dissolve")?;
                p.has_d = true;
            }
            b"Tr" => {
                let t = unit(ctx.f32(tok.next(), "transparency")?, "transparency")?;
                if !p.has_d {
                    p.m.base_color[3] = 1.0 - t;
                }
            }
            b"Ns" => {
                let n = ctx.f32(tok.next(), "specular exponent")?;
                if !(n.is_finite() && n >= 0.0) {
                    return Err(ctx.err(format!("specular exponent {n} is not >= 0")));
                }
                p.m.roughness = (2.0 / (n as f64 + 2.0)).powf(0.25) as f32;
            }
            b"Pr" => p.m.roughness = unit(ctx.f32(tok.next(), "roughness")?, "roughness")?,
            b"Pm" => p.m.metallic = unit(ctx.f32(tok.next(), "metallic")?, "metallic")?,
            b"map_Kd" | b"map_Ke" | b"norm" | b"map_Bump" | b"map_bump" | b"bump" | b"map_d" => {
                let map = texture_statement(line, key, &ctx)?;
                let mname = p.m.name.clone();
                if key == b"map_d" {
                    p.alpha_image = Some(map.file);
                    continue;
                }
                let file = map.file.clone();
                let Some(image) = load_image(images, dir, &map.file, path, line_no, &mname)? else {
                    continue;
                };
                let texture = Texture {
                    image,
                    sampler: map.sampler,
                    scale: if matches!(key, b"norm" | b"map_Bump" | b"map_bump" | b"bump") {
                        map.bump_scale
                    } else {
                        1.0
                    },
                };
                match key {
                    b"map_Kd" => {
                        p.m.base_color_texture = Some(texture);
                        p.base_image = Some(file);
                    }
                    b"map_Ke" => {
                        p.m.emissive_texture = Some(texture);
                        // An emission texture alone (Ke 0) would not show.
                        if p.m.emissive == [0.0; 3] {
                            p.m.emissive = [1.0; 3];
                        }
                    }
                    _ => p.m.normal_texture = Some(texture),
                }
            }
            b"map_Pr" | b"map_Pm" | b"map_Ks" | b"map_Ns" | b"map_Ka" | b"disp" | b"decal"
            | b"refl" => {
                log::warn!(
                    "{}:{line_no}: material {}: {} has no core glTF counterpart; left out",
                    path.display(),
                    p.m.name,
                    show(key)
                );
            }
            _ => {}
        }
    }
    Ok(out.into_iter().map(finish).collect())
}

/// Settles alpha once all statements of a material are read.
fn finish(mut p: Pending) -> Material {
    let alpha_in_texture = match (&p.alpha_image, &p.base_image) {
        (Some(a), Some(b)) => a == b,
        _ => false,
    };
    if let (Some(a), false) = (&p.alpha_image, alpha_in_texture) {
        log::warn!(
            "material {}: map_d {a} is a separate alpha image, which core glTF cannot use; left out",
            p.m.name
        );
    }
    if p.m.base_color[3] < 1.0 || alpha_in_texture {
        p.m.alpha_mode = AlphaMode::Blend;
    }
    p.m
}

/// The text after the statement keyword, trimmed (names and file names may contain
/// spaces).
fn rest_after(line: &[u8], key: &[u8]) -> String {
    let start = line
        .windows(key.len())
        .position(|w| w == key)
        .map_or(0, |i| i + key.len());
    String::from_utf8_lossy(&line[start..]).trim().to_string()
}

/// A texture statement's file and the options that matter here.
struct MapStatement {
    file: String,
    sampler: Sampler,
    bump_scale: f32,
}

/// Parses `map_* [-option values ...] FILE`. Options take a fixed number of values,
/// except `-o`, `-s` and `-t`, which take one to three numbers.
fn texture_statement(line: &[u8], key: &[u8], ctx: &Ctx) -> Result<MapStatement> {
    let rest = rest_after(line, key);
    let words: Vec<&str> = rest.split_whitespace().collect();
    let mut i = 0;
    let mut out = MapStatement {
        file: String::new(),
        sampler: Sampler::default(),
        bump_scale: 1.0,
    };
    let number = |s: Option<&&str>| s.and_then(|s| s.parse::<f32>().ok());
    while i < words.len() && words[i].starts_with('-') && words[i].len() > 1 {
        let opt = words[i];
        i += 1;
        match opt {
            "-o" | "-s" | "-t" => {
                let mut k = 0;
                while k < 3 && number(words.get(i)).is_some() {
                    i += 1;
                    k += 1;
                }
                if k == 0 {
                    return Err(ctx.err(format!("texture option {opt} needs a number")));
                }
                if opt != "-t" {
                    log::warn!(
                        "{}:{}: texture option {opt} (UV offset/scale) is not carried into glTF",
                        ctx.path.display(),
                        ctx.line
                    );
                }
            }
            "-mm" => i += 2,
            "-bm" => {
                out.bump_scale = number(words.get(i))
                    .filter(|v| v.is_finite())
                    .ok_or_else(|| ctx.err("texture option -bm needs a number"))?;
                i += 1;
            }
            "-clamp" => {
                if words.get(i) == Some(&"on") {
                    out.sampler.wrap_s = Some(Sampler::CLAMP_TO_EDGE);
                    out.sampler.wrap_t = Some(Sampler::CLAMP_TO_EDGE);
                }
                i += 1;
            }
            "-blendu" | "-blendv" | "-boost" | "-cc" | "-imfchan" | "-texres" | "-type" => i += 1,
            _ => log::warn!(
                "{}:{}: unknown texture option {opt}; ignored",
                ctx.path.display(),
                ctx.line
            ),
        }
    }
    if i >= words.len() {
        return Err(ctx.err(format!("{} without a file name", show(key))));
    }
    out.file = words[i..].join(" ");
    Ok(out)
}

/// The image index of texture `file` (relative to `dir`), or `None` with a warning
/// when it is missing or not PNG/JPEG.
fn load_image(
    images: &mut ImageSet,
    dir: &Path,
    file: &str,
    mtl: &Path,
    line: usize,
    material: &str,
) -> Result<Option<usize>> {
    let rel: PathBuf = file.replace('\\', "/").into();
    let full = dir.join(&rel);
    let Ok(canonical) = full.canonicalize() else {
        log::warn!(
            "{}:{line}: material {material}: texture {} not found; left out",
            mtl.display(),
            full.display()
        );
        return Ok(None);
    };
    let name = rel
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let got = images.get_or_add(&canonical.to_string_lossy(), || {
        let bytes = std::fs::read(&canonical).map_err(|source| Error::Io {
            path: canonical.clone(),
            source,
        })?;
        Ok((name, bytes))
    })?;
    if got.is_none() {
        log::warn!(
            "{}:{line}: material {material}: texture {} is neither PNG nor JPEG (the formats glTF allows); left out",
            mtl.display(),
            full.display()
        );
    }
    Ok(got)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("densify-mtl-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("tex")).unwrap();
        d
    }

    #[test]
    fn statements_map_onto_metallic_roughness() {
        let d = dir("map");
        std::fs::write(d.join("tex/wood grain.png"), b"\x89PNG\r\n\x1a\n....").unwrap();
        std::fs::write(d.join("tex/n.jpg"), [0xFF, 0xD8, 0xFF, 0xE0]).unwrap();
        std::fs::write(d.join("tex/a.tga"), b"TGA!").unwrap();
        let text = "# comment\nKd 0 0 0\nnewmtl wood\nKd 0.8 0.6 0.4\nNs 0\nd 0.5\nTr 0.9\n\
                    map_Kd -s 2 2 -clamp on tex\\wood grain.png\nmap_Bump -bm 0.5 tex/n.jpg\n\
                    newmtl glow\nKd 2\nKe 0 1 0\nPr 0.25\nPm 1\nmap_Kd tex/a.tga\nnorm missing.png\n\
                    newmtl cutout\nmap_Kd tex/wood grain.png\nmap_d tex/wood grain.png\n";
        let path = d.join("m.mtl");
        let mut images = ImageSet::default();
        let m = parse(text.as_bytes(), &path, &mut images).unwrap();
        assert_eq!(m.len(), 3);
        let wood = &m[0];
        assert_eq!(wood.name, "wood");
        assert_eq!(wood.base_color, [0.8, 0.6, 0.4, 0.5], "d wins over Tr");
        assert_eq!(wood.metallic, 0.0);
        assert_eq!(wood.roughness, 1.0, "Ns 0: (2/2)^(1/4)");
        assert_eq!(wood.alpha_mode, AlphaMode::Blend);
        let t = wood.base_color_texture.as_ref().unwrap();
        assert_eq!(images.images[t.image].name, "wood_grain.png");
        assert_eq!(t.sampler.wrap_s, Some(Sampler::CLAMP_TO_EDGE));
        let n = wood.normal_texture.as_ref().unwrap();
        assert_eq!(
            (images.images[n.image].name.as_str(), n.scale),
            ("n.jpg", 0.5)
        );
        let glow = &m[1];
        assert_eq!(
            glow.base_color,
            [1.0, 1.0, 1.0, 1.0],
            "Kd 2 is grey 2, clamped"
        );
        assert_eq!(
            (glow.emissive, glow.roughness, glow.metallic),
            ([0.0, 1.0, 0.0], 0.25, 1.0)
        );
        assert!(glow.base_color_texture.is_none(), "TGA left out");
        assert!(glow.normal_texture.is_none(), "missing file left out");
        assert_eq!(glow.alpha_mode, AlphaMode::Opaque);
        let cutout = &m[2];
        assert_eq!(
            cutout.alpha_mode,
            AlphaMode::Blend,
            "alpha in the colour texture"
        );
        assert_eq!(
            cutout.base_color_texture.as_ref().unwrap().image,
            0,
            "same image"
        );
        assert_eq!(images.images.len(), 2);
        // Ns 1000: α = √(2/1002), roughness = √α.
        let shiny = parse(b"newmtl s\nNs 1000\nTr 0.25\n", &path, &mut images).unwrap();
        assert!(
            (shiny[0].roughness - 0.2114).abs() < 1e-4,
            "{}",
            shiny[0].roughness
        );
        assert_eq!(shiny[0].base_color[3], 0.75);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn malformed_values_name_the_line() {
        let path = Path::new("bad.mtl");
        let mut images = ImageSet::default();
        for (text, line, words) in [
            ("newmtl a\nKd 1 x 1\n", 2, "green"),
            ("newmtl a\n\nd\n", 3, "dissolve"),
            ("newmtl\n", 1, "without a name"),
            ("newmtl a\nmap_Kd -bm\n", 2, "-bm"),
            ("newmtl a\nmap_Kd\n", 2, "without a file name"),
            ("newmtl a\nNs -1\n", 2, "specular exponent"),
            ("newmtl a\nKd nan 0 0\n", 2, "not finite"),
        ] {
            let e = parse(text.as_bytes(), path, &mut images)
                .unwrap_err()
                .to_string();
            assert!(e.starts_with(&format!("bad.mtl:{line}:")), "{text:?}: {e}");
            assert!(e.contains(words), "{text:?}: {e}");
        }
    }
}
