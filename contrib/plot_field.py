#!/usr/bin/python3
"""Renders a 2D pfem_cut snapshot (nodes-NNNNN.csv + cells-NNNNN.csv, written
with 'Output/Write CSV snapshots = true') as a PNG, coloured by a field.

usage: plot_field.py OUTPUT_DIR STEP FIELD PNG [--title T] [--deformed]
FIELD: a node column (pressure, ux, uy, temperature, ...) or a cell column
(von_mises, equivalent_plastic_strain, equivalent_plastic_strain_rate, ...).
"""
import argparse
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(v) for v in r] for r in rows[1:]]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out_dir")
    ap.add_argument("step", type=int)
    ap.add_argument("field")
    ap.add_argument("png")
    ap.add_argument("--title", default=None)
    ap.add_argument("--scale", type=float, default=1.0, help="divide the field by this")
    ap.add_argument("--unit", default="")
    ap.add_argument("--tool", default=None, help="tool outline CSV (x,y) to draw")
    a = ap.parse_args()
    nh, nodes = read(os.path.join(a.out_dir, "nodes-%05d.csv" % a.step))
    ch, cells = read(os.path.join(a.out_dir, "cells-%05d.csv" % a.step))
    x = [1e3 * n[0] for n in nodes]
    y = [1e3 * n[1] for n in nodes]
    tri = mtri.Triangulation(x, y, [[int(c[0]), int(c[1]), int(c[2])] for c in cells])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    if a.field in nh:
        k = nh.index(a.field)
        pc = ax.tripcolor(tri, [n[k] / a.scale for n in nodes], shading="gouraud", cmap="jet")
    elif a.field in ch:
        k = ch.index(a.field)
        pc = ax.tripcolor(tri, facecolors=[c[k] / a.scale for c in cells], cmap="jet")
    else:
        raise SystemExit("unknown field %s; nodes: %s; cells: %s" % (a.field, nh, ch))
    ax.triplot(tri, color="k", lw=0.1, alpha=0.3)
    if a.tool and os.path.exists(a.tool):
        th, tool = read(a.tool)
        ax.fill([1e3 * t[0] for t in tool], [1e3 * t[1] for t in tool], color="0.6", ec="k", lw=0.8)
    fig.colorbar(pc, ax=ax, label=a.field + (" [%s]" % a.unit if a.unit else ""))
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(a.title or "%s, step %d" % (a.field, a.step))
    fig.tight_layout()
    fig.savefig(a.png, dpi=130)


if __name__ == "__main__":
    main()
