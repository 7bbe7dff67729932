use super::*;
use crate::mesh::shapes;

#[test]
fn levels_and_ring_sweep_counts_follow_the_face_count() {
    assert_eq!(levels_for(1280), Vec::<usize>::new());
    assert_eq!(levels_for(1501), vec![1500]);
    assert_eq!(levels_for(5120), vec![3500, 1500]);
    assert_eq!(levels_for(15000), vec![7500, 5500, 3500, 1500]);
    assert_eq!(levels_for(40000), LEVELS.to_vec());
    assert_eq!(ring_faces_for(40000), 15000);
    assert_eq!(ring_faces_for(15002), 15000);
    assert_eq!(ring_faces_for(15000), 7500);
    assert_eq!(ring_faces_for(1280), 640);
}

#[test]
fn detector_selection_keeps_the_library_order_and_refuses_unknown_names() {
    assert_eq!(select_detectors(&[]).unwrap(), DETECTORS.to_vec());
    let pick = select_detectors(&["hks".into(), "ng".into()]).unwrap();
    assert_eq!(pick, vec!["ng".to_string(), "hks".to_string()]);
    let e = select_detectors(&["nope".into()]).unwrap_err().to_string();
    assert!(e.contains("nope") && e.contains("learned"), "{e}");
}

/// A benchmark folder with two generated models: `small` (1280 faces, below every
/// level) and `big` (5120 faces), each with ground truth at its extremities.
fn bench_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("densify-study-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("models")).unwrap();
    std::fs::create_dir_all(dir.join("ground_truth/B")).unwrap();
    for (name, level) in [("small", 3), ("big", 4)] {
        let (mesh, tips) = shapes::creature(level);
        crate::mesh::io::write(&dir.join(format!("models/{name}.off")), &mesh).unwrap();
        let gt: String = tips
            .iter()
            .map(|v| format!("2 {v} 10 : {v} {v}\n"))
            .collect();
        std::fs::write(dir.join(format!("ground_truth/B/{name}.txt")), gt).unwrap();
    }
    dir
}

#[test]
fn a_study_of_a_tiny_benchmark() {
    let dir = bench_dir("run");
    let cache = dir.join("cache");
    let options = StudyOptions {
        samples: 4000,
        cache: Some(cache.clone()),
        ..StudyOptions::default()
    };
    let report = run(&dir, &options, &|_| {}).unwrap();
    let mut all = vec![PLAIN.to_string()];
    all.extend(DETECTORS.iter().map(|d| d.to_string()));
    assert_eq!(report.detectors, DETECTORS.to_vec());
    assert!(report.without_ground_truth.is_empty());

    // One row per model and detector, plain simplification included.
    assert_eq!(report.rows.len(), 2 * all.len());
    for model in ["small", "big"] {
        for d in &all {
            let n = report
                .rows
                .iter()
                .filter(|r| r.model == model && &r.detector == d)
                .count();
            assert_eq!(n, 1, "{model} {d}");
        }
    }
    let ng_count = |model: &str| {
        report
            .rows
            .iter()
            .find(|r| r.model == model && r.detector == "ng")
            .unwrap()
            .points
    };
    for r in &report.rows {
        let big = r.model == "big";
        // Levels: only those below the face count.
        let want: Vec<usize> = if big { vec![3500, 1500] } else { Vec::new() };
        if r.failed.is_none() {
            assert_eq!(r.levels.iter().map(|l| l.faces).collect::<Vec<_>>(), want);
            assert_eq!(r.mean_error.is_some(), big, "{} {}", r.model, r.detector);
            if let Some(m) = r.mean_error {
                let avg = r.levels.iter().map(|l| l.error).sum::<f64>() / 2.0;
                assert!((m - avg).abs() <= 1e-15 * avg.max(1.0));
                assert!(m > 0.0 && m < 0.1);
            }
            assert_eq!(r.ring_faces, if big { 2560 } else { 640 });
            let rings: Vec<usize> = r.rings.iter().map(|l| l.ring_requested).collect();
            if r.detector == PLAIN {
                assert_eq!(rings, vec![0]);
            } else {
                assert_eq!(rings, RINGS.to_vec());
                assert!(r.rings.iter().all(|l| l.ring <= l.ring_requested));
                // The paper's ring rule: 2 at 3500 faces, 1 at 1500 (or lower).
                for l in &r.levels {
                    assert!(l.ring <= crate::lod::levels::paper_ring(l.faces));
                    assert_eq!(l.ring_requested, crate::lod::levels::paper_ring(l.faces));
                }
            }
            assert_eq!(r.roi_freeze.is_some(), big);
            assert!(r.scores.is_some() || r.detector == PLAIN);
        }
        if r.detector == PLAIN {
            assert_eq!(r.points, 0);
            // Plain against plain: exactly 1 at every level.
            if let Some(roi) = &r.roi_freeze {
                assert_eq!(roi.levels.len(), 2);
                for l in &roi.levels {
                    assert_eq!((l.roi_ratio, l.global_ratio), (1.0, 1.0));
                }
            }
            continue;
        }
        // Point counts: what the detector itself reports on the model.
        let mesh = crate::mesh::io::read(&dir.join(format!("models/{}.off", r.model))).unwrap();
        let spec = DetectorSpec::from_name(&r.detector, 0, ng_count(&r.model), None).unwrap();
        match spec.build().detect(&mesh) {
            Ok(d) => {
                assert_eq!(r.points, d.vertices.len(), "{} {}", r.model, r.detector);
                if let Some(roi) = &r.roi_freeze {
                    assert_eq!(roi.interest_points, d.vertices.len());
                }
                if let Some(s) = &r.scores {
                    assert_eq!(s.detected, d.vertices.len());
                    assert_eq!(s.radii, RADII.to_vec());
                    assert_eq!(s.ground_truth, 6);
                }
            }
            Err(_) => assert!(r.failed.is_some()),
        }
    }
    let ss = &report.summaries[0];
    assert_eq!(ss.detector, PLAIN);
    let s = ss.roi_freeze.as_ref().unwrap();
    assert_eq!((s.roi_ratio, s.global_ratio, s.levels_worse), (1.0, 1.0, 0));
    assert_eq!(
        report
            .summaries
            .iter()
            .map(|s| s.detector.clone())
            .collect::<Vec<_>>(),
        all
    );

    // JSON round trip.
    let json = serde_json::to_string(&report).unwrap();
    let back: StudyReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back, report);

    // A second run reads every detection from the cache and measures the same.
    let again = run(&dir, &options, &|_| {}).unwrap();
    for (a, b) in report.rows.iter().zip(&again.rows) {
        if a.detector != PLAIN && a.failed.is_none() {
            assert!(b.cached, "{} {}", b.model, b.detector);
        }
        let strip = |r: &Row| Row {
            cached: false,
            roi_freeze: r.roi_freeze.clone().map(|mut m| {
                m.seconds = 0.0;
                m
            }),
            roi_default: r.roi_default.clone().map(|mut m| {
                m.seconds = 0.0;
                m
            }),
            ..r.clone()
        };
        assert_eq!(strip(a), strip(b));
    }

    // The report names every detector and its figures exist.
    let out = dir.join("report");
    report::write(&report, &out).unwrap();
    let md = std::fs::read_to_string(out.join("study.md")).unwrap();
    for d in &all {
        assert!(
            md.contains(&format!("| {d} |")),
            "{d} missing from the report"
        );
    }
    assert!(md.contains("ng wins") && md.contains("ng loses"));
    for (file, _) in report::FIGURES {
        let svg = std::fs::read_to_string(out.join(file)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{file}"
        );
        assert!(md.contains(file));
    }
    let json = std::fs::read_to_string(out.join("study.json")).unwrap();
    assert_eq!(serde_json::from_str::<StudyReport>(&json).unwrap(), report);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rankings_order_detectors_and_leave_out_plain() {
    let dir = bench_dir("rank");
    let options = StudyOptions {
        samples: 2000,
        detectors: vec!["ng".into(), "random".into()],
        models: vec!["big".into()],
        ..StudyOptions::default()
    };
    let report = run(&dir, &options, &|_| {}).unwrap();
    assert_eq!(report.rows.len(), 3);
    let ranks = report::rankings(&report);
    for r in &ranks {
        assert!(r.order.iter().all(|(d, _)| d != PLAIN));
        assert!(
            r.order.windows(2).all(|w| w[0].1 <= w[1].1),
            "{}",
            r.measure
        );
    }
    let first = &ranks[0];
    let want = |d: &str| {
        report
            .summaries
            .iter()
            .find(|s| s.detector == d)
            .unwrap()
            .mean_error
    };
    assert_eq!(first.order.len(), 2);
    assert_eq!(Some(first.order[0].1), want(&first.order[0].0));
    assert!(run(
        &dir,
        &StudyOptions {
            models: vec!["missing".into()],
            ..options.clone()
        },
        &|_| {}
    )
    .is_err());
    for bad in [
        StudyOptions {
            samples: 0,
            ..options.clone()
        },
        StudyOptions {
            roi_radius: f64::NAN,
            ..options.clone()
        },
        StudyOptions {
            detectors: vec!["ng".into(), "nope".into()],
            ..options.clone()
        },
    ] {
        assert!(run(&dir, &bad, &|_| {}).is_err());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
