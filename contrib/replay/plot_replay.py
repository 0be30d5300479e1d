#!/usr/bin/python3
"""Draws a failed remesh: the mesh before (grey, from failed_remesh.txt) and
the mesh the remesher made of it (pfem_cut_replay_remesh's MESH.csv, blue
edges), with the cells of the new mesh whose centroid lies outside the old
one filled red (material the alpha-shape added), 2D only.

  /usr/bin/python3 contrib/replay/plot_replay.py failed_remesh.txt mesh.csv out.png [xmin xmax ymin ymax]
"""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.path import Path
from matplotlib.collections import PolyCollection


def read_dump(path):
    pts, cells, mode = [], [], None
    for line in open(path):
        if line.startswith("#"):
            continue
        w = line.split()
        if w[0] in ("particles", "previous_cells"):
            mode = w[0]
            continue
        if mode == "particles":
            pts.append((float(w[0]), float(w[1])))
        else:
            cells.append(tuple(int(v) for v in w))
    return pts, cells


def read_mesh(path):
    pts, cells, mode = [], [], None
    for line in open(path):
        if line.startswith("# vertices"):
            mode = "v"
        elif line.startswith("# cells"):
            mode = "c"
        elif mode == "v":
            x, y = line.split()
            pts.append((float(x), float(y)))
        else:
            cells.append(tuple(int(v) for v in line.split()))
    return pts, cells


def main():
    old_pts, old_cells = read_dump(sys.argv[1])
    new_pts, new_cells = read_mesh(sys.argv[2])
    old_tris = [[old_pts[v] for v in c] for c in old_cells]
    paths = [Path(t) for t in old_tris]
    added = []
    for c in new_cells:
        t = [new_pts[v] for v in c]
        g = (sum(p[0] for p in t) / 3, sum(p[1] for p in t) / 3)
        if not any(p.contains_point(g) for p in paths):
            added.append(t)
    fig, ax = plt.subplots(figsize=(10, 7))
    ax.add_collection(PolyCollection(old_tris, facecolor="0.85", edgecolor="0.6", linewidth=0.3))
    ax.add_collection(PolyCollection([[new_pts[v] for v in c] for c in new_cells], facecolor="none",
                                     edgecolor="C0", linewidth=0.4))
    ax.add_collection(PolyCollection(added, facecolor="red", alpha=0.6, edgecolor="red"))
    xs = [p[0] for p in old_pts]
    ys = [p[1] for p in old_pts]
    if len(sys.argv) >= 8:
        ax.set_xlim(float(sys.argv[4]), float(sys.argv[5]))
        ax.set_ylim(float(sys.argv[6]), float(sys.argv[7]))
    else:
        ax.set_xlim(min(xs), max(xs))
        ax.set_ylim(min(ys), max(ys))
    ax.set_aspect("equal")
    ax.set_title("%d cells added outside the previous mesh (red)" % len(added))
    fig.savefig(sys.argv[3], dpi=130)
    print("%d new cells outside the previous mesh" % len(added))


main()
