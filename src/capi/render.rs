//! Rendering a mesh into a caller-owned RGBA buffer (thumbnails for an engine's
//! tools).

use super::densify_status;
use super::ffi::{self, Versioned};
use super::mesh::densify_mesh;
use super::status::{guard, Failure, FfiResult};
use crate::render::{self, Background, Overlays, RenderOptions, Shading, Up, View};

/// Camera direction of `densify_render_options.view`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_view {
    /// From the front (the default).
    DENSIFY_VIEW_FRONT = 0,
    /// From the model's right.
    DENSIFY_VIEW_SIDE = 1,
    /// From above.
    DENSIFY_VIEW_TOP = 2,
    /// Isometric (azimuth 45°, elevation 35.26°).
    DENSIFY_VIEW_ISO = 3,
    /// `azimuth` and `elevation` give the direction.
    DENSIFY_VIEW_ORBIT = 4,
}

/// The model's up axis (`densify_render_options.up`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_up_axis {
    /// Guessed from the mesh: +Y unless another direction has a clear flat base (the
    /// default).
    DENSIFY_UP_AUTO = 0,
    /// +X.
    DENSIFY_UP_X = 1,
    /// +Y (glTF).
    DENSIFY_UP_Y = 2,
    /// +Z.
    DENSIFY_UP_Z = 3,
    /// -X.
    DENSIFY_UP_NEG_X = 4,
    /// -Y.
    DENSIFY_UP_NEG_Y = 5,
    /// -Z.
    DENSIFY_UP_NEG_Z = 6,
}

/// Normals used for lighting (`densify_render_options.shading`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum densify_shading {
    /// Interpolated vertex normals (the default).
    DENSIFY_SHADING_SMOOTH = 0,
    /// One normal per face.
    DENSIFY_SHADING_FLAT = 1,
}

/// Options of `densify_render_rgba`. Start from `densify_render_options_default()`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct densify_render_options {
    /// `sizeof(densify_render_options)`.
    pub size: usize,
    /// Image width in pixels, 1..16384. Default: 256.
    pub width: u32,
    /// Image height in pixels, 1..16384. Default: 256.
    pub height: u32,
    /// A `densify_view` value. Default: `DENSIFY_VIEW_FRONT`.
    pub view: u32,
    /// Degrees about the up axis from the front towards the model's right, for
    /// `DENSIFY_VIEW_ORBIT`. Default: 0.
    pub azimuth: f64,
    /// Degrees above the horizon (-90..90), for `DENSIFY_VIEW_ORBIT`. Default: 0.
    pub elevation: f64,
    /// A `densify_up_axis` value. Default: `DENSIFY_UP_AUTO`.
    pub up: u32,
    /// A `densify_shading` value. Default: `DENSIFY_SHADING_SMOOTH`.
    pub shading: u32,
    /// Nonzero: draw the edges of the visible faces. Default: 0.
    pub wireframe: u32,
    /// Nonzero: transparent background (alpha = coverage), else a neutral grey
    /// gradient. Default: 0.
    pub transparent: u32,
    /// Coverage samples per pixel along each axis, 1..4 (`samples * samples` per pixel).
    /// Default: 3.
    pub samples: u32,
}

// SAFETY: repr(C), `size: usize` first; only integers and doubles.
unsafe impl Versioned for densify_render_options {
    fn default_value() -> Self {
        densify_render_options {
            size: std::mem::size_of::<densify_render_options>(),
            width: 256,
            height: 256,
            view: densify_view::DENSIFY_VIEW_FRONT as u32,
            azimuth: 0.0,
            elevation: 0.0,
            up: densify_up_axis::DENSIFY_UP_AUTO as u32,
            shading: densify_shading::DENSIFY_SHADING_SMOOTH as u32,
            wireframe: 0,
            transparent: 0,
            samples: render::DEFAULT_SAMPLES,
        }
    }
}

/// A `densify_render_options` with every field at its default and `size` set.
#[no_mangle]
pub extern "C" fn densify_render_options_default() -> densify_render_options {
    densify_render_options::default_value()
}

/// The library's options from the C struct, every enum value checked.
fn to_options(o: &densify_render_options) -> FfiResult<RenderOptions> {
    render::image::check_size(o.width, o.height)?;
    let view = match o.view {
        0 => View::Front,
        1 => View::Side,
        2 => View::Top,
        3 => View::Iso,
        4 => View::Orbit {
            azimuth: o.azimuth,
            elevation: o.elevation,
        },
        v => {
            return Err(Failure::arg(format!(
                "`view` is {v}; it must be a densify_view value (0..=4)"
            )))
        }
    };
    view.angles()?;
    let up = match o.up {
        0 => None,
        v @ 1..=6 => Some(Up {
            axis: ((v - 1) % 3) as usize,
            positive: v <= 3,
        }),
        v => {
            return Err(Failure::arg(format!(
                "`up` is {v}; it must be a densify_up_axis value (0..=6)"
            )))
        }
    };
    let shading = match o.shading {
        0 => Shading::Smooth,
        1 => Shading::Flat,
        v => {
            return Err(Failure::arg(format!(
                "`shading` is {v}; it must be 0 (smooth) or 1 (flat)"
            )))
        }
    };
    if !(1..=4).contains(&o.samples) {
        return Err(Failure::arg(format!(
            "`samples` is {}; it must be 1 to 4",
            o.samples
        )));
    }
    let opts = RenderOptions {
        width: o.width,
        height: o.height,
        view,
        up,
        shading,
        wireframe: o.wireframe != 0,
        background: if o.transparent != 0 {
            Background::Transparent
        } else {
            Background::default()
        },
        samples: o.samples,
        ..RenderOptions::default()
    };
    opts.check()?;
    Ok(opts)
}

/// Bytes of the RGBA buffer `densify_render_rgba` fills for `options` (NULL: the
/// defaults): `width * height * 4`.
///
/// # Safety
/// `options` must be NULL or readable for `options->size` bytes; `bytes` NULL or
/// writable.
#[no_mangle]
pub unsafe extern "C" fn densify_render_buffer_size(
    options: *const densify_render_options,
    bytes: *mut usize,
) -> densify_status {
    guard("densify_render_buffer_size", || {
        ffi::check_out(bytes, "bytes")?;
        // SAFETY: NULL or readable per the contract.
        let o = unsafe { ffi::read_versioned(options, "options") }?;
        let opts = to_options(&o)?;
        let n = opts.width as usize * opts.height as usize * 4;
        // SAFETY: checked non-NULL, writable per the contract.
        unsafe { ffi::write_out(bytes, n) };
        Ok(())
    })
}

/// Renders `mesh` (software rasteriser: clay material, three-point light, coverage
/// anti-aliasing; framed automatically) into `pixels`: `width * height` pixels of 4
/// bytes R, G, B, A (sRGB, straight alpha), rows from the top, no padding.
/// `pixels_size` is the buffer's size in bytes and must be at least
/// `densify_render_buffer_size`'s answer; nothing is written on failure. `options`
/// may be NULL for the defaults (256 x 256, front view). The same mesh and options
/// give the same bytes on every call.
///
/// # Safety
/// `mesh` must be NULL or live; `options` NULL or readable for `options->size`
/// bytes; `pixels` NULL or writable for `pixels_size` bytes.
#[no_mangle]
pub unsafe extern "C" fn densify_render_rgba(
    mesh: *const densify_mesh,
    options: *const densify_render_options,
    pixels: *mut u8,
    pixels_size: usize,
) -> densify_status {
    guard("densify_render_rgba", || {
        // SAFETY: NULL or live per the contract.
        let m = &unsafe { ffi::borrow(mesh, "mesh") }?.mesh;
        ffi::check_out(pixels, "pixels")?;
        // SAFETY: NULL or readable per the contract.
        let o = unsafe { ffi::read_versioned(options, "options") }?;
        let opts = to_options(&o)?;
        let need = opts.width as usize * opts.height as usize * 4;
        if pixels_size < need {
            return Err(Failure::arg(format!(
                "`pixels_size` is {pixels_size} bytes; a {}x{} image needs {need}",
                opts.width, opts.height
            )));
        }
        let img = render::render(m, &opts, &Overlays::default())?;
        // SAFETY: checked non-NULL; the contract makes `pixels_size` >= `need` bytes
        // writable.
        unsafe { ffi::write_bytes(pixels, pixels_size, &img.pixels, "pixels") }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enum_values_map_to_the_library_and_bad_ones_are_refused() {
        let mut o = densify_render_options::default_value();
        o.up = 6;
        assert_eq!(to_options(&o).unwrap().up, Some(Up::parse("-z").unwrap()));
        o.up = 2;
        assert_eq!(to_options(&o).unwrap().up, Some(Up::Y));
        o.up = 7;
        assert!(to_options(&o).is_err());
        o.up = 0;
        o.view = 5;
        assert!(to_options(&o).is_err());
        o.view = 4;
        o.elevation = 91.0;
        assert!(to_options(&o).is_err());
        o.elevation = 0.0;
        o.samples = 0;
        assert!(to_options(&o).is_err());
        o.samples = 2;
        o.width = 0;
        assert!(to_options(&o).is_err());
    }
}
