//! The study's figures as SVG text (plotters' SVG backend): grouped bars per detector
//! and lines over the ring size. Missing values (`None`) are left out.

use crate::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

const SIZE: (u32, u32) = (760, 420);
/// Matplotlib's "tab10" colours.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of series `s`; the last of more than ten is black.
fn colour(s: usize) -> RGBColor {
    PALETTE.get(s).copied().unwrap_or(BLACK)
}

/// A named series of values, one per category (bars) or x value (lines).
pub type Series = (String, Vec<Option<f64>>);

fn fail(title: &str) -> impl Fn(String) -> Error + '_ {
    move |e| Error::input(format!("drawing the figure {title:?}: {e}"))
}

/// Tick labels with enough decimals for the axis' top value.
fn tick(top: f64) -> impl Fn(&f64) -> String {
    let decimals = if top > 0.0 {
        (2 - top.log10().floor() as i32).clamp(0, 8) as usize
    } else {
        2
    };
    move |v| format!("{v:.decimals$}")
}

fn top_of(series: &[Series], extra: Option<f64>) -> f64 {
    let m = series
        .iter()
        .flat_map(|s| s.1.iter().flatten())
        .copied()
        .chain(extra)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max);
    if m > 0.0 {
        m * 1.12
    } else {
        1.0
    }
}

/// Legend entries from `(x, y)` on, in a row (`across`) or a column; lines draw a
/// stroke, bars a box.
fn legend(
    root: &DrawingArea<SVGBackend, Shift>,
    (x, y): (i32, i32),
    names: &[&str],
    across: bool,
    line: bool,
) -> Result<()> {
    let fail = |e: DrawingAreaErrorKind<_>| Error::input(format!("drawing a legend: {e}"));
    for (k, name) in names.iter().enumerate() {
        let (x, y) = if across {
            (x + 130 * k as i32, y)
        } else {
            (x, y + 18 * k as i32)
        };
        let c = if line && k + 1 == names.len() && names.len() > PALETTE.len() {
            BLACK
        } else {
            colour(k)
        };
        if line {
            root.draw(&PathElement::new(
                vec![(x, y + 6), (x + 16, y + 6)],
                c.stroke_width(2),
            ))
            .map_err(fail)?;
        } else {
            root.draw(&Rectangle::new([(x, y), (x + 14, y + 12)], c.filled()))
                .map_err(fail)?;
        }
        root.draw(&Text::new(
            name.to_string(),
            (x + 22, y),
            ("sans-serif", 13),
        ))
        .map_err(fail)?;
    }
    Ok(())
}

/// Grouped bars: one group per category, one bar per series; `reference` draws a
/// dashed horizontal line (e.g. plain simplification, or a ratio of 1).
pub fn bars(
    title: &str,
    y_desc: &str,
    categories: &[String],
    series: &[Series],
    reference: Option<(&str, f64)>,
) -> Result<String> {
    let mut svg = String::new();
    {
        let err = |e: &dyn std::fmt::Display| fail(title)(e.to_string());
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let top = top_of(series, reference.map(|r| r.1));
        let n = categories.len().max(1) as i32;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .margin_top(if series.len() > 1 { 40 } else { 12 })
            .x_label_area_size(36)
            .y_label_area_size(70)
            .build_cartesian_2d((0..n - 1).into_segmented(), 0.0..top)
            .map_err(|e| err(&e))?;
        let cats = categories.to_vec();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(categories.len().max(1))
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) => cats.get(*i as usize).cloned().unwrap_or_default(),
                _ => String::new(),
            })
            .y_desc(y_desc)
            .y_label_formatter(&tick(top))
            .draw()
            .map_err(|e| err(&e))?;
        let k = series.len().max(1) as f64;
        for (s, (_, values)) in series.iter().enumerate() {
            let colour = colour(s);
            for (i, v) in values.iter().enumerate() {
                let Some(v) = v.filter(|v| v.is_finite()) else {
                    continue;
                };
                // Pixel columns of the category, split among the series.
                let x0 = chart.backend_coord(&(SegmentValue::Exact(i as i32), 0.0)).0;
                let x1 = chart
                    .backend_coord(&(SegmentValue::Exact(i as i32 + 1), 0.0))
                    .0;
                let w = (x1 - x0) as f64;
                let a = x0 + (w * (0.1 + 0.8 * s as f64 / k)) as i32;
                let b = x0 + (w * (0.1 + 0.8 * (s + 1) as f64 / k)) as i32 - 1;
                let y0 = chart.backend_coord(&(SegmentValue::Exact(i as i32), 0.0)).1;
                let y1 = chart.backend_coord(&(SegmentValue::Exact(i as i32), v)).1;
                root.draw(&Rectangle::new([(a, y1), (b.max(a), y0)], colour.filled()))
                    .map_err(|e| err(&e))?;
            }
        }
        if let Some((name, y)) = reference {
            let (x0, py) = chart.backend_coord(&(SegmentValue::Exact(0), y));
            let x1 = chart.plotting_area().get_pixel_range().0.end;
            for a in (x0..x1).step_by(10) {
                root.draw(&PathElement::new(
                    vec![(a, py), ((a + 6).min(x1), py)],
                    BLACK.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
            }
            root.draw(&Text::new(
                name.to_string(),
                (x1 - 7 * name.chars().count() as i32, py - 16),
                ("sans-serif", 12),
            ))
            .map_err(|e| err(&e))?;
        }
        if series.len() > 1 {
            let names: Vec<&str> = series.iter().map(|s| s.0.as_str()).collect();
            legend(&root, (90, 12), &names, true, false)?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// Lines over integer x values, one per series, with dots at the values.
pub fn lines(
    title: &str,
    x_desc: &str,
    y_desc: &str,
    xs: &[usize],
    series: &[Series],
) -> Result<String> {
    let mut svg = String::new();
    {
        let err = |e: &dyn std::fmt::Display| fail(title)(e.to_string());
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let top = top_of(series, None);
        let lo = xs.iter().copied().min().unwrap_or(0) as i32;
        let hi = (xs.iter().copied().max().unwrap_or(1) as i32).max(lo + 1);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(12)
            .margin_right(130)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_labels(xs.len().max(2))
            .x_desc(x_desc)
            .y_desc(y_desc)
            .y_label_formatter(&tick(top))
            .draw()
            .map_err(|e| err(&e))?;
        let many = series.len() > PALETTE.len();
        for (s, (_, values)) in series.iter().enumerate() {
            let colour = if many && s + 1 == series.len() {
                BLACK
            } else {
                colour(s)
            };
            let pts: Vec<(i32, f64)> = xs
                .iter()
                .zip(values)
                .filter_map(|(&x, v)| v.filter(|v| v.is_finite()).map(|v| (x as i32, v)))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(|e| err(&e))?;
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(|e| err(&e))?;
        }
        let x = chart.plotting_area().get_pixel_range().0.end + 12;
        let names: Vec<&str> = series.iter().map(|s| s.0.as_str()).collect();
        legend(&root, (x, 50), &names, false, true)?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}
