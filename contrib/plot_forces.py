#!/usr/bin/python3
"""Plots cutting and feed force against tool displacement from one or more
pfem_cut forces.csv files (like Figure 6 of the paper).

usage: plot_forces.py FORCES.csv [FORCES2.csv ...] OUTPUT.png [--labels a,b]
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("files", nargs="+", help="forces.csv files, then the PNG")
    ap.add_argument("--labels", default=None)
    ap.add_argument("--title", default="Cutting and feed force")
    a = ap.parse_args()
    *inputs, png = a.files
    labels = a.labels.split(",") if a.labels else inputs
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for path, label in zip(inputs, labels):
        with open(path) as f:
            rows = list(csv.DictReader(f))
        d = [1e3 * float(r["tool_displacement"]) for r in rows]
        ax.plot(d, [float(r["cutting_force"]) for r in rows], "-", label="cutting force " + label)
        ax.plot(d, [float(r["feed_force"]) for r in rows], "--", label="feed force " + label)
    ax.set_xlabel("tool displacement [mm]")
    ax.set_ylabel("force [N]")
    ax.set_title(a.title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=130)


if __name__ == "__main__":
    main()
