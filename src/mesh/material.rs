//! Materials of a mesh file, in the glTF 2.0 metallic-roughness model.
//!
//! A [`Mesh`](super::Mesh) names the material of each face group
//! ([`Group::material`](super::Group::material)); the material itself (colours,
//! textures and their image bytes) is a [`Material`] in a [`Materials`] set read from
//! the same file by [`crate::mesh::io::read_materials`]: an OBJ's MTL libraries
//! (converted, see [`crate::mesh::io`]'s MTL notes) or a glTF's own materials. The LOD
//! writer looks a group's material up by name. The model is glTF's core one
//! (Khronos, "glTF 2.0 Specification", §3.9 Materials), since both inputs map onto it
//! and it is what the glTF output stores; images are kept as the file's bytes (PNG or
//! JPEG, the two formats core glTF allows), never decoded.

/// A material set: materials by name, and the images their textures use.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Materials {
    /// The materials; a group's material is the first one with its name.
    pub materials: Vec<Material>,
    /// Images, indexed by [`Texture::image`].
    pub images: Vec<Image>,
}

impl Materials {
    /// The first material called `name`.
    pub fn get(&self, name: &str) -> Option<&Material> {
        self.materials.iter().find(|m| m.name == name)
    }

    /// Whether there is no material.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }
}

/// One material (glTF `material` with `pbrMetallicRoughness`). Factors lie in [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Name; face groups refer to it.
    pub name: String,
    /// Linear RGBA base colour; alpha is the coverage (`d` of an MTL).
    pub base_color: [f32; 4],
    /// Base colour texture (sRGB), multiplied by `base_color`.
    pub base_color_texture: Option<Texture>,
    /// Metalness.
    pub metallic: f32,
    /// Roughness.
    pub roughness: f32,
    /// Metalness (blue) and roughness (green) texture.
    pub metallic_roughness_texture: Option<Texture>,
    /// Tangent-space normal map; its `scale` is glTF's normal scale.
    pub normal_texture: Option<Texture>,
    /// Ambient occlusion (red); its `scale` is glTF's occlusion strength.
    pub occlusion_texture: Option<Texture>,
    /// Linear RGB emission.
    pub emissive: [f32; 3],
    /// Emission texture (sRGB), multiplied by `emissive`.
    pub emissive_texture: Option<Texture>,
    /// How alpha is used.
    pub alpha_mode: AlphaMode,
    /// Whether back faces are shown.
    pub double_sided: bool,
}

impl Material {
    /// A material with glTF's defaults (white, metallic 1, roughness 1, opaque).
    pub fn new(name: impl Into<String>) -> Material {
        Material {
            name: name.into(),
            base_color: [1.0; 4],
            base_color_texture: None,
            metallic: 1.0,
            roughness: 1.0,
            metallic_roughness_texture: None,
            normal_texture: None,
            occlusion_texture: None,
            emissive: [0.0; 3],
            emissive_texture: None,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
        }
    }

    /// The textures the material uses, with their glTF slot names.
    pub fn textures(&self) -> impl Iterator<Item = (&'static str, &Texture)> {
        [
            ("baseColorTexture", &self.base_color_texture),
            ("metallicRoughnessTexture", &self.metallic_roughness_texture),
            ("normalTexture", &self.normal_texture),
            ("occlusionTexture", &self.occlusion_texture),
            ("emissiveTexture", &self.emissive_texture),
        ]
        .into_iter()
        .filter_map(|(slot, t)| t.as_ref().map(|t| (slot, t)))
    }
}

/// How a material's alpha is used (glTF `alphaMode`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AlphaMode {
    /// Alpha is ignored.
    Opaque,
    /// Fragments with alpha below the cutoff are discarded, the others opaque.
    Mask {
        /// glTF `alphaCutoff`.
        cutoff: f32,
    },
    /// Alpha blending.
    Blend,
}

/// A texture: an image with its sampler, read with TEXCOORD_0.
#[derive(Debug, Clone, PartialEq)]
pub struct Texture {
    /// Index into [`Materials::images`].
    pub image: usize,
    /// Filtering and wrapping.
    pub sampler: Sampler,
    /// Normal scale or occlusion strength; 1 for the other slots.
    pub scale: f32,
}

/// Texture sampling (glTF `sampler`, its WebGL enum values); `None` is the default.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct Sampler {
    /// Magnification filter (9728 nearest, 9729 linear).
    pub mag_filter: Option<u32>,
    /// Minification filter (9728 … 9987).
    pub min_filter: Option<u32>,
    /// Wrapping of u (10497 repeat, 33071 clamp to edge, 33648 mirrored repeat).
    pub wrap_s: Option<u32>,
    /// Wrapping of v.
    pub wrap_t: Option<u32>,
}

impl Sampler {
    /// glTF's `CLAMP_TO_EDGE`.
    pub const CLAMP_TO_EDGE: u32 = 33071;
}

/// An image file's bytes, PNG or JPEG.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// File name to write it under beside a `.gltf` (only `[A-Za-z0-9._-]`, unique
    /// within the set).
    pub name: String,
    /// Its format.
    pub kind: ImageKind,
    /// The file's content.
    pub bytes: Vec<u8>,
}

/// The image formats core glTF 2.0 allows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageKind {
    /// `image/png`.
    Png,
    /// `image/jpeg`.
    Jpeg,
}

impl ImageKind {
    /// The format that the bytes start with, if PNG or JPEG.
    pub fn sniff(bytes: &[u8]) -> Option<ImageKind> {
        if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
            Some(ImageKind::Png)
        } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
            Some(ImageKind::Jpeg)
        } else {
            None
        }
    }

    /// The MIME type glTF names it by.
    pub fn mime(self) -> &'static str {
        match self {
            ImageKind::Png => "image/png",
            ImageKind::Jpeg => "image/jpeg",
        }
    }

    /// The usual file extension.
    pub fn extension(self) -> &'static str {
        match self {
            ImageKind::Png => "png",
            ImageKind::Jpeg => "jpg",
        }
    }
}

/// Collects images for a [`Materials`] set: one entry per distinct source (a file
/// path or an index in the source document), with unique, URI-safe file names.
#[derive(Debug, Default)]
pub(crate) struct ImageSet {
    pub(crate) images: Vec<Image>,
    keys: Vec<String>,
}

impl ImageSet {
    /// The index of the image from `key` (e.g. a canonical path), adding it with
    /// `load` (its preferred file name and bytes) on first use. `Ok(None)` when the
    /// bytes are not PNG or JPEG.
    pub(crate) fn get_or_add(
        &mut self,
        key: &str,
        load: impl FnOnce() -> crate::Result<(String, Vec<u8>)>,
    ) -> crate::Result<Option<usize>> {
        if let Some(i) = self.keys.iter().position(|k| k == key) {
            return Ok(Some(i));
        }
        let (name, bytes) = load()?;
        let Some(kind) = ImageKind::sniff(&bytes) else {
            return Ok(None);
        };
        let name = self.unique_name(&name, kind);
        self.images.push(Image { name, kind, bytes });
        self.keys.push(key.to_string());
        Ok(Some(self.images.len() - 1))
    }

    fn unique_name(&self, wanted: &str, kind: ImageKind) -> String {
        let safe: String = wanted
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let (stem, ext) = match safe.rsplit_once('.') {
            Some((s, e)) if !s.is_empty() && !e.is_empty() => (s.to_string(), e.to_string()),
            _ if safe.trim_matches('.').is_empty() => {
                ("image".to_string(), kind.extension().into())
            }
            _ => (safe.clone(), kind.extension().to_string()),
        };
        let mut name = format!("{stem}.{ext}");
        let mut k = 1;
        while self.images.iter().any(|i| i.name == name) {
            name = format!("{stem}_{k}.{ext}");
            k += 1;
        }
        name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_set_dedupes_sources_and_names() {
        let png = b"\x89PNG\r\n\x1a\nrest".to_vec();
        let jpg = vec![0xFF, 0xD8, 0xFF, 0xE0];
        let mut set = ImageSet::default();
        let a = set.get_or_add("/a/tex.png", || Ok(("tex.png".into(), png.clone())));
        let b = set.get_or_add("/b/tex.png", || Ok(("tex.png".into(), png.clone())));
        let a2 = set.get_or_add("/a/tex.png", || unreachable!("loaded once"));
        let c = set.get_or_add("/c/my photo", || Ok(("my photo".into(), jpg.clone())));
        let d = set.get_or_add("/d/x.tga", || Ok(("x.tga".into(), b"TGA".to_vec())));
        assert_eq!(
            (a.unwrap(), b.unwrap(), a2.unwrap()),
            (Some(0), Some(1), Some(0))
        );
        assert_eq!(c.unwrap(), Some(2));
        assert_eq!(d.unwrap(), None, "not PNG or JPEG");
        let names: Vec<&str> = set.images.iter().map(|i| i.name.as_str()).collect();
        assert_eq!(names, ["tex.png", "tex_1.png", "my_photo.jpg"]);
        assert_eq!(set.images[2].kind.mime(), "image/jpeg");
    }
}
