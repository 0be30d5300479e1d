#!/usr/bin/python3
"""Figures of doc/cutting3d.md: the front face (z = 0) of a 3D cut next to a
2D cut, coloured by a node field, and the force histories (3D scaled to 1 mm
of thickness).

usage: plot_cut3d.py chip OUT3D STEP3D OUT2D STEP2D FIELD PNG
       plot_cut3d.py forces PNG LABEL:OUTDIR:SCALE [LABEL:OUTDIR:SCALE ...]
(snapshots written with 'Output/Write CSV snapshots = true'; SCALE multiplies
the forces, e.g. 1e-3/thickness for a 3D slice.)
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def front_face(out, step, field):
    nodes = rows(os.path.join(out, "nodes-%05d.csv" % step))
    cells = rows(os.path.join(out, "cells-%05d.csv" % step))
    x = [float(n["x"]) * 1e3 for n in nodes]
    y = [float(n["y"]) * 1e3 for n in nodes]
    v = [float(n[field]) for n in nodes]
    if "z" in nodes[0]:
        on = [abs(float(n["z"])) < 1e-9 for n in nodes]
        tris = []
        for c in cells:
            t = [int(c["v%d" % k]) for k in range(4)]
            for skip in range(4):
                f = [t[k] for k in range(4) if k != skip]
                if all(on[i] for i in f):
                    tris.append(f)
    else:
        tris = [[int(c["v%d" % k]) for k in range(3)] for c in cells]
    return mtri.Triangulation(x, y, tris), v


def chip(out3, s3, out2, s2, field, png):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), constrained_layout=True)
    vmin, vmax = None, None
    data = [front_face(out3, s3, field), front_face(out2, s2, field)]
    vmin = min(min(d[1]) for d in data)
    vmax = max(max(d[1]) for d in data)
    for ax, (tri, v), out, step, title in zip(axes, data, (out3, out2), (s3, s2),
                                             ("3D, front face z = 0", "2D, same particle spacing")):
        pc = ax.tripcolor(tri, v, shading="gouraud", cmap="inferno", vmin=vmin, vmax=vmax)
        ax.triplot(tri, lw=0.15, color="k", alpha=0.4)
        tool = os.path.join(out, "tool-%05d.csv" % step)
        if os.path.exists(tool):
            t = rows(tool)
            ax.plot([float(r["x"]) * 1e3 for r in t], [float(r["y"]) * 1e3 for r in t], "c-", lw=1.5)
        ax.set_aspect("equal")
        ax.set_xlim(-0.2, 4.2)
        ax.set_ylim(0, 3.4)
        ax.set_title(title)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
    fig.colorbar(pc, ax=axes, label=field)
    fig.savefig(png, dpi=130)


def forces(png, specs):
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    for spec in specs:
        label, out, scale = spec.rsplit(":", 2)
        r = rows(os.path.join(out, "forces.csv"))
        d = [float(x["tool_displacement"]) * 1e3 for x in r]
        for ax, k in zip(axes, ("cutting_force", "feed_force")):
            ax.plot(d, [float(x[k]) * float(scale) for x in r], lw=1, label=label)
    for ax, k in zip(axes, ("cutting force", "feed force")):
        ax.set_xlabel("tool displacement [mm]")
        ax.set_ylabel(k + " per 1 mm thickness [N]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.savefig(png, dpi=130)


if __name__ == "__main__":
    if sys.argv[1] == "chip":
        chip(sys.argv[2], int(sys.argv[3]), sys.argv[4], int(sys.argv[5]), sys.argv[6], sys.argv[7])
    else:
        forces(sys.argv[2], sys.argv[3:])
