//! The renderer on tiny scenes: reference images (committed under
//! `tests/data/render/`, compared with a tolerance; `DENSIFY_BLESS=1 cargo test
//! --test render` rewrites them), the lit spot of a sphere where the lighting puts it,
//! determinism across thread counts, and clear errors for bad requests.

use densify::mesh::shapes::icosphere;
use densify::render::{
    self, colour::ColourBar, hex, shade::Lighting, ColourMap, FaceTint, Image, Overlays, PointSet,
    RenderOptions, ScalarField, Shading, SheetOptions, Up, View,
};
use densify::Mesh;
use std::path::PathBuf;

/// Largest per-channel difference that still counts as the same pixel.
const TOLERANCE: u8 = 6;
/// Largest fraction of pixels allowed to differ by more than that.
const MAX_DIFFERING: f64 = 0.01;

fn reference_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/render")
        .join(format!("{name}.png"))
}

/// Compares `img` with the reference image `name`, or rewrites it when
/// `DENSIFY_BLESS=1`.
fn check_reference(name: &str, img: &Image) {
    let path = reference_path(name);
    if std::env::var("DENSIFY_BLESS").is_ok_and(|v| v == "1") {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        img.write_png(&path).unwrap();
        return;
    }
    let bytes = std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `DENSIFY_BLESS=1 cargo test --test render` to create it",
            path.display()
        )
    });
    let want = Image::from_png(&bytes, &path).unwrap();
    assert_eq!(
        (img.width, img.height),
        (want.width, want.height),
        "{name}: size"
    );
    let mut differing = 0usize;
    let mut worst = 0u8;
    for (a, b) in img.pixels.chunks_exact(4).zip(want.pixels.chunks_exact(4)) {
        let d = a.iter().zip(b).map(|(x, y)| x.abs_diff(*y)).max().unwrap();
        worst = worst.max(d);
        if d > TOLERANCE {
            differing += 1;
        }
    }
    let frac = differing as f64 / (img.width * img.height) as f64;
    if frac > MAX_DIFFERING {
        let out = std::env::temp_dir().join(format!("densify-render-{name}.png"));
        img.write_png(&out).unwrap();
        panic!(
            "{name}: {:.2} % of the pixels differ by more than {TOLERANCE} (worst {worst}) from {}; this run's image is {}",
            100.0 * frac,
            path.display(),
            out.display()
        );
    }
}

/// The unit cube, faces counter-clockwise from outside.
fn cube() -> Mesh {
    let p = |x: f32, y: f32, z: f32| [x, y, z];
    let positions = vec![
        p(0.0, 0.0, 0.0),
        p(1.0, 0.0, 0.0),
        p(1.0, 1.0, 0.0),
        p(0.0, 1.0, 0.0),
        p(0.0, 0.0, 1.0),
        p(1.0, 0.0, 1.0),
        p(1.0, 1.0, 1.0),
        p(0.0, 1.0, 1.0),
    ];
    let quads = [
        [0, 3, 2, 1], // z = 0
        [4, 5, 6, 7], // z = 1
        [0, 1, 5, 4], // y = 0
        [3, 7, 6, 2], // y = 1
        [0, 4, 7, 3], // x = 0
        [1, 2, 6, 5], // x = 1
    ];
    let faces = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh::from_triangles(positions, faces)
}

fn tetrahedron() -> Mesh {
    Mesh::from_triangles(
        vec![
            [1.0, 1.0, 1.0],
            [-1.0, -1.0, 1.0],
            [-1.0, 1.0, -1.0],
            [1.0, -1.0, -1.0],
        ],
        vec![[0, 1, 3], [0, 2, 1], [0, 3, 2], [1, 2, 3]],
    )
}

fn small(w: u32, h: u32) -> RenderOptions {
    RenderOptions {
        width: w,
        height: h,
        up: Some(Up::Y),
        ..RenderOptions::default()
    }
}

#[test]
fn cube_flat_iso_matches_its_reference() {
    let opts = RenderOptions {
        view: View::Iso,
        shading: Shading::Flat,
        ..small(96, 96)
    };
    let img = render::render(&cube(), &opts, &Overlays::default()).unwrap();
    check_reference("cube_flat_iso", &img);
    // Flat shading: the three visible faces are three distinct, uniform tones.
    let centre_of = |x: u32, y: u32| img.pixel(x, y);
    let top = centre_of(48, 22);
    let left = centre_of(30, 58);
    let right = centre_of(66, 58);
    assert!(
        top != left && left != right && top != right,
        "{top:?} {left:?} {right:?}"
    );
    assert_eq!(centre_of(48, 20), centre_of(52, 24));
}

#[test]
fn tetrahedron_wireframe_matches_its_reference() {
    let opts = RenderOptions {
        view: View::Orbit {
            azimuth: 30.0,
            elevation: 20.0,
        },
        wireframe: true,
        ..small(96, 96)
    };
    let img = render::render(&tetrahedron(), &opts, &Overlays::default()).unwrap();
    check_reference("tetrahedron_wire", &img);
    let plain = render::render(
        &tetrahedron(),
        &RenderOptions {
            wireframe: false,
            ..opts
        },
        &Overlays::default(),
    )
    .unwrap();
    // The wire darkens some pixels and never lightens one.
    let mut darker = 0;
    for (a, b) in img.pixels.chunks_exact(4).zip(plain.pixels.chunks_exact(4)) {
        assert!(a[1] as u16 <= b[1] as u16 + 1);
        if a[1] as u16 + 15 < b[1] as u16 {
            darker += 1;
        }
    }
    assert!(darker > 100, "{darker} wire pixels");
}

/// Luminance of a pixel (sRGB bytes, good enough for a maximum).
fn luma(p: [u8; 4]) -> u32 {
    2126 * p[0] as u32 + 7152 * p[1] as u32 + 722 * p[2] as u32
}

#[test]
fn sphere_has_its_lit_spot_where_the_lights_put_it() {
    let mesh = icosphere(5, 1.0);
    let opts = small(128, 128);
    let img = render::render(&mesh, &opts, &Overlays::default()).unwrap();
    check_reference("sphere_smooth", &img);
    // On a transparent background only the sphere's own pixels are opaque.
    let img = render::render(
        &mesh,
        &RenderOptions {
            background: render::Background::Transparent,
            ..opts.clone()
        },
        &Overlays::default(),
    )
    .unwrap();
    // The brightest normal under the fixed lights, seen along the view axis.
    let lighting = Lighting::default();
    let albedo = render::shade::clay();
    let mut best = (0.0f32, [0.0f32; 3]);
    for i in 0..=400 {
        for j in 0..=400 {
            let (x, y) = (i as f32 / 200.0 - 1.0, j as f32 / 200.0 - 1.0);
            let z2 = 1.0 - x * x - y * y;
            if z2 <= 0.0 {
                continue;
            }
            let n = [x, y, z2.sqrt()];
            let c = lighting.shade(n, [0.0, 0.0, 1.0], albedo);
            let l = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
            if l > best.0 {
                best = (l, n);
            }
        }
    }
    // Where that normal is on the sphere, projected by the camera the render used.
    let cam = render::frame(&[&mesh], &opts, 0).unwrap();
    let n = best.1.map(f64::from);
    let world: [f64; 3] =
        std::array::from_fn(|k| cam.right[k] * n[0] + cam.up[k] * n[1] - cam.forward[k] * n[2]);
    let want = cam.project(world);
    let mut brightest = (0, (0, 0));
    for y in 0..img.height {
        for x in 0..img.width {
            let p = img.pixel(x, y);
            let l = luma(p);
            if p[3] == 255 && l > brightest.0 {
                brightest = (l, (x, y));
            }
        }
    }
    let (bx, by) = brightest.1;
    let d = ((bx as f64 + 0.5 - want[0]).powi(2) + (by as f64 + 0.5 - want[1]).powi(2)).sqrt();
    assert!(
        d < 6.0,
        "brightest pixel at ({bx}, {by}), lighting says ({:.1}, {:.1})",
        want[0],
        want[1]
    );
    // The key light is at the upper left: the spot is in that quadrant.
    assert!(bx < 64 && by < 64);
}

fn overlay_scene() -> (Mesh, Overlays) {
    let mesh = icosphere(3, 1.0);
    let heights: Vec<f32> = mesh.positions.iter().map(|p| p[1]).collect();
    let tint: Vec<bool> = mesh
        .faces
        .iter()
        .map(|f| f.iter().all(|&v| mesh.positions[v as usize][0] > 0.5))
        .collect();
    let points = vec![[0.0, 0.0, 1.0], [0.0, 0.0, -1.0], [-0.6, 0.6, 0.53]];
    let overlays = Overlays {
        fields: vec![ScalarField {
            values: heights,
            range: (-1.0, 1.0),
            map: ColourMap::heat(),
        }],
        face_tints: vec![FaceTint {
            faces: tint,
            colour: hex(0x3070e0),
            opacity: 0.7,
        }],
        points: vec![PointSet::interest(points)],
        colour_bar: Some(ColourBar {
            map: ColourMap::heat(),
            min: -1.0,
            max: 1.0,
            label: "height".into(),
        }),
    };
    (mesh, overlays)
}

#[test]
fn overlays_match_their_reference_and_hidden_points_are_not_drawn() {
    let (mesh, overlays) = overlay_scene();
    let opts = small(160, 120);
    let img = render::render(&mesh, &opts, &overlays).unwrap();
    check_reference("sphere_overlays", &img);
    // The point at the front (0, 0, 1) is drawn at the sphere's centre, the one at
    // the back is hidden: without the points, only the front dot's pixels change.
    let none = Overlays {
        points: Vec::new(),
        ..overlays.clone()
    };
    let bare = render::render(&mesh, &opts, &none).unwrap();
    let cam = render::frame(
        &[&mesh],
        &opts,
        overlays.colour_bar.as_ref().unwrap().width_needed(120),
    )
    .unwrap();
    let front = cam.project([0.0, 0.0, 1.0]);
    let (fx, fy) = (front[0] as u32, front[1] as u32);
    assert_ne!(img.pixel(fx, fy), bare.pixel(fx, fy));
    let dot = render::hex(0xff4a1c);
    let p = img.pixel(fx, fy);
    assert_eq!(&p[..3], &render::image::encode(dot));
    let changed: Vec<(u32, u32)> = (0..img.height)
        .flat_map(|y| (0..img.width).map(move |x| (x, y)))
        .filter(|&(x, y)| img.pixel(x, y) != bare.pixel(x, y))
        .collect();
    let third = cam.project([-0.6, 0.6, 0.53]);
    for (x, y) in changed {
        let near = |q: [f64; 3]| (x as f64 + 0.5 - q[0]).hypot(y as f64 + 0.5 - q[1]) < 6.0;
        assert!(near(front) || near(third), "pixel ({x}, {y}) changed");
    }
    // The colour bar is at the right edge: its top is the map's end.
    let col: Vec<[u8; 4]> = (0..120).map(|y| img.pixel(150, y)).collect();
    assert!(col.iter().any(|p| p[..3] != img.pixel(159, 0)[..3]));
}

#[test]
fn contact_sheet_matches_its_reference() {
    let fine = icosphere(3, 1.0);
    let coarse = icosphere(1, 1.0);
    let opts = SheetOptions {
        render: RenderOptions {
            shading: Shading::Flat,
            ..small(240, 130)
        },
        ..SheetOptions::default()
    };
    let img = render::lod_preview(&[&fine, &coarse], &[0.0, 0.0123], &opts).unwrap();
    check_reference("sheet", &img);
}

#[test]
fn output_is_the_same_on_one_and_two_threads_and_run_after_run() {
    let (mesh, overlays) = overlay_scene();
    let opts = RenderOptions {
        wireframe: true,
        ..small(200, 150)
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| render::render(&mesh, &opts, &overlays).unwrap())
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(2));
    assert_eq!(one.to_png().unwrap(), run(1).to_png().unwrap());
}

#[test]
fn bad_requests_are_clear_errors() {
    let mesh = cube();
    let none = Overlays::default();
    let err = |o: RenderOptions| render::render(&mesh, &o, &none).unwrap_err().to_string();
    assert!(err(small(0, 10)).contains("size 0x10"));
    assert!(err(small(20000, 10)).contains("out of range"));
    assert!(err(RenderOptions {
        samples: 4,
        ..small(16384, 16384)
    })
    .contains("million samples"));
    assert!(err(RenderOptions {
        view: View::Orbit {
            azimuth: 10.0,
            elevation: -95.0
        },
        ..small(10, 10)
    })
    .contains("elevation"));
    assert!(err(RenderOptions {
        samples: 0,
        ..small(10, 10)
    })
    .contains("samples"));
    assert!(View::parse("sideways")
        .unwrap_err()
        .to_string()
        .contains("front, side, top or iso"));
    assert!(render::parse_size("1024*768").is_err());
    // A camera made for another size.
    let cam = render::frame(&[&mesh], &small(32, 32), 0).unwrap();
    assert!(err(RenderOptions {
        camera: Some(cam),
        ..small(64, 64)
    })
    .contains("camera"));
}
