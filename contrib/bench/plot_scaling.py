#!/usr/bin/python3
"""Plot remesh time vs particle count and fit t = a N^p (doc/pfem.md)."""
import csv, sys, math
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
fig, ax = plt.subplots(figsize=(6, 4.2))
for dim, marker in (("2", "o"), ("3", "s")):
    r = [x for x in rows if x["dim"] == dim]
    if not r:
        continue
    N = [float(x["particles"]) for x in r]
    t = [float(x["seconds_total"]) for x in r]
    # least-squares fit of log t = log a + p log N on the points with N >= 1e4
    pts = [(math.log(n), math.log(s)) for n, s in zip(N, t) if n >= 9e3]
    if len(pts) >= 2:
        mx = sum(p[0] for p in pts) / len(pts); my = sum(p[1] for p in pts) / len(pts)
        p = sum((a - mx) * (b - my) for a, b in pts) / sum((a - mx) ** 2 for a, _ in pts)
        a = math.exp(my - p * mx)
        print(f"{dim}D: t = {a:.3e} N^{p:.3f}")
        ax.loglog(N, [a * n ** p for n in N], "--", lw=0.8, color="gray")
        label = f"{dim}D (fit N^{p:.2f})"
    else:
        label = f"{dim}D"
    ax.loglog(N, t, marker + "-", label=label)
ax.set_xlabel("particles N")
ax.set_ylabel("remesh wall time [s]")
ax.set_title("Remesher: Delaunay + alpha-shape + quality control")
ax.grid(True, which="both", lw=0.3)
ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
