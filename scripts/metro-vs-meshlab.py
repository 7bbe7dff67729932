#!/usr/bin/env python3
"""Cross-check `densify metro` against MeshLab's Hausdorff filter (pymeshlab).

For each mesh: simplify it with MeshLab's quadric edge collapse (to 10 % and to 1500
faces), then measure original -> simplified (forward) and simplified -> original
(backward) three ways:

  ours      `densify metro ORIG SIMP --json` (Metro sampling, BVH, f64)
  same-pts  MeshLab's `get_hausdorff_distance` on *our* sample points, loaded as a
            point cloud (checks the distance computation alone: should agree to
            float precision)
  meshlab   MeshLab's own sampling with Metro's mix: all vertices, then as many edge
            samples and as many (Monte Carlo) face samples as our run took, one call
            each, statistics merged by sample count (checks the sampling scheme)

and checks |ours - meshlab| / meshlab <= 2 % for mean and RMS and <= 5 % for max.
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
    n = sum(p["n_samples"] for p in parts)
    return {
        "n": n,
        "max": max(p["max"] for p in parts),
        "mean": sum(p["n_samples"] * p["mean"] for p in parts) / n,
        "rms": math.sqrt(sum(p["n_samples"] * p["RMS"] ** 2 for p in parts) / n),
    }


def meshlab_runs(a, b, report, prefix):
    ms = ml.MeshSet()
    ms.load_new_mesh(a)  # 0
    ms.load_new_mesh(b)  # 1
    res = {}
    for d, (src, dst) in (("forward", (0, 1)), ("backward", (1, 0))):
        pts = np.loadtxt(f"{prefix}.{d}.xyz", dtype=np.float64).reshape(-1, 3)
        ms.add_mesh(ml.Mesh(vertex_matrix=pts), f"samples-{d}")
        cloud = ms.current_mesh_id()
        same = hausdorff(ms, cloud, dst, len(pts), vert=True)
        counts = report["sample_counts"][d]
        parts = []
        n_vert = ms.mesh(src).vertex_number()
        parts.append(hausdorff(ms, src, dst, n_vert, vert=True))
        if counts["edge"] > 0:
            parts.append(hausdorff(ms, src, dst, counts["edge"], edge=True))
        if counts["face"] > 0:
            parts.append(hausdorff(ms, src, dst, counts["face"], face=True))
        res[d] = {
            "same": {"n": same["n_samples"], "max": same["max"], "mean": same["mean"], "rms": same["RMS"]},
            "own": merge(parts),
        }
    return res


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
    for name in args.names:
        src = os.path.join(args.meshes, name)
        stem = os.path.splitext(name)[0]
        for label, kw in (("10%", {"perc": 0.1}), ("1500", {"faces": 1500})):
            dst = os.path.join(args.work, f"{stem}-{label.rstrip('%')}.obj")
            nf = simplify(src, dst, **kw)
            prefix = os.path.join(args.work, f"{stem}-{label.rstrip('%')}")
            rep = ours(args.densify, src, dst, prefix)
            mlr = meshlab_runs(src, dst, rep, prefix)
            for d in ("forward", "backward"):
                o = rep[d]
                same = mlr[d]["same"]
                own = mlr[d]["own"]
                e_same = max(rel(o[k], same[k]) for k in ("max", "mean", "rms"))
                e = {k: rel(o[k], own[k]) for k in ("max", "mean", "rms")}
                good = e["mean"] <= 0.02 and e["rms"] <= 0.02 and e["max"] <= 0.05 and e_same <= 1e-3
                ok &= good
                worst["same"] = max(worst["same"], e_same)
                for k in ("max", "mean", "rms"):
                    worst[k] = max(worst[k], e[k])
                rows.append(
                    f"| {name} | {label} ({nf} f) | {d} | {rep['samples'][d]} | "
                    f"{o['mean']:.4e} | {own['mean']:.4e} | {100 * e['mean']:.2f} | "
                    f"{o['rms']:.4e} | {own['rms']:.4e} | {100 * e['rms']:.2f} | "
                    f"{o['max']:.4e} | {own['max']:.4e} | {100 * e['max']:.2f} | "
                    f"{e_same:.1e} | {'ok' if good else 'FAIL'} |"
                )
            print(rows[-2], flush=True)
            print(rows[-1], flush=True)

    print()
    print("| mesh | simplified | direction | samples | mean ours | mean MeshLab | Δ% | "
          "RMS ours | RMS MeshLab | Δ% | max ours | max MeshLab | Δ% | same points: max rel. diff | check |")
    print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|")
    for r in rows:
        print(r)
    print()
    print(
        f"worst: mean {100 * worst['mean']:.2f} %, RMS {100 * worst['rms']:.2f} %, "
        f"max {100 * worst['max']:.2f} %; same points {worst['same']:.1e}"
    )
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
