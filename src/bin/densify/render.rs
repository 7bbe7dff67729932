//! `densify render MESH|LOD_DIR -o OUT.png [--size WxH] [--view V | --azimuth A
//! --elevation E] [--wireframe] [--points detect.json] [--heat ORIGINAL]`: a picture of
//! a mesh, or a contact sheet of an LOD set.

use densify::lod::manifest::{read_set, Manifest};
use densify::mesh::io;
use densify::metro::Reference;
use densify::render::{
    self, hex, Background, FaceTint, Overlays, Panel, PointSet, RenderOptions, ScalarField,
    Shading, SheetOptions, Up, View,
};
use densify::{Error, Mesh, Result};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Arguments of `densify render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A mesh file, or a folder (or manifest) written by `densify lod` for a contact
    /// sheet of its levels.
    pub input: PathBuf,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Image size WIDTHxHEIGHT (default 1024x1024; a sheet: 480x540 per level).
    #[arg(long)]
    pub size: Option<String>,
    /// Named view: front, side, top or iso.
    #[arg(long, conflicts_with_all = ["azimuth", "elevation"])]
    pub view: Option<String>,
    /// Degrees about the up axis from the front towards the model's right.
    #[arg(long, allow_hyphen_values = true)]
    pub azimuth: Option<f64>,
    /// Degrees above the horizon, -90..90.
    #[arg(long, allow_hyphen_values = true)]
    pub elevation: Option<f64>,
    /// Up axis: auto, x, y, z, -x, -y or -z.
    #[arg(long, default_value = "auto")]
    pub up: String,
    /// Shading: smooth (interpolated normals) or flat (one normal per face).
    #[arg(long, default_value = "smooth")]
    pub shading: String,
    /// Draw the edges of the visible faces.
    #[arg(long)]
    pub wireframe: bool,
    /// Interest points to draw: the JSON written by `densify detect`.
    #[arg(long)]
    pub points: Option<PathBuf>,
    /// Also draw the neural gas node map of the --points file.
    #[arg(long, requires = "points")]
    pub nodes: bool,
    /// Tint the n-ring faces around the interest points (default for an LOD set: each
    /// level's ring from its manifest; 0 = no tint).
    #[arg(long, requires = "points")]
    pub ring: Option<usize>,
    /// Per-vertex weights in [0, 1] to tint (a JSON array, one number per vertex of
    /// the input file, or an object with a "weights" array).
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// Colour the surface by the distance of each vertex to this original mesh (Metro
    /// per-vertex error), with a colour bar.
    #[arg(long)]
    pub heat: Option<PathBuf>,
    /// Top of the heat-map scale, in percent of the original's diagonal (default: the
    /// largest error).
    #[arg(long, requires = "heat")]
    pub heat_max: Option<f32>,
    /// Coverage samples per pixel along each axis (1-4).
    #[arg(long, default_value_t = render::DEFAULT_SAMPLES)]
    pub samples: u32,
    /// Background: gradient, white, black, transparent or a hex colour RRGGBB.
    #[arg(long, default_value = "gradient")]
    pub background: String,
    /// Panels per row of a contact sheet.
    #[arg(long)]
    pub columns: Option<usize>,
}

/// The interest points and node map of a `densify detect` JSON file.
struct Points {
    points: Vec<[f32; 3]>,
    nodes: Vec<[f32; 3]>,
}

fn read_json(path: &Path) -> Result<serde_json::Value> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    serde_json::from_slice(&bytes).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: Some(e.line()),
        message: format!("invalid JSON: {e}"),
    })
}

fn parse_error(path: &Path, message: String) -> Error {
    Error::Parse {
        path: path.to_path_buf(),
        line: None,
        message,
    }
}

fn read_points(path: &Path) -> Result<Points> {
    let doc = read_json(path)?;
    let list = |key: &str, required: bool| -> Result<Vec<[f32; 3]>> {
        match doc.get(key) {
            None if !required => Ok(Vec::new()),
            None => Err(parse_error(
                path,
                format!("no \"{key}\" array (expected the output of `densify detect`)"),
            )),
            Some(v) => serde_json::from_value::<Vec<[f32; 3]>>(v.clone())
                .map_err(|e| parse_error(path, format!("\"{key}\": {e}"))),
        }
    };
    Ok(Points {
        points: list("points", true)?,
        nodes: list("nodes", false)?,
    })
}

fn read_weights(path: &Path, mesh: &Mesh) -> Result<Vec<f32>> {
    let doc = read_json(path)?;
    let arr = doc.get("weights").unwrap_or(&doc);
    let w: Vec<f32> = serde_json::from_value(arr.clone()).map_err(|e| {
        parse_error(
            path,
            format!("expected an array of numbers or {{\"weights\": [...]}}: {e}"),
        )
    })?;
    let file_vertices = mesh.file_vertex_count.max(1).min(mesh.vertex_count());
    if w.len() != file_vertices && w.len() != mesh.vertex_count() {
        return Err(parse_error(
            path,
            format!(
                "{} weights for a mesh of {} vertices",
                w.len(),
                file_vertices
            ),
        ));
    }
    if let Some(bad) = w.iter().find(|x| !(0.0..=1.0).contains(*x)) {
        return Err(parse_error(path, format!("weight {bad} is outside [0, 1]")));
    }
    // Seam copies take the weight of the file vertex they stand for.
    Ok((0..mesh.vertex_count() as u32)
        .map(|v| {
            let i = if (v as usize) < w.len() {
                v
            } else {
                mesh.weld_id(v)
            };
            w.get(i as usize).copied().unwrap_or(0.0)
        })
        .collect())
}

fn background(s: &str) -> Result<Background> {
    match s.to_ascii_lowercase().as_str() {
        "gradient" => Ok(Background::default()),
        "white" => Ok(Background::Solid([1.0; 3])),
        "black" => Ok(Background::Solid([0.0; 3])),
        "transparent" => Ok(Background::Transparent),
        h => {
            let h = h.trim_start_matches('#');
            match u32::from_str_radix(h, 16) {
                Ok(v) if h.len() == 6 => Ok(Background::Solid(hex(v))),
                _ => Err(Error::input(format!(
                    "unknown background {s:?} (use gradient, white, black, transparent or RRGGBB)"
                ))),
            }
        }
    }
}

/// The vertices of `mesh` at exactly the given positions (interest points keep their
/// positions in every level: they are frozen).
fn vertices_at(mesh: &Mesh, points: &[[f32; 3]]) -> (Vec<u32>, usize) {
    let key = |p: &[f32; 3]| p.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
    let mut at: HashMap<[u32; 3], u32> = HashMap::with_capacity(mesh.vertex_count());
    for (i, p) in mesh.positions.iter().enumerate() {
        at.entry(key(p)).or_insert(i as u32);
    }
    let mut found = Vec::new();
    let mut missing = 0;
    for p in points {
        match at.get(&key(p)) {
            Some(&v) => found.push(v),
            None => missing += 1,
        }
    }
    found.sort_unstable();
    found.dedup();
    (found, missing)
}

/// The n-ring faces around the vertices at `points`.
fn ring_tint(mesh: &Mesh, points: &[[f32; 3]], ring: usize) -> Result<Option<FaceTint>> {
    if ring == 0 || points.is_empty() {
        return Ok(None);
    }
    let (seeds, missing) = vertices_at(mesh, points);
    if missing > 0 {
        log::warn!(
            "{missing} of {} interest points are not vertices of this mesh; their rings are not tinted",
            points.len()
        );
    }
    let topo = densify::mesh::Topology::build(mesh)?;
    let faces = densify::mesh::frozen_faces(&topo, &mesh.weld_ids(), &seeds, ring)?;
    Ok(Some(FaceTint {
        faces,
        colour: hex(0x4f8fd8),
        opacity: 0.55,
    }))
}

/// Overlays of one mesh from the flags (heat fields are added by the caller).
fn overlays_for(
    args: &Args,
    mesh: &Mesh,
    points: Option<&Points>,
    ring: usize,
    weights: Option<&Vec<f32>>,
) -> Result<Overlays> {
    let mut o = Overlays::default();
    if let Some(w) = weights {
        o.fields
            .push(ScalarField::weights(w.clone(), 0x4f8fd8, 0.75));
    }
    if let Some(p) = points {
        if let Some(t) = ring_tint(mesh, &p.points, ring)? {
            o.face_tints.push(t);
        }
        if args.nodes {
            o.points.push(PointSet::nodes(p.nodes.clone()));
        }
        o.points.push(PointSet::interest(p.points.clone()));
    }
    Ok(o)
}

fn view(args: &Args) -> Result<View> {
    match (&args.view, args.azimuth, args.elevation) {
        (Some(v), _, _) => View::parse(v),
        (None, None, None) => Ok(View::Front),
        (None, a, e) => Ok(View::Orbit {
            azimuth: a.unwrap_or(0.0),
            elevation: e.unwrap_or(0.0),
        }),
    }
}

/// Reads the mesh to render; of an LOD glTF (`MSFT_lod`), which holds every level,
/// only LOD0.
fn read_mesh(path: &Path) -> Result<Mesh> {
    let lower = path.to_string_lossy().to_ascii_lowercase();
    if lower.ends_with(".glb") || lower.ends_with(".gltf") {
        let order = densify::lod::manifest::lod_mesh_order(path)?;
        if order.len() > 1 {
            eprintln!(
                "densify: {} holds {} LOD levels; drawing LOD0 (give its folder or manifest for a contact sheet)",
                path.display(),
                order.len()
            );
            let meshes = io::read_gltf_meshes(path)?;
            return meshes.into_iter().nth(order[0]).ok_or_else(|| {
                Error::input(format!("{}: LOD0 names a missing mesh", path.display()))
            });
        }
    }
    io::read(path)
}

fn read_original(path: &Path) -> Result<Reference> {
    let m = io::read(path)?;
    Reference::new(&m)
}

/// Runs the command.
pub fn run(args: Args) -> Result<()> {
    let mut opts = RenderOptions {
        view: view(&args)?,
        up: if args.up.eq_ignore_ascii_case("auto") {
            None
        } else {
            Some(Up::parse(&args.up)?)
        },
        shading: Shading::parse(&args.shading)?,
        wireframe: args.wireframe,
        samples: args.samples,
        background: background(&args.background)?,
        ..RenderOptions::default()
    };
    opts.view.angles()?;
    let size = args.size.as_deref().map(render::parse_size).transpose()?;
    let points = args.points.as_deref().map(read_points).transpose()?;
    let original = args.heat.as_deref().map(read_original).transpose()?;
    let is_set = args.input.is_dir()
        || args
            .input
            .file_name()
            .is_some_and(|n| n.to_string_lossy().ends_with(".lod.json"));
    let img = if is_set {
        if args.weights.is_some() {
            return Err(Error::input(
                "--weights takes one mesh, not an LOD set (weights are per vertex of one mesh)",
            ));
        }
        let set = read_set(&args.input)?;
        sheet(
            &args,
            &mut opts,
            size,
            &set.manifest,
            &set.levels,
            points.as_ref(),
            original.as_ref(),
        )?
    } else {
        let t = std::time::Instant::now();
        let mesh = read_mesh(&args.input)?;
        log::debug!("render: mesh read in {:.3?}", t.elapsed());
        if let Some((w, h)) = size {
            opts.width = w;
            opts.height = h;
        }
        let weights = args
            .weights
            .as_deref()
            .map(|p| read_weights(p, &mesh))
            .transpose()?;
        let mut o = overlays_for(
            &args,
            &mesh,
            points.as_ref(),
            args.ring.unwrap_or(0),
            weights.as_ref(),
        )?;
        if let Some(r) = &original {
            let e = render::heat::vertex_error(&mesh, r);
            let max = render::heat::scale(&[&e], args.heat_max)?;
            o.fields.insert(0, render::heat::field(e, max));
            o.colour_bar = Some(render::heat::bar(max));
        }
        render::render(&mesh, &opts, &o)?
    };
    let t = std::time::Instant::now();
    img.write_png(&args.output)?;
    log::debug!("render: PNG written in {:.3?}", t.elapsed());
    println!(
        "wrote {} ({}x{})",
        args.output.display(),
        img.width,
        img.height
    );
    Ok(())
}

/// The contact sheet of an LOD set.
fn sheet(
    args: &Args,
    opts: &mut RenderOptions,
    size: Option<(u32, u32)>,
    manifest: &Manifest,
    levels: &[Mesh],
    points: Option<&Points>,
    original: Option<&Reference>,
) -> Result<render::Image> {
    let (w, h) = size.unwrap_or_else(|| render::sheet::default_size(levels.len(), args.columns));
    opts.width = w;
    opts.height = h;
    // One up axis for all levels, from the finest.
    if opts.up.is_none() {
        opts.up = Some(render::detect_up(&levels[0]));
    }
    let errors: Vec<Vec<f32>> = match original {
        Some(r) => levels
            .iter()
            .map(|l| render::heat::vertex_error(l, r))
            .collect(),
        None => Vec::new(),
    };
    let max = match original {
        Some(_) => Some(render::heat::scale(
            &errors.iter().map(|e| e.as_slice()).collect::<Vec<_>>(),
            args.heat_max,
        )?),
        None => None,
    };
    let mut panels = Vec::with_capacity(levels.len());
    for (i, (mesh, entry)) in levels.iter().zip(&manifest.levels).enumerate() {
        let ring = args.ring.unwrap_or(entry.ring);
        let mut o = overlays_for(args, mesh, points, ring, None)?;
        if let (Some(max), Some(e)) = (max, errors.get(i)) {
            o.fields.insert(0, render::heat::field(e.clone(), max));
        }
        panels.push(Panel {
            mesh,
            caption: render::level_caption(i, mesh.face_count(), entry.error.relative.forward.mean),
            overlays: o,
        });
    }
    render::contact_sheet(
        &panels,
        &SheetOptions {
            render: opts.clone(),
            columns: args.columns,
            colour_bar: max.map(render::heat::bar),
        },
    )
}
