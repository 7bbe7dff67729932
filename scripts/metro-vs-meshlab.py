#!/usr/bin/env python3
"""Cross-check `densify metro` against MeshLab's Hausdorff filter (pymeshlab).

For each mesh: simplify it with MeshLab's quadric edge collapse (to 10 % and to 1500
faces), then measure original -> simplified (forward) and simplified -> original
(backward) three ways:

  ours      `densify metro ORIG SIMP --json` (Metro sampling, BVH, f64)
  same-pts  MeshLab's `get_hausdorff_distance` on *our* sample points, loaded as a
            point cloud (checks the distance computation alone: should agree to
            float precision)
  meshlab   MeshLab's own sampling, mixed like Metro: all vertices, as many edge
            samples (EdgeUniform) as our run took, and MeshLab's implementation of
            Metro's similar-triangle face sampling ("Dual Similar Triangle" in the
            Stratified Triangle Sampling filter, vcg FaceSimilar with the interior
            lattice) for Metro's face target; statistics merged by sample count
            (checks the sampling scheme)
  mc        as meshlab, but with the Hausdorff filter's Monte Carlo face samples (10x
            as many, weighted by our face count) -- for information: the lattice
            leaves out a band of 1/(k-1) of each face along its edges, which Monte
            Carlo covers, so the two differ systematically by up to ~2 %

and checks |ours - meshlab| / meshlab <= 2 % for mean and RMS and <= 5 % for max,
and <= 1e-3 for same-pts.
Prints a Markdown table; exits 1 if a check fails.

Usage: scripts/metro-vs-meshlab.py [--densify target/release/densify]
           [--meshes /work/shared/meshes] [--work /tmp/metro-vs-meshlab] [NAME ...]
Needs: pip install pymeshlab numpy
"""

import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np
import pymeshlab as ml

DEFAULT_MESHES = [
    "fertility.off",
    "fandisk.obj",
    "rocker-arm.obj",
    "camelhead.off",
    "bumpy-cube.obj",
    "armadillo.obj",
]


def simplify(src, dst, perc=None, faces=None):
    ms = ml.MeshSet()
    ms.load_new_mesh(src)
    if perc is not None:
        ms.meshing_decimation_quadric_edge_collapse(targetperc=perc)
    else:
        ms.meshing_decimation_quadric_edge_collapse(targetfacenum=faces)
    ms.save_current_mesh(dst, save_vertex_normal=False)
    return ms.current_mesh().face_number()


def ours(densify, a, b, prefix):
    out = subprocess.run(
        [densify, "metro", a, b, "--json", "--write-samples", prefix],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


def hausdorff(ms, sampled, target, n, vert=False, edge=False, face=False):
    big = ml.PureValue(1e30)
    r = ms.get_hausdorff_distance(
        sampledmesh=sampled,
        targetmesh=target,
        samplevert=vert,
        sampleedge=edge,
        samplefauxedge=edge,
        sampleface=face,
        samplenum=int(n),
        maxdist=big,
    )
    return r


def merge(parts):
    """Statistics of a mix of sample sets; each part is (MeshLab result, weight)."""
    n = sum(w for _, w in parts)
    return {
        "n": n,
        "max": max(p["max"] for p, _ in parts),
        "mean": sum(w * p["mean"] for p, w in parts) / n,
        "rms": math.sqrt(sum(w * p["RMS"] ** 2 for p, w in parts) / n),
    }


def cloud_hausdorff(ms, pts_or_id, dst, name):
    """MeshLab distances of a point set (array or mesh id) to mesh `dst`."""
    if isinstance(pts_or_id, int):
        cloud = pts_or_id
    else:
        ms.add_mesh(ml.Mesh(vertex_matrix=pts_or_id), name)
        cloud = ms.current_mesh_id()
    n = ms.mesh(cloud).vertex_number()
    return hausdorff(ms, cloud, dst, n, vert=True)


def metro_face_target(report, counts):
    """Metro's face-sample target: T - V, then minus all samples so far (V + E)."""
    t = report["target_samples"]
    if t <= counts["vertex"]:
        return 0
    t -= counts["vertex"]
    so_far = counts["vertex"] + counts["edge"]
    return t - so_far if t > so_far else 0


def meshlab_runs(a, b, report, prefix):
    ms = ml.MeshSet()
    ms.load_new_mesh(a)  # 0
    ms.load_new_mesh(b)  # 1
    res = {}
    for d, (src, dst) in (("forward", (0, 1)), ("backward", (1, 0))):
        pts = np.loadtxt(f"{prefix}.{d}.xyz", dtype=np.float64).reshape(-1, 3)
        s = cloud_hausdorff(ms, pts, dst, f"ours-{d}")
        counts = report["sample_counts"][d]
        n_vert = ms.mesh(src).vertex_number()
        vert = hausdorff(ms, src, dst, n_vert, vert=True)
        parts = [(vert, counts["vertex"])]
        if counts["edge"] > 0:
            parts.append((hausdorff(ms, src, dst, counts["edge"], edge=True), counts["edge"]))
        # (1) MeshLab's implementation of Metro's face sampling: vcg FaceSimilar with
        # the original interior lattice, which MeshLab calls "Dual Similar Triangle".
        metro_parts = list(parts)
        ft = metro_face_target(report, counts)
        if ft > 0:
            ms.set_current_mesh(src)
            ms.generate_sampling_stratified_triangle(samplenum=ft, sampling="Dual Similar Triangle")
            lattice = cloud_hausdorff(ms, ms.current_mesh_id(), dst, "")
            metro_parts.append((lattice, lattice["n_samples"]))
        # (2) MeshLab's Hausdorff filter default face sampling: Monte Carlo, 10x as many
        # samples as ours (so its own noise stays small), weighted by our face count.
        mc_parts = list(parts)
        mc_se = 0.0
        if counts["face"] > 0:
            n_mc = min(OVERSAMPLE * counts["face"], MAX_MC)
            f = hausdorff(ms, src, dst, n_mc, face=True)
            mc_parts.append((f, counts["face"]))
            mc_se = math.sqrt(max(f["RMS"] ** 2 - f["mean"] ** 2, 0.0) / f["n_samples"])
            mc_se *= counts["face"] / counts_total(counts)
        res[d] = {
            "same": {"n": s["n_samples"], "max": s["max"], "mean": s["mean"], "rms": s["RMS"]},
            "metro": merge(metro_parts),
            "mc": merge(mc_parts),
            "mc_se": mc_se,
        }
    return res


OVERSAMPLE = 10
MAX_MC = 4_000_000


def counts_total(c):
    return c["vertex"] + c["edge"] + c["face"]


def rel(x, y):
    return abs(x - y) / abs(y) if y != 0 else (0.0 if x == 0 else math.inf)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--densify", default=os.path.join("target", "release", "densify"))
    ap.add_argument("--meshes", default="/work/shared/meshes")
    ap.add_argument("--work", default="/tmp/metro-vs-meshlab")
    ap.add_argument("names", nargs="*", default=DEFAULT_MESHES)
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)

    rows = []
    ok = True
    worst = {"same": 0.0, "mean": 0.0, "rms": 0.0, "max": 0.0}
    worst_mc = {"mean": 0.0, "rms": 0.0, "max": 0.0}
    for name in args.names:
        src = os.path.join(args.meshes, name)
        stem = os.path.splitext(name)[0]
        for label, kw in (("10%", {"perc": 0.1}), ("1500", {"faces": 1500})):
            tag = f"{stem}-{label.rstrip('%')}"
            dst = os.path.join(args.work, tag + ".obj")
            nf = simplify(src, dst, **kw)
            prefix = os.path.join(args.work, tag)
            rep = ours(args.densify, src, dst, prefix)
            mlr = meshlab_runs(src, dst, rep, prefix)
            for d in ("forward", "backward"):
                o = rep[d]
                same, met, mc = mlr[d]["same"], mlr[d]["metro"], mlr[d]["mc"]
                e_same = max(rel(o[k], same[k]) for k in ("max", "mean", "rms"))
                e = {k: rel(o[k], met[k]) for k in ("max", "mean", "rms")}
                e_mc = {k: rel(o[k], mc[k]) for k in ("max", "mean", "rms")}
                good = e["mean"] <= 0.02 and e["rms"] <= 0.02 and e["max"] <= 0.05 and e_same <= 1e-3
                ok &= good
                worst["same"] = max(worst["same"], e_same)
                for k in ("max", "mean", "rms"):
                    worst[k] = max(worst[k], e[k])
                    worst_mc[k] = max(worst_mc[k], e_mc[k])
                se = 100 * mlr[d]["mc_se"] / mc["mean"]
                rows.append(
                    f"| {name} | {label} ({nf} f) | {d} | {rep['samples'][d]} | "
                    f"{o['mean']:.4e} | {met['mean']:.4e} | {100 * e['mean']:.2f} | "
                    f"{o['rms']:.4e} | {met['rms']:.4e} | {100 * e['rms']:.2f} | "
                    f"{o['max']:.4e} | {met['max']:.4e} | {100 * e['max']:.2f} | "
                    f"{e_same:.1e} | {100 * e_mc['mean']:.2f} (±{se:.2f}) / "
                    f"{100 * e_mc['rms']:.2f} / {100 * e_mc['max']:.2f} | "
                    f"{'ok' if good else 'FAIL'} |"
                )
                print(rows[-1], flush=True)

    print()
    print("| mesh | simplified | direction | samples | mean ours | mean MeshLab | Δ% | "
          "RMS ours | RMS MeshLab | Δ% | max ours | max MeshLab | Δ% | "
          "same points: max rel. diff | vs Monte Carlo faces Δ% mean (s.e.) / RMS / max | check |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for r in rows:
        print(r)
    print()
    print(
        f"worst vs MeshLab Metro-style sampling: mean {100 * worst['mean']:.2f} %, "
        f"RMS {100 * worst['rms']:.2f} %, max {100 * worst['max']:.2f} %; "
        f"same points {worst['same']:.1e}; vs Monte Carlo faces: mean "
        f"{100 * worst_mc['mean']:.2f} %, RMS {100 * worst_mc['rms']:.2f} %, max {100 * worst_mc['max']:.2f} %"
    )
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
