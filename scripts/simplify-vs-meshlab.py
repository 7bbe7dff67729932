#!/usr/bin/env python3
"""Simplification quality and time: densify vs MeshLab's quadric edge collapse.

For each mesh and target (10 %, 1 %, 1500 faces) simplify with
  densify   `densify simplify MESH --faces N -o OUT --json` (time = its `seconds`,
            the simplification alone)
  meshlab   pymeshlab `meshing_decimation_quadric_edge_collapse(targetfacenum=N)`
            with its defaults, plus a run with `preserveboundary=True`
            (time = the filter call alone)
and measure both with `densify metro ORIG OUT --json --samples 300000` (forward =
original -> simplified, relative to the original's bounding-box diagonal). Prints a
Markdown table.

Usage: scripts/simplify-vs-meshlab.py [--densify target/release/densify]
           [--meshes /work/shared/meshes] [--work /tmp/simplify-vs-meshlab] [NAME ...]
Needs: pip install pymeshlab
"""

import argparse
import json
import os
import subprocess
import time

import pymeshlab

MESHES = ["stanford-bunny.obj", "armadillo.obj", "horse.ply", "ogre.obj",
          "fertility.off", "kitten.obj"]


def metro(densify, a, b):
    out = subprocess.run([densify, "metro", a, b, "--json", "--samples", "300000"],
                         check=True, capture_output=True, text=True).stdout
    r = json.loads(out)["relative"]["forward"]
    return r["mean"] * 100, r["max"] * 100


def meshlab(src, dst, faces, boundary):
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh(src)
    t = time.perf_counter()
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=faces,
                                                preserveboundary=boundary)
    dt = time.perf_counter() - t
    ms.save_current_mesh(dst, save_vertex_normal=False)
    return ms.current_mesh().face_number(), dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--densify", default="target/release/densify")
    ap.add_argument("--meshes", default="/work/shared/meshes")
    ap.add_argument("--work", default="/tmp/simplify-vs-meshlab")
    ap.add_argument("names", nargs="*")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    print("| mesh | target | peer | faces | ms | fwd mean (% diag) | fwd max (% diag) |")
    print("|---|---|---|---|---|---|---|")
    for name in a.names or MESHES:
        src = os.path.join(a.meshes, name)
        if not os.path.exists(src):
            continue
        ms = pymeshlab.MeshSet()
        ms.load_new_mesh(src)
        nf = ms.current_mesh().face_number()
        for label, target in [("10%", nf // 10), ("1%", nf // 100), ("1500", 1500)]:
            stem = os.path.join(a.work, f"{os.path.splitext(name)[0]}-{target}")
            out = stem + "-densify.obj"
            r = json.loads(subprocess.run(
                [a.densify, "simplify", src, "--faces", str(target), "-o", out, "--json"],
                check=True, capture_output=True, text=True).stdout)
            rows = [("densify", r["faces_out"], r["seconds"], out)]
            for boundary in (False, True):
                dst = stem + f"-meshlab{'-pb' if boundary else ''}.obj"
                f, dt = meshlab(src, dst, target, boundary)
                rows.append(("meshlab" + (" preserveboundary" if boundary else ""), f, dt, dst))
            for peer, f, dt, path in rows:
                mean, mx = metro(a.densify, src, path)
                print(f"| {name} | {label} ({target}) | {peer} | {f} | {dt * 1e3:.0f} "
                      f"| {mean:.4f} | {mx:.3f} |", flush=True)


if __name__ == "__main__":
    main()
