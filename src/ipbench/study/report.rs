//! The study's ranking and its Markdown report with figures.
//!
//! Every statement of the report is computed from the numbers: per measure the
//! detectors are ranked (lower is better for every measure ranked: errors, error
//! ratios, FNE, FPE, WME), and the neural gas's place in each ranking is stated.

use super::plot::{self, Series};
use super::{DetectorSummary, StudyReport, PLAIN, RADII, RINGS};
use crate::mesh::io::write_atomic;
use crate::Result;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// The detectors ordered on one measure, best (lowest) first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ranking {
    /// What is ranked.
    pub measure: String,
    /// `(detector, value)`, best first; detectors without a value are left out.
    pub order: Vec<(String, f64)>,
}

impl Ranking {
    /// 1-based rank of `detector`, if it has a value.
    pub fn rank(&self, detector: &str) -> Option<usize> {
        self.order
            .iter()
            .position(|d| d.0 == detector)
            .map(|i| i + 1)
    }
}

/// Index of r = 0.05 in [`RADII`].
const R05: usize = 1;

/// The measures the report ranks, each as (name, value of a summary).
type Measure = (String, Box<dyn Fn(&DetectorSummary) -> Option<f64>>);

fn measures(report: &StudyReport) -> Vec<Measure> {
    let mut m: Vec<Measure> = vec![(
        "error over the levels (freeze, paper's rings)".into(),
        Box::new(|s: &DetectorSummary| s.mean_error),
    )];
    for n in RINGS {
        m.push((
            format!("error at ring {n}"),
            Box::new(move |s: &DetectorSummary| s.rings.iter().find(|r| r.0 == n).map(|r| r.1)),
        ));
    }
    m.push((
        "ROI error ÷ plain (freeze)".into(),
        Box::new(|s: &DetectorSummary| s.roi_freeze.as_ref().map(|r| r.roi_ratio)),
    ));
    m.push((
        "global error ÷ plain (freeze)".into(),
        Box::new(|s: &DetectorSummary| s.roi_freeze.as_ref().map(|r| r.global_ratio)),
    ));
    if report.default_preserve != crate::lod::builder::Preserve::Freeze {
        let mode = report.default_preserve.name();
        m.push((
            format!("ROI error ÷ plain (default: {mode})"),
            Box::new(|s: &DetectorSummary| s.roi_default.as_ref().map(|r| r.roi_ratio)),
        ));
        m.push((
            format!("global error ÷ plain (default: {mode})"),
            Box::new(|s: &DetectorSummary| s.roi_default.as_ref().map(|r| r.global_ratio)),
        ));
    }
    let at = |v: &Vec<f64>| v.get(R05).copied();
    m.push((
        format!("FNE at r = {}", RADII[R05]),
        Box::new(move |s: &DetectorSummary| at(&s.fne)),
    ));
    m.push((
        format!("FPE at r = {}", RADII[R05]),
        Box::new(move |s: &DetectorSummary| at(&s.fpe)),
    ));
    m.push((
        format!("WME at r = {}", RADII[R05]),
        Box::new(move |s: &DetectorSummary| at(&s.wme)),
    ));
    m
}

/// The detectors (plain simplification not among them) ranked on every measure.
pub fn rankings(report: &StudyReport) -> Vec<Ranking> {
    let detectors: Vec<&DetectorSummary> = report
        .summaries
        .iter()
        .filter(|s| s.detector != PLAIN)
        .collect();
    measures(report)
        .into_iter()
        .map(|(measure, f)| {
            let mut order: Vec<(String, f64)> = detectors
                .iter()
                .filter_map(|s| {
                    f(s).filter(|v| v.is_finite())
                        .map(|v| (s.detector.clone(), v))
                })
                .collect();
            order.sort_by(|a, b| a.1.total_cmp(&b.1).then_with(|| a.0.cmp(&b.0)));
            Ranking { measure, order }
        })
        .collect()
}

fn opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.filter(|v| v.is_finite())
        .map(f)
        .unwrap_or_else(|| "–".into())
}

fn pct(v: f64) -> String {
    format!("{:.4}", 100.0 * v)
}

/// Where the neural gas stands, one sentence per group of rankings.
fn verdict(rankings: &[Ranking], who: &str) -> String {
    let mut best = Vec::new();
    let mut upper = Vec::new();
    let mut lower = Vec::new();
    for r in rankings {
        let Some(k) = r.rank(who) else { continue };
        let n = r.order.len();
        let entry = format!("{} ({k} of {n})", r.measure);
        if k == 1 {
            best.push(entry);
        } else if 2 * k <= n + 1 {
            upper.push(entry);
        } else {
            lower.push(entry);
        }
    }
    let list = |v: &[String]| {
        if v.is_empty() {
            "none".to_string()
        } else {
            v.join("; ")
        }
    };
    format!(
        "- **{who} wins** (best of the detectors) on: {}.\n- **{who} is in the better half** on: {}.\n- **{who} loses** (worse half) on: {}.\n",
        list(&best),
        list(&upper),
        list(&lower)
    )
}

/// The Markdown report; figures are referenced by the file names [`write()`] uses.
pub fn markdown(report: &StudyReport) -> String {
    let o = &report.options;
    let rankings = rankings(report);
    let models: std::collections::BTreeSet<&str> =
        report.rows.iter().map(|r| r.model.as_str()).collect();
    let mut s = String::new();
    let _ = writeln!(s, "# Detector study\n");
    let _ = writeln!(
        s,
        "{} models, detectors {} and plain quadric simplification ({PLAIN}). Metro: forward \
         mean error (original → simplified) relative to the bounding-box diagonal, {} \
         area-uniform stratified samples per direction and level. Levels {} faces (those \
         below each model's face count), frozen with the paper's ring rule (1 below 3500 \
         faces, 2 up to 5500, 3 above; lowered where the frozen set would exceed half the \
         level's budget). Ring sweep at 15000 faces, or half the faces on smaller meshes. \
         Error where people look: ground truth {:?}, σ index {}, at least {} subjects, ROI \
         radius {} of the diagonal; the product's default mode is `{}`. Wall time {:.0} s.\n",
        models.len(),
        report.detectors.join(", "),
        o.samples,
        super::LEVELS
            .iter()
            .rev()
            .map(|l| l.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        o.dataset,
        o.sigma_index,
        o.min_subjects,
        o.roi_radius,
        report.default_preserve.name(),
        report.seconds
    );
    if !report.without_ground_truth.is_empty() {
        let _ = writeln!(
            s,
            "Without ground truth at these settings (no ROI, no scores): {}.\n",
            report.without_ground_truth.join(", ")
        );
    }
    let failed: Vec<String> = report
        .rows
        .iter()
        .filter(|r| r.failed.is_some())
        .map(|r| format!("{} on {}", r.detector, r.model))
        .collect();
    if !failed.is_empty() {
        let _ = writeln!(s, "Detections that failed: {}.\n", failed.join(", "));
    }
    // The summary table.
    let _ = writeln!(s, "## Summary\n");
    let _ = writeln!(
        s,
        "Errors in % of the diagonal; ratios are geometric means over all levels of all \
         models with ground truth. *Rings lowered*: levels whose ring the builder lowered \
         because the frozen set would take over half the budget. The ring columns are the \
         sweep at one face count; a ring lowered there (models per ring: {}) repeats a \
         smaller ring's error.\n",
        report
            .summaries
            .iter()
            .filter(|d| d.detector != PLAIN)
            .map(|d| format!(
                "{} {}",
                d.detector,
                d.rings_lowered
                    .iter()
                    .map(|r| r.1.to_string())
                    .collect::<Vec<_>>()
                    .join("/")
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = write!(
        s,
        "| detector | models | error over levels | rings lowered | points |"
    );
    for n in RINGS {
        let _ = write!(s, " ring {n} |");
    }
    let _ = writeln!(
        s,
        " ROI ÷ plain freeze | global ÷ plain freeze | ROI ÷ plain default ({d}) | global ÷ plain default ({d}) | FNE .05 | FPE .05 | WME .05 |",
        d = report.default_preserve.name()
    );
    let _ = writeln!(s, "|{}", "---|".repeat(9 + RINGS.len() + 3));
    for d in &report.summaries {
        let ring = |n: usize| {
            let r = d
                .rings
                .iter()
                .find(|r| r.0 == n || (d.detector == PLAIN && r.0 == 0));
            opt(r.map(|r| r.1), pct)
        };
        let _ = write!(
            s,
            "| {} | {} | {} | {} of {} | {:.1} |",
            d.detector,
            d.models,
            opt(d.mean_error, pct),
            d.levels.1,
            d.levels.0,
            d.mean_points
        );
        for n in RINGS {
            let _ = write!(s, " {} |", ring(n));
        }
        let r3 = |v: Option<f64>| opt(v, |v| format!("{v:.3}"));
        let _ = writeln!(
            s,
            " {} | {} | {} | {} | {} | {} | {} |",
            r3(d.roi_freeze.as_ref().map(|r| r.roi_ratio)),
            r3(d.roi_freeze.as_ref().map(|r| r.global_ratio)),
            r3(d.roi_default.as_ref().map(|r| r.roi_ratio)),
            r3(d.roi_default.as_ref().map(|r| r.global_ratio)),
            r3(d.fne.get(R05).copied()),
            r3(d.fpe.get(R05).copied()),
            r3(d.wme.get(R05).copied())
        );
    }
    // Ranks.
    let _ = writeln!(s, "\n## Ranks (1 = lowest value = best)\n");
    let _ = write!(s, "| measure |");
    for d in &report.detectors {
        let _ = write!(s, " {d} |");
    }
    let _ = writeln!(s, "\n|{}", "---|".repeat(1 + report.detectors.len()));
    for r in &rankings {
        let _ = write!(s, "| {} |", r.measure);
        for d in &report.detectors {
            let _ = write!(
                s,
                " {} |",
                r.rank(d).map_or("–".to_string(), |k| k.to_string())
            );
        }
        let _ = writeln!(s);
    }
    if report.detectors.iter().any(|d| d == "ng") {
        let _ = writeln!(s, "\n## Where the neural gas wins and loses\n");
        s.push_str(&verdict(&rankings, "ng"));
        let plain = report.summaries.iter().find(|d| d.detector == PLAIN);
        let ng = report.summaries.iter().find(|d| d.detector == "ng");
        if let (Some(p), Some(n)) = (plain, ng) {
            if let (Some(a), Some(b)) = (n.mean_error, p.mean_error) {
                let _ = writeln!(
                    s,
                    "- Against plain simplification, ng's error over the levels is {:.3} × plain's.",
                    a / b
                );
            }
            let default = format!("default mode, {}", report.default_preserve.name());
            let mut modes = vec![("freeze", &n.roi_freeze)];
            if report.default_preserve != crate::lod::builder::Preserve::Freeze {
                modes.push((default.as_str(), &n.roi_default));
            }
            for (mode, r) in modes {
                if let Some(r) = r {
                    let _ = writeln!(
                        s,
                        "- Where people look ({mode}): ng's error is {:.3} × plain's ({}), globally {:.3} ×; {} of {} levels are worse than plain there.",
                        r.roi_ratio,
                        if r.roi_ratio < 1.0 { "better" } else { "worse" },
                        r.global_ratio,
                        r.levels_worse,
                        r.levels
                    );
                }
            }
        }
    }
    let _ = writeln!(s, "\n## Figures\n");
    for (file, caption) in FIGURES {
        let _ = writeln!(s, "![{caption}]({file})\n\n*{caption}*\n");
    }
    s
}

/// The figure files and their captions.
pub const FIGURES: [(&str, &str); 5] = [
    (
        "fig-error.svg",
        "(a) Mean error over the levels, per detector, and plain simplification (ss)",
    ),
    ("fig-points.svg", "(b) Mean number of interest points"),
    (
        "fig-rings.svg",
        "(c) Error against the ring size at the ring-sweep face count",
    ),
    (
        "fig-roi.svg",
        "(d) Error where people look ÷ plain simplification's (geometric means)",
    ),
    (
        "fig-benchmark.svg",
        "(e) FNE, FPE and WME at r = 0.05 against the human ground truth",
    ),
];

/// The five figures' SVG text, in [`FIGURES`] order.
pub fn figures(report: &StudyReport) -> Result<Vec<String>> {
    let dets: Vec<&DetectorSummary> = report
        .summaries
        .iter()
        .filter(|s| s.detector != PLAIN)
        .collect();
    let names: Vec<String> = dets.iter().map(|d| d.detector.clone()).collect();
    let plain = report.summaries.iter().find(|s| s.detector == PLAIN);
    let pct = |v: Option<f64>| v.map(|v| 100.0 * v);
    // (a) with the plain row as its own bar.
    let mut a_names = vec![PLAIN.to_string()];
    a_names.extend(names.iter().cloned());
    let a_vals: Vec<Option<f64>> = plain
        .into_iter()
        .chain(dets.iter().copied())
        .map(|d| pct(d.mean_error))
        .collect();
    let a = plot::bars(
        "Mean error over 1500-15000 faces",
        "forward mean error, % of diagonal",
        &a_names,
        &[("error".into(), a_vals)],
        None,
    )?;
    let b = plot::bars(
        "Interest points",
        "points per model (mean)",
        &names,
        &[(
            "points".into(),
            dets.iter().map(|d| Some(d.mean_points)).collect(),
        )],
        None,
    )?;
    let mut ring_series: Vec<Series> = dets
        .iter()
        .map(|d| {
            (
                d.detector.clone(),
                RINGS
                    .iter()
                    .map(|&n| pct(d.rings.iter().find(|r| r.0 == n).map(|r| r.1)))
                    .collect(),
            )
        })
        .collect();
    let avg: Vec<Option<f64>> = (0..RINGS.len())
        .map(|i| {
            let v: Vec<f64> = ring_series.iter().filter_map(|s| s.1[i]).collect();
            (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
        })
        .collect();
    if let Some(p) = plain {
        let v = pct(p.rings.first().map(|r| r.1));
        ring_series.push((format!("{PLAIN} (plain)"), vec![v; RINGS.len()]));
    }
    ring_series.push(("mean of detectors".into(), avg));
    let c = plot::lines(
        "Error against ring size",
        "ring size n",
        "forward mean error, % of diagonal",
        &RINGS,
        &ring_series,
    )?;
    let ratio = |f: &dyn Fn(&DetectorSummary) -> Option<f64>| -> Vec<Option<f64>> {
        dets.iter().map(|d| f(d)).collect()
    };
    let mode = report.default_preserve.name();
    let mut roi_series: Vec<Series> = vec![
        (
            "ROI, freeze".into(),
            ratio(&|d| d.roi_freeze.as_ref().map(|r| r.roi_ratio)),
        ),
        (
            "global, freeze".into(),
            ratio(&|d| d.roi_freeze.as_ref().map(|r| r.global_ratio)),
        ),
    ];
    if report.default_preserve != crate::lod::builder::Preserve::Freeze {
        roi_series.push((
            format!("ROI, {mode}"),
            ratio(&|d| d.roi_default.as_ref().map(|r| r.roi_ratio)),
        ));
        roi_series.push((
            format!("global, {mode}"),
            ratio(&|d| d.roi_default.as_ref().map(|r| r.global_ratio)),
        ));
    }
    let d = plot::bars(
        "Error where people look, relative to plain simplification",
        "error ÷ plain (geometric mean)",
        &names,
        &roi_series,
        Some(("plain = 1", 1.0)),
    )?;
    let at = |v: &Vec<f64>| v.get(R05).copied();
    let e = plot::bars(
        "Benchmark errors at r = 0.05",
        "error (mean over models)",
        &names,
        &[
            ("FNE".into(), dets.iter().map(|d| at(&d.fne)).collect()),
            ("FPE".into(), dets.iter().map(|d| at(&d.fpe)).collect()),
            ("WME".into(), dets.iter().map(|d| at(&d.wme)).collect()),
        ],
        None,
    )?;
    Ok(vec![a, b, c, d, e])
}

/// Writes `study.json`, `study.md` and the figures into `dir` (created if needed),
/// each file atomically.
pub fn write(report: &StudyReport, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| crate::Error::Io {
        path: dir.to_path_buf(),
        source: e,
    })?;
    let figures = figures(report)?;
    let json = serde_json::to_string_pretty(report).expect("JSON of plain values");
    write_atomic(&dir.join("study.json"), json.as_bytes())?;
    for ((file, _), svg) in FIGURES.iter().zip(&figures) {
        write_atomic(&dir.join(file), svg.as_bytes())?;
    }
    write_atomic(&dir.join("study.md"), markdown(report).as_bytes())
}
