#!/usr/bin/env python3
"""Metro throughput: `densify metro` against MeshLab's Hausdorff filter, same run.

A = a ~100k-face mesh, B = its 10 % quadric simplification (made with pymeshlab once).
Each repetition times, interleaved:
  ours     `densify metro A B --json` as a subprocess (wall clock: process start, both
           files read, both BVHs built, both directions), with all cores and with
           RAYON_NUM_THREADS=1
  meshlab  pymeshlab get_hausdorff_distance A->B and B->A with Monte Carlo face
           samples, as many per direction as ours took (meshes already loaded, so
           file reading is not counted for MeshLab)
and prints the medians, samples per second and the ratio.

Usage: scripts/metro-bench.py [--densify target/release/densify]
           [--mesh /work/shared/meshes/kitten.obj] [--reps 5]
Needs: pip install pymeshlab numpy
"""

import argparse
import json
import os
import statistics
import subprocess
import time

import pymeshlab as ml


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--densify", default=os.path.join("target", "release", "densify"))
    ap.add_argument("--mesh", default="/work/shared/meshes/kitten.obj")
    ap.add_argument("--work", default="/tmp/metro-bench")
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    a = args.mesh
    b = os.path.join(args.work, os.path.splitext(os.path.basename(a))[0] + "-10.obj")
    ms = ml.MeshSet()
    ms.load_new_mesh(a)
    fa = ms.current_mesh().face_number()
    if not os.path.exists(b):
        ms.meshing_decimation_quadric_edge_collapse(targetperc=0.1)
        ms.save_current_mesh(b, save_vertex_normal=False)
    ms = ml.MeshSet()
    ms.load_new_mesh(a)
    ms.load_new_mesh(b)
    fb = ms.current_mesh().face_number()

    def ours(threads=None):
        env = dict(os.environ)
        if threads:
            env["RAYON_NUM_THREADS"] = str(threads)
        t = time.perf_counter()
        out = subprocess.run([args.densify, "metro", a, b, "--json"], check=True,
                             capture_output=True, text=True, env=env)
        return time.perf_counter() - t, json.loads(out.stdout)

    def meshlab(nf, nb):
        t = time.perf_counter()
        big = ml.PureValue(1e30)
        f = ms.get_hausdorff_distance(sampledmesh=0, targetmesh=1, samplevert=False,
                                      sampleface=True, samplenum=nf, maxdist=big)
        r = ms.get_hausdorff_distance(sampledmesh=1, targetmesh=0, samplevert=False,
                                      sampleface=True, samplenum=nb, maxdist=big)
        return time.perf_counter() - t, (f, r)

    times = {"ours": [], "ours-1": [], "meshlab": []}
    n = None
    for _ in range(args.reps):
        t, rep = ours()
        times["ours"].append(t)
        n = (rep["samples"]["forward"], rep["samples"]["backward"])
        times["ours-1"].append(ours(1)[0])
        times["meshlab"].append(meshlab(*n)[0])
    total = sum(n)
    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"A {a} ({fa} faces), B {b} ({fb} faces), {n[0]} + {n[1]} = {total} samples, "
          f"{args.reps} repetitions, {os.cpu_count()} cores")
    for k in ("ours", "ours-1", "meshlab"):
        print(f"  {k:8s} median {med[k]:7.3f} s  {total / med[k]:.3e} samples/s  "
              f"(all: {', '.join(f'{x:.3f}' for x in times[k])})")
    print(f"  MeshLab / ours (all cores): {med['meshlab'] / med['ours']:.2f}x; "
          f"MeshLab / ours (1 thread): {med['meshlab'] / med['ours-1']:.2f}x")


if __name__ == "__main__":
    main()
