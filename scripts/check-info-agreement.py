#!/usr/bin/env python3
"""Checks `densify info --json` against independent counts on real meshes.

Usage: scripts/check-info-agreement.py [DENSIFY_BINARY] [MESH_DIR ...]
(defaults: target/release/densify, ../shared/meshes and ../shared/meshes/ipbench/models
next to the repository, or /work/shared/...).

Independent counts:
  * the statistics table in the meshes' SOURCES.md (computed with no welding);
  * a separate computation here: OBJ parsed by a few lines of Python (positions by `v`
    line, polygons fanned), OFF/PLY loaded by trimesh with process=False, then numpy /
    trimesh.graph / networkx for edges, boundary and non-manifold edges, vertex-connected
    components, boundary-edge-graph components and the Euler characteristic.

Definitions that legitimately differ are reported as such, not as disagreements:
  * non-manifold vertices: densify counts every vertex on a non-manifold edge plus
    every vertex whose faces form several fans; SOURCES.md (like MeshLab) counts only
    the latter among vertices not on non-manifold edges.
  * boundary loops: densify walks boundary half-edges around each wedge of faces, so a
    boundary that touches itself at a pinched vertex counts as the loops a walk around
    the surface sees; the connected components of the boundary-edge graph merge them.
    The two agree wherever no boundary vertex is non-manifold.
Needs: pip install trimesh numpy networkx (scripts/test-all does not run this check; it
reads /work/shared, which the test suite must not).
"""
import json
import os
import re
import subprocess
import sys

import networkx as nx
import numpy as np
import trimesh

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def find_shared():
    for cand in [os.path.join(REPO, "..", "shared", "meshes"), "/work/shared/meshes"]:
        if os.path.isdir(cand):
            return os.path.normpath(cand)
    sys.exit("cannot find the shared meshes folder; pass it as an argument")


def load_obj(path):
    """Positions in `v` order and fanned triangles of position indices."""
    pos, faces = [], []
    with open(path, "rb") as f:
        for raw in f:
            t = raw.split(b"#")[0].split()
            if not t:
                continue
            if t[0] == b"v":
                pos.append([float(x) for x in t[1:4]])
            elif t[0] == b"f":
                idx = []
                for c in t[1:]:
                    i = int(c.split(b"/")[0])
                    idx.append(i - 1 if i > 0 else len(pos) + i)
                for k in range(2, len(idx)):
                    faces.append([idx[0], idx[k - 1], idx[k]])
    return np.array(pos, dtype=np.float64).reshape(-1, 3), np.array(faces, dtype=np.int64).reshape(-1, 3)


def load(path):
    if path.endswith(".obj"):
        return load_obj(path)
    m = trimesh.load(path, process=False, maintain_order=True, force="mesh")
    return np.asarray(m.vertices), np.asarray(m.faces, dtype=np.int64)


def independent(v, f):
    nv = len(v)
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    e = e[e[:, 0] != e[:, 1]]
    # An edge repeated within one degenerate face counts once for that face.
    fid = np.tile(np.arange(len(f)), 3)[(np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)[:, 0]
                                         != np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)[:, 1])]
    pairs = np.unique(np.column_stack([e, fid]), axis=0)
    uniq, counts = np.unique(pairs[:, :2], axis=0, return_counts=True)
    boundary = uniq[counts == 1]
    referenced = np.unique(f)
    comps = trimesh.graph.connected_components(uniq, nodes=referenced, min_len=1)
    g = nx.Graph()
    g.add_edges_from(map(tuple, boundary))
    # Non-manifold vertices: on an edge with 3+ faces, or whose faces split into
    # several fans (faces around v joined when they share an edge v-w).
    on_nm_edge = set(uniq[counts > 2].ravel().tolist())
    vf = {}
    for fi, tri in enumerate(f.tolist()):
        for v_ in set(tri):
            vf.setdefault(v_, []).append(fi)
    split_fan = set()
    fl = f.tolist()
    for v_, fs in vf.items():
        if len(fs) < 2:
            continue
        fan = nx.Graph()
        fan.add_nodes_from(fs)
        by_w = {}
        for fi in fs:
            for w in set(fl[fi]) - {v_}:
                by_w.setdefault(w, []).append(fi)
        for group in by_w.values():
            fan.add_edges_from(zip(group, group[1:]))
        if nx.number_connected_components(fan) > 1:
            split_fan.add(v_)
    return {
        "vertices": nv,
        "faces": len(f),
        "edges": len(uniq),
        "boundary_edges": int(len(boundary)),
        "non_manifold_edges": int((counts > 2).sum()),
        "components": len(comps),
        "boundary_graph_components": nx.number_connected_components(g),
        "euler_characteristic": int(len(referenced) - len(uniq) + len(f)),
        "non_manifold_vertices": len(on_nm_edge | split_fan),
        "split_fan_vertices_off_nm_edges": len(split_fan - on_nm_edge),
    }


def parse_sources(path):
    """file stem -> dict of counts from SOURCES.md tables."""
    out = {}
    if not os.path.exists(path):
        return out
    for line in open(path, encoding="utf-8"):
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) < 4 or not re.fullmatch(r"\d+", cells[-1] or "x"):
            continue
        name = cells[0]
        nums = [c for c in cells if re.fullmatch(r"\d+", c)]
        topo = next((c for c in cells if "watertight" in c or "open" in c or "closed" in c), "")
        if len(nums) < 3:
            continue
        d = {"vertices": int(nums[0]), "faces": int(nums[1])}
        m = re.search(r"(\d+) boundary loops? \((\d+) edges\)", topo)
        d["boundary_loops"], d["boundary_edges"] = (int(m[1]), int(m[2])) if m else (0, 0)
        m = re.search(r"(\d+) components", topo)
        d["components"] = int(m[1]) if m else 1
        m = re.search(r"(\d+) non-manifold edges", topo)
        d["non_manifold_edges"] = int(m[1]) if m else 0
        m = re.search(r"(\d+) non-manifold vertices", topo)
        d["non_manifold_vertices"] = int(m[1]) if m else 0
        m = re.search(r"genus (\d+)", topo)
        if m:
            d["genus"] = int(m[1])
        # Top-level rows name the file; ipbench rows name the model only.
        out[name if "." in name else "ipbench/" + name + ".off"] = d
    return out


def main():
    args = sys.argv[1:]
    binary = os.path.join(REPO, "target", "release", "densify")
    if args and os.path.isfile(args[0]):
        binary = args.pop(0)
    if not os.path.exists(binary) and os.environ.get("CARGO_TARGET_DIR"):
        binary = os.path.join(os.environ["CARGO_TARGET_DIR"], "release", "densify")
    shared = find_shared()
    dirs = args or [shared, os.path.join(shared, "ipbench", "models")]
    table = parse_sources(os.path.join(shared, "SOURCES.md"))
    files = sorted(os.path.join(d, n) for d in dirs for n in os.listdir(d)
                   if n.rsplit(".", 1)[-1] in ("obj", "off", "ply"))
    bad = 0
    explained = 0
    print(f"{'mesh':24} {'V':>6} {'F':>6} {'bE':>5} {'loops':>5} {'nmE':>4} {'nmV':>4} {'comp':>4} {'genus':>5}  verdict")
    for path in files:
        stem = os.path.splitext(os.path.basename(path))[0]
        r = subprocess.run([binary, "info", "--json", path], capture_output=True, text=True)
        if r.returncode not in (0, 1) or not r.stdout:
            print(f"{stem:24} densify failed: {r.stderr.strip()}")
            bad += 1
            continue
        ours = json.loads(r.stdout)
        ind = independent(*load(path))
        notes, errors = [], []
        for k in ["vertices", "faces", "edges", "boundary_edges", "non_manifold_edges", "components",
                  "euler_characteristic", "non_manifold_vertices"]:
            if ours[k] != ind[k]:
                errors.append(f"{k}: densify {ours[k]} vs independent {ind[k]}")
        key = os.path.basename(path)
        if os.path.basename(os.path.dirname(path)) == "models":
            key = "ipbench/" + key
        src = table.get(key)
        if src:
            for k in ["vertices", "faces", "boundary_edges", "non_manifold_edges", "non_manifold_vertices",
                      "components"]:
                if ours[k] == src[k]:
                    continue
                if k == "non_manifold_vertices" and src[k] == ind["split_fan_vertices_off_nm_edges"]:
                    notes.append(f"{k}: densify {ours[k]} vs SOURCES.md {src[k]} (SOURCES.md leaves out "
                                 f"the {ours[k] - src[k]} vertices on non-manifold edges: definition differs)")
                else:
                    errors.append(f"{k}: densify {ours[k]} vs SOURCES.md {src[k]}")
            if "genus" in src and ours["genus"] != src["genus"]:
                errors.append(f"genus: densify {ours['genus']} vs SOURCES.md {src['genus']}")
        loops_ref = [("SOURCES.md", src["boundary_loops"])] if src else []
        loops_ref.append(("boundary-graph components", ind["boundary_graph_components"]))
        for what, n in loops_ref:
            if ours["boundary_loops"] != n:
                msg = f"boundary_loops: densify {ours['boundary_loops']} vs {what} {n}"
                if ours["non_manifold_vertices"] > 0:
                    notes.append(msg + " (pinched boundary vertices: definition differs)")
                else:
                    errors.append(msg)
        verdict = "ok" if not errors and not notes else ("EXPLAINED" if not errors else "DISAGREE")
        bad += bool(errors)
        explained += bool(notes) and not errors
        g = ours["genus"] if ours["genus"] is not None else "-"
        print(f"{stem:24} {ours['vertices']:6} {ours['faces']:6} {ours['boundary_edges']:5} "
              f"{ours['boundary_loops']:5} {ours['non_manifold_edges']:4} {ours['non_manifold_vertices']:4} "
              f"{ours['components']:4} {g:>5}  {verdict}")
        for m in errors + notes:
            print(f"{'':26}{m}")
    print(f"\n{len(files)} meshes: {len(files) - bad - explained} agree, {explained} differ only by "
          f"definition, {bad} disagree")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
