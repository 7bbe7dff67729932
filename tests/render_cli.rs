//! `densify render` and `densify lod --preview` as a user runs them.

use densify::render::Image;
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("densify-rendercli-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn densify(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_densify"))
        .args(args)
        .output()
        .unwrap()
}

fn png(path: &Path) -> Image {
    Image::from_png(&std::fs::read(path).unwrap(), path).unwrap()
}

fn data(name: &str) -> String {
    format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// An icosphere written as OBJ (a closed mesh with enough faces for an LOD set).
fn sphere_obj(path: &Path, level: u32) {
    let m = densify::mesh::shapes::icosphere(level, 1.0);
    densify::mesh::io::write(path, &m).unwrap();
}

#[test]
fn renders_a_mesh_at_the_requested_size_and_views() {
    let d = tmpdir("mesh");
    let out = d.join("p.png");
    let o = densify(&[
        "render",
        &data("good/pyramid.obj"),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "90x60",
        "--view",
        "iso",
        "--wireframe",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = png(&out);
    assert_eq!((img.width, img.height), (90, 60));
    // An orbit given by angles and another format of the same pyramid.
    let out2 = d.join("q.png");
    let o = densify(&[
        "render",
        &data("good/pyramid.glb"),
        "-o",
        out2.to_str().unwrap(),
        "--size",
        "90x60",
        "--azimuth",
        "-30",
        "--elevation",
        "-10",
        "--shading",
        "flat",
        "--background",
        "transparent",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let img = png(&out2);
    assert_eq!(img.pixel(0, 0)[3], 0, "transparent corner");
    assert!(img.pixels.chunks_exact(4).any(|p| p[3] == 255));
}

#[test]
fn bad_views_sizes_and_inputs_are_clear_errors_and_write_nothing() {
    let d = tmpdir("bad");
    let out = d.join("x.png");
    let mesh = data("good/pyramid.obj");
    let cases: &[(&[&str], &str)] = &[
        (&["--size", "0x100"], "WIDTHxHEIGHT"),
        (&["--size", "big"], "WIDTHxHEIGHT"),
        (&["--size", "100000x10"], "WIDTHxHEIGHT"),
        (&["--view", "diagonal"], "front, side, top or iso"),
        (&["--elevation", "95"], "elevation"),
        (&["--azimuth", "nan"], "azimuth"),
        (&["--up", "w"], "up axis"),
        (&["--samples", "7"], "samples"),
        (&["--shading", "toon"], "shading"),
        (&["--background", "plaid"], "background"),
    ];
    for (extra, msg) in cases {
        let mut args = vec!["render", mesh.as_str(), "-o", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = densify(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {err}");
        assert!(err.contains(msg), "{extra:?}: {err}");
        assert!(!out.exists(), "{extra:?} wrote a file");
    }
    // Conflicting flags are usage errors.
    let o = densify(&[
        "render",
        &mesh,
        "-o",
        out.to_str().unwrap(),
        "--view",
        "top",
        "--azimuth",
        "10",
    ]);
    assert_eq!(o.status.code(), Some(2));
    // A file that is no mesh, a folder without a manifest.
    let junk = d.join("junk.obj");
    std::fs::write(&junk, "v 0 0 0\nf 1 2 3\n").unwrap();
    let o = densify(&[
        "render",
        junk.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = densify(&[
        "render",
        empty.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1));
    assert!(err.contains("no LOD manifest"), "{err}");
    assert!(!out.exists());
}

#[test]
fn lod_preview_and_the_sheet_of_a_set_with_points_and_heat() {
    let d = tmpdir("lod");
    let mesh = d.join("ball.obj");
    sphere_obj(&mesh, 5); // 20480 faces
    let out = d.join("out");
    let o = densify(&[
        "lod",
        mesh.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--faces",
        "6000,3000,1500",
        "--nodes",
        "200",
        "--metro-samples",
        "20000",
        "--preview",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let preview = png(&out.join("ball_preview.png"));
    assert_eq!((preview.width, preview.height), (3 * 480, 540));
    let m: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("ball.lod.json")).unwrap()).unwrap();
    let files: Vec<&str> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert!(files.contains(&"ball_preview.png"), "{files:?}");

    // The set read back through its manifest: a sheet of the three levels, the same
    // picture as the preview for the same size.
    let sheet = d.join("sheet.png");
    let o = densify(&[
        "render",
        out.to_str().unwrap(),
        "-o",
        sheet.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(png(&sheet), preview);

    // Interest points with the frozen rings tinted, and the heat map of every level.
    let points = d.join("points.json");
    let o = densify(&[
        "detect",
        mesh.to_str().unwrap(),
        "--nodes",
        "200",
        "-o",
        points.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let marked = d.join("marked.png");
    let o = densify(&[
        "render",
        out.join("ball.lod.json").to_str().unwrap(),
        "-o",
        marked.to_str().unwrap(),
        "--points",
        points.to_str().unwrap(),
        "--nodes",
        "--size",
        "600x240",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(png(&marked).width, 600);
    let heat = d.join("heat.png");
    let o = densify(&[
        "render",
        out.to_str().unwrap(),
        "-o",
        heat.to_str().unwrap(),
        "--heat",
        mesh.to_str().unwrap(),
        "--size",
        "600x240",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let h = png(&heat);
    let plain = d.join("plain.png");
    let o = densify(&[
        "render",
        out.to_str().unwrap(),
        "-o",
        plain.to_str().unwrap(),
        "--size",
        "600x240",
    ]);
    assert!(o.status.success());
    assert_ne!(h, png(&plain));
    // The GLB holds all levels: rendering the file draws LOD0 alone and says so.
    let glb = d.join("glb.png");
    let o = densify(&[
        "render",
        out.join("ball.glb").to_str().unwrap(),
        "-o",
        glb.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("drawing LOD0"));

    // One simplified mesh against the original, with the scale given.
    let coarse = d.join("coarse.obj");
    let o = densify(&[
        "simplify",
        mesh.to_str().unwrap(),
        "--faces",
        "800",
        "-o",
        coarse.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let one = d.join("one.png");
    let o = densify(&[
        "render",
        coarse.to_str().unwrap(),
        "-o",
        one.to_str().unwrap(),
        "--heat",
        mesh.to_str().unwrap(),
        "--heat-max",
        "0.5",
        "--size",
        "200x150",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(png(&one).height, 150);
}
