//! Contact sheets: several meshes (the levels of an LOD set) side by side, seen by
//! one camera framed on all of them, each with a caption underneath, and optionally
//! one colour bar for the whole sheet.
//!
//! Layout: up to five panels in one row, more in a near-square grid; each cell is the
//! picture and a caption strip below it. Panels are rendered on a transparent
//! background and composited onto the sheet's background, so a gradient runs across
//! the whole sheet.

use super::colour::ColourBar;
use super::image::Image;
use super::overlay::Overlays;
use super::text::{self, Align};
use super::{frame, ink_for, render, Background, RenderOptions};
use crate::{Error, Mesh, Result};

/// One panel of a sheet.
#[derive(Debug, Clone)]
pub struct Panel<'a> {
    /// The mesh.
    pub mesh: &'a Mesh,
    /// The caption under it.
    pub caption: String,
    /// Its overlays (a colour bar here is ignored: the sheet has one).
    pub overlays: Overlays,
}

/// Options of [`contact_sheet`].
#[derive(Debug, Clone, Default)]
pub struct SheetOptions {
    /// The rendering options; `width` × `height` is the whole sheet's size, and the
    /// camera (if given) is ignored: the sheet frames all panels together.
    pub render: RenderOptions,
    /// Panels per row; `None`: all in one row up to five, else a near-square grid.
    pub columns: Option<usize>,
    /// One colour bar for the sheet, at its right edge.
    pub colour_bar: Option<ColourBar>,
}

/// Caption of an LOD level: "LOD1 · 12000 faces · err 0.0312 %".
pub fn level_caption(level: usize, faces: usize, relative_error: f64) -> String {
    format!(
        "LOD{level} · {faces} faces · err {} %",
        super::colour::format_value(100.0 * relative_error)
    )
}

/// The contact sheet of an LOD set: `levels` finest first, each captioned with
/// [`level_caption`] from its face count and its relative Metro error (forward mean,
/// as the manifest's table). `opts.render.width`/`height` of 0 pick
/// [`default_size`].
pub fn lod_preview(
    levels: &[&Mesh],
    relative_errors: &[f64],
    opts: &SheetOptions,
) -> Result<Image> {
    if levels.len() != relative_errors.len() {
        return Err(Error::input(format!(
            "{} levels but {} errors",
            levels.len(),
            relative_errors.len()
        )));
    }
    let panels: Vec<Panel<'_>> = levels
        .iter()
        .zip(relative_errors)
        .enumerate()
        .map(|(i, (m, &e))| Panel {
            mesh: m,
            caption: level_caption(i, m.face_count(), e),
            overlays: Overlays::default(),
        })
        .collect();
    let mut opts = opts.clone();
    if opts.render.width == 0 || opts.render.height == 0 {
        let (w, h) = default_size(levels.len(), opts.columns);
        opts.render.width = w;
        opts.render.height = h;
    }
    if opts.render.up.is_none() {
        if let Some(first) = levels.first() {
            opts.render.up = Some(super::detect_up(first));
        }
    }
    contact_sheet(&panels, &opts)
}

/// Default sheet size for `n` panels: 480 × 540 pixels per cell.
pub fn default_size(n: usize, columns: Option<usize>) -> (u32, u32) {
    let (c, r) = grid(n, columns);
    ((480 * c) as u32, (540 * r) as u32)
}

fn grid(n: usize, columns: Option<usize>) -> (usize, usize) {
    let n = n.max(1);
    let c = columns
        .unwrap_or(if n <= 5 {
            n
        } else {
            (n as f64).sqrt().ceil() as usize
        })
        .clamp(1, n);
    (c, n.div_ceil(c))
}

/// Renders the panels into one image.
///
/// Errors: no panels, a cell smaller than 8 × 8 pixels, and whatever [`render`]
/// refuses for a panel.
pub fn contact_sheet(panels: &[Panel<'_>], opts: &SheetOptions) -> Result<Image> {
    if panels.is_empty() {
        return Err(Error::input("a contact sheet needs at least one panel"));
    }
    let ro = &opts.render;
    super::image::check_size(ro.width, ro.height)?;
    let (cols, rows) = grid(panels.len(), opts.columns);
    let bar_w = opts
        .colour_bar
        .as_ref()
        .map_or(0, |b| b.width_needed(ro.height));
    let cell_w = ro.width.saturating_sub(bar_w) / cols as u32;
    let cell_h = ro.height / rows as u32;
    let caption_h = ((cell_h as f32 * 0.1).clamp(24.0, 64.0)) as u32;
    let pic_h = cell_h.saturating_sub(caption_h);
    if cell_w < 8 || pic_h < 8 {
        return Err(Error::input(format!(
            "a {}x{} sheet is too small for {} panels ({cols} x {rows} cells of {cell_w}x{cell_h} pixels)",
            ro.width,
            ro.height,
            panels.len()
        )));
    }
    let cell_opts = RenderOptions {
        width: cell_w,
        height: pic_h,
        background: Background::Transparent,
        camera: None,
        ..ro.clone()
    };
    let meshes: Vec<&Mesh> = panels.iter().map(|p| p.mesh).collect();
    let camera = frame(&meshes, &cell_opts, 0)?;
    let cell_opts = RenderOptions {
        camera: Some(camera),
        ..cell_opts
    };
    let mut sheet = match ro.background {
        Background::Transparent => Image {
            width: ro.width,
            height: ro.height,
            pixels: vec![0; ro.width as usize * ro.height as usize * 4],
        },
        bg => {
            let mut img = Image::filled(ro.width, ro.height, [0.0; 3]);
            for y in 0..ro.height {
                if let Some(c) = super::resolve::background_at(bg, y, ro.height) {
                    img.fill_rect(0.0, y as f32, ro.width as f32, y as f32 + 1.0, c, 1.0);
                }
            }
            img
        }
    };
    let ink = ink_for(ro.background);
    let base_size = caption_h as f32 * 0.45;
    for (i, p) in panels.iter().enumerate() {
        // Shrink a caption that would not fit its cell.
        let w = text::width(&p.caption, base_size);
        let size = if w > 0.94 * cell_w as f32 {
            base_size * 0.94 * cell_w as f32 / w
        } else {
            base_size
        };
        let overlays = Overlays {
            colour_bar: None,
            ..p.overlays.clone()
        };
        let pic = render(p.mesh, &cell_opts, &overlays)?;
        let (cx, cy) = ((i % cols) as u32 * cell_w, (i / cols) as u32 * cell_h);
        sheet.composite(&pic, cx as i64, cy as i64);
        let base = cy as f32 + pic_h as f32 + caption_h as f32 * 0.5 + text::ascent(size) * 0.35;
        text::draw(
            &mut sheet,
            &p.caption,
            cx as f32 + cell_w as f32 / 2.0,
            base,
            size,
            ink,
            Align::Centre,
        );
    }
    if let Some(bar) = &opts.colour_bar {
        let x0 = ro.width.saturating_sub(bar_w) as f32;
        bar.draw(&mut sheet, x0, bar_w as f32, ink);
    }
    Ok(sheet)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_and_captions() {
        assert_eq!(grid(4, None), (4, 1));
        assert_eq!(grid(6, None), (3, 2));
        assert_eq!(grid(7, Some(2)), (2, 4));
        assert_eq!(grid(3, Some(10)), (3, 1));
        assert_eq!(
            level_caption(1, 12000, 0.000312),
            "LOD1 · 12000 faces · err 0.0312 %"
        );
    }

    #[test]
    fn sheet_of_two_spheres_has_two_panels_and_refuses_tiny_sizes() {
        let a = crate::mesh::shapes::icosphere(2, 1.0);
        let b = crate::mesh::shapes::icosphere(0, 1.0);
        let panels = [
            Panel {
                mesh: &a,
                caption: "fine".into(),
                overlays: Overlays::default(),
            },
            Panel {
                mesh: &b,
                caption: "coarse".into(),
                overlays: Overlays::default(),
            },
        ];
        let opts = SheetOptions {
            render: RenderOptions {
                width: 200,
                height: 120,
                samples: 2,
                ..RenderOptions::default()
            },
            ..SheetOptions::default()
        };
        let img = contact_sheet(&panels, &opts).unwrap();
        assert_eq!((img.width, img.height), (200, 120));
        // The centre of each cell's picture is clay, not background: both drawn.
        let bg = contact_sheet(
            &panels[..1],
            &SheetOptions {
                render: RenderOptions {
                    width: 100,
                    ..opts.render.clone()
                },
                ..opts.clone()
            },
        )
        .unwrap();
        assert_eq!(img.pixel(50, 50), bg.pixel(50, 50));
        assert_ne!(img.pixel(150, 50), img.pixel(100, 2));
        let tiny = SheetOptions {
            render: RenderOptions {
                width: 10,
                height: 10,
                ..RenderOptions::default()
            },
            ..SheetOptions::default()
        };
        assert!(contact_sheet(&panels, &tiny).is_err());
        assert!(contact_sheet(&[], &opts).is_err());
    }
}
