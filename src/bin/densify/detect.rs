//! `densify detect MESH [--detector ng|random|ms|sp|3dh|3ds|sdc|hks] [--detector-options
//! JSON] [--nodes N] [--seed S] [-o points.json] [--json]`.

use densify::detect::graph::{InterestRule, Output, Tessellation};
use densify::detect::sampling::SparseCloud;
use densify::detect::{Detection, Detector, DetectorSpec, NgDetector, NgOptions, RandomDetector};
use densify::{Error, Result};
use std::path::{Path, PathBuf};

/// Detector options shared by `detect` and `ipbench`.
#[derive(clap::Args, Debug, Clone)]
pub struct DetectorArgs {
    /// Number of neural gas nodes ND.
    #[arg(long, default_value_t = NgOptions::default().nodes)]
    pub nodes: usize,
    /// Seed of every random choice.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Sparse cloud size NS (default 3·ND).
    #[arg(long)]
    pub sparse_points: Option<usize>,
    /// Sparse cloud: random (U1) or decimate (U2).
    #[arg(long, value_parser = ["random", "decimate"])]
    pub sparse: Option<String>,
    /// Decimated cloud on big meshes: cluster to about this many times NS vertices first
    /// when the mesh has more (default 1.5; 0 = decimate the input itself).
    #[arg(long)]
    pub prereduce: Option<f64>,
    /// Training length in epochs (t_max = epochs · NS).
    #[arg(long)]
    pub epochs: Option<f64>,
    /// Initial step size ε_i (default 0.5).
    #[arg(long)]
    pub eps_i: Option<f64>,
    /// Final step size ε_f (default 0.005).
    #[arg(long)]
    pub eps_f: Option<f64>,
    /// Final neighbourhood range λ_f (default 0.01).
    #[arg(long)]
    pub lambda_f: Option<f64>,
    /// Training length in steps (overrides --epochs).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Surface samples per node for the CHL graph (default 50).
    #[arg(long)]
    pub samples_per_node: Option<usize>,
    /// Initial neighbourhood range λ_i (default 10).
    #[arg(long)]
    pub lambda_i: Option<f64>,
    /// Rank truncation bound δ (0 = exact rule).
    #[arg(long)]
    pub truncation: Option<f64>,
    /// Tessellation of the node map: chl or delaunay2d.
    #[arg(long, value_parser = ["chl", "delaunay2d"])]
    pub tessellation: Option<String>,
    /// Interest-node rule: r1 (one short edge) or r2 (all edges short).
    #[arg(long, value_parser = ["r1", "r2"])]
    pub rule: Option<String>,
    /// Report every interest node (nodes) or one per dense region (clusters).
    #[arg(long, value_parser = ["nodes", "clusters"])]
    pub points: Option<String>,
    /// Number of points of the random detector (default: as many as ng finds).
    #[arg(long)]
    pub count: Option<usize>,
    /// Options of ms, sp, 3dh, 3ds, sdc or hks as a JSON object of option fields, e.g.
    /// '{"max_points":100}' (unknown fields are errors; with several detectors, an
    /// object per name: '{"ms":{...},"hks":{...}}').
    #[arg(long, value_name = "JSON")]
    pub detector_options: Option<String>,
}

impl DetectorArgs {
    /// Neural gas options from the flags.
    pub fn ng_options(&self) -> NgOptions {
        let mut o = NgOptions {
            nodes: self.nodes,
            seed: self.seed,
            sparse_points: self.sparse_points,
            ..NgOptions::default()
        };
        if let Some(s) = &self.sparse {
            o.sparse_cloud = match s.as_str() {
                "decimate" => SparseCloud::Decimate,
                _ => SparseCloud::RandomVertices,
            };
        }
        if let Some(v) = self.prereduce {
            o.prereduce = v;
        }
        if let Some(e) = self.epochs {
            o.epochs = e;
        }
        if let Some(l) = self.lambda_i {
            o.lambda_i = l;
        }
        if let Some(v) = self.eps_i {
            o.eps_i = v;
        }
        if let Some(v) = self.eps_f {
            o.eps_f = v;
        }
        if let Some(v) = self.lambda_f {
            o.lambda_f = v;
        }
        if self.steps.is_some() {
            o.steps = self.steps;
        }
        if let Some(v) = self.samples_per_node {
            o.samples_per_node = v;
        }
        if let Some(t) = self.truncation {
            o.truncation = t;
        }
        if let Some(t) = &self.tessellation {
            o.tessellation = if t == "delaunay2d" {
                Tessellation::Delaunay2d
            } else {
                Tessellation::Chl
            };
        }
        if let Some(r) = &self.rule {
            o.rule = if r == "r2" {
                InterestRule::R2
            } else {
                InterestRule::R1
            };
        }
        if let Some(r) = &self.points {
            o.output = if r == "clusters" {
                Output::Clusters
            } else {
                Output::Nodes
            };
        }
        o
    }

    /// The named detector. `random` without `--count` takes the count of an `ng`
    /// detection from `previous`, or runs the neural gas on `mesh` to get it.
    pub fn build(
        &self,
        name: &str,
        previous: &[Detection],
        mesh: Option<&densify::Mesh>,
    ) -> Result<Box<dyn Detector>> {
        match name {
            "ng" => Ok(Box::new(NgDetector::new(self.ng_options()))),
            "random" => {
                let count = match self.count {
                    Some(c) => c,
                    None => match previous.iter().find(|d| d.detector == "ng") {
                        Some(d) => d.vertices.len(),
                        None => {
                            let mesh = mesh.ok_or_else(|| {
                                Error::input("random detector: give --count or run ng first")
                            })?;
                            NgDetector::new(self.ng_options())
                                .detect(mesh)?
                                .vertices
                                .len()
                        }
                    },
                };
                Ok(Box::new(RandomDetector {
                    count,
                    seed: self.seed,
                }))
            }
            other => {
                // One object for the one detector, or an object keyed by detector names.
                let opts = match &self.detector_options {
                    None => None,
                    Some(t) => {
                        let v: serde_json::Value = serde_json::from_str(t).map_err(|e| {
                            Error::input(format!("--detector-options: not JSON: {e}"))
                        })?;
                        let keyed = v.as_object().is_some_and(|o| {
                            !o.is_empty()
                                && o.keys()
                                    .all(|k| densify::detect::DETECTORS.contains(&k.as_str()))
                        });
                        if keyed {
                            v.get(other).cloned()
                        } else {
                            Some(v)
                        }
                    }
                };
                Ok(DetectorSpec::from_name(other, self.seed, 0, opts.as_ref())?.build())
            }
        }
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Mesh file.
    mesh: PathBuf,
    /// Detector: ng (neural gas), random, ms (mesh saliency), sp (salient points), 3dh
    /// (Harris 3D), 3ds (3D-SIFT), sdc (scale-dependent corners), hks (heat kernel
    /// signature).
    #[arg(long, default_value = "ng")]
    detector: String,
    #[command(flatten)]
    opts: DetectorArgs,
    /// Write the JSON result to this file.
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
    /// Print the JSON result instead of a summary.
    #[arg(long)]
    json: bool,
}

/// The output document.
pub fn to_json(d: &Detection) -> serde_json::Value {
    serde_json::json!({
        "detector": d.detector,
        "params": d.params,
        "points": d.points,
        "vertices": d.vertices,
        "nodes": d.nodes,
        "interest_nodes": d.interest_nodes,
        "field": d.field,
        "seconds": d.seconds,
    })
}

/// Writes `text` to `path` through a temporary file in the same folder and a rename, so
/// a failure never leaves a partial file.
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
    let name = path
        .file_name()
        .ok_or_else(|| Error::input(format!("{}: not a file name", path.display())))?;
    let tmp = dir.unwrap_or(Path::new(".")).join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let io = |e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    std::fs::write(&tmp, text).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

pub fn run(args: Args) -> Result<()> {
    let mesh = crate::read_mesh(&args.mesh)?;
    let det = args.opts.build(&args.detector, &[], Some(&mesh))?;
    let d = det.detect(&mesh)?;
    let doc = to_json(&d);
    let text = serde_json::to_string(&doc).expect("JSON of plain values");
    if let Some(out) = &args.output {
        write_atomic(out, &text)?;
    }
    if args.json {
        println!("{text}");
    } else {
        if d.nodes.is_empty() {
            println!(
                "{}: {} interest vertices ({}) in {:.3} s",
                args.mesh.display(),
                d.vertices.len(),
                d.detector,
                d.seconds
            );
        } else {
            println!(
                "{}: {} interest vertices from {} of {} nodes in {:.3} s",
                args.mesh.display(),
                d.vertices.len(),
                d.interest_nodes.len(),
                d.nodes.len(),
                d.seconds
            );
        }
        println!("  params {}", d.params);
    }
    Ok(())
}
