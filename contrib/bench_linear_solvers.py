#!/usr/bin/python3
"""The linear solvers of the u-p Newton tangent against the problem size.

Runs `prm/cut2d.prm` and `prm/cut3d.prm` with uniform particles (refinement
off) at particle counts N from about 1e3 up, a few steps each (the start of
the cut: the first two steps have no contact), once per `Solver/Linear
solver` (umfpack, direct = Amesos/MUMPS, amg = block-preconditioned GMRES),
one run at a time, single-threaded, and writes the measured section of
doc/linear_solvers.md: linear-solve time per Newton iteration, Newton
iterations, GMRES iterations per solve, peak memory, power-law fits in N and
the crossover N between the direct solvers and amg, with the machine's load.

  /usr/bin/python3 contrib/bench_linear_solvers.py --binary build/pfem_cut --outdir RUNS
  /usr/bin/python3 contrib/bench_linear_solvers.py --binary build/pfem_cut --outdir RUNS --reuse   # re-render

A run that exceeds --timeout or --max-rss-gb is stopped and reported as such.
"""
import argparse
import csv
import datetime
import json
import math
import os
import re
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_cut import LINEAR_SOLVERS_BEGIN, LINEAR_SOLVERS_END, fit_power, loadavg, machine_info  # noqa: E402

SCENES = {2: ("prm/cut2d.prm", (3.7, 1.8)), 3: ("prm/cut3d.prm", (3.7, 1.8, 0.3))}
SOLVERS = ["umfpack", "direct", "amg"]
COMMON = {"Output/Output interval": "0", "Output/Write CSV snapshots": "false", "Output/Write HDF5": "false",
          "Output/Quiet": "true", "Remeshing/Adaptive refinement": "false", "Solver/Threads": "1"}
BEGIN, END = "<!-- measured: begin (contrib/bench_linear_solvers.py) -->", "<!-- measured: end -->"


def subdivisions_for_n(dim, n_target):
    """Cells per direction at the block's aspect (cubic cells) whose particle
    count prod(n_i + 1) is closest to n_target in log."""
    sizes = SCENES[dim][1]
    best = None
    for k in range(1, 4000):
        h = sizes[0] / k
        n = [max(1, round(s / h)) for s in sizes]
        count = math.prod(c + 1 for c in n)
        d = abs(math.log(count / n_target))
        if best is None or d < best[0]:
            best = (d, n, count)
        if count > 4 * n_target:
            break
    return best[1], best[2]


def run_dir(outdir, dim, n_target, solver):
    return os.path.join(outdir, "d%d_N%d_%s" % (dim, n_target, solver))


def run_one(args, dim, n_target, solver):
    d = run_dir(args.outdir, dim, n_target, solver)
    cells, _ = subdivisions_for_n(dim, n_target)
    sets = dict(COMMON)
    sets.update({"Geometry/Subdivisions": ", ".join(map(str, cells)), "Time/Number of steps": str(args.steps),
                 "Solver/Linear solver": solver, "Output/Output directory": d})
    cmd = [args.binary, SCENES[dim][0]] + sum((["--set", "%s=%s" % kv] for kv in sets.items()), [])
    if args.cpu:
        cmd = ["taskset", "-c", args.cpu] + cmd
    result = {"dim": dim, "n_target": n_target, "solver": solver, "cells": "x".join(map(str, cells)),
              "command": " ".join(cmd)}
    if args.reuse and os.path.exists(os.path.join(d, "bench.json")):
        with open(os.path.join(d, "bench.json")) as f:
            r = json.load(f)
        if "utc_end" not in r:  # a record without times: the file's own time
            end = os.path.getmtime(os.path.join(d, "bench.json"))
            r["utc_start"], r["utc_end"] = [datetime.datetime.utcfromtimestamp(t).strftime("%Y-%m-%d %H:%M")
                                            for t in (end - r["wall"], end)]
        return r
    os.makedirs(d, exist_ok=True)
    env = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", DEAL_II_NUM_THREADS="1")
    load_before = loadavg()[0]
    start = time.time()
    with open(os.path.join(d, "log.txt"), "w") as log:
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
        status, peak_kb, stopped = None, 0, ""
        while status is None:
            time.sleep(0.5)
            try:
                with open("/proc/%d/status" % proc.pid) as f:
                    m = re.search(r"VmHWM:\s+(\d+)", f.read())
                    peak_kb = max(peak_kb, int(m.group(1)) if m else 0)
            except OSError:
                pass
            if time.time() - start > args.timeout:
                stopped = "timeout (%g s)" % args.timeout
            elif peak_kb > args.max_rss_gb * 1024 ** 2:
                stopped = "memory (%g GB)" % args.max_rss_gb
            if stopped:
                proc.kill()
            status = proc.poll()
    result.update(utc_start=datetime.datetime.utcfromtimestamp(start).strftime("%Y-%m-%d %H:%M"),
                  utc_end=datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M"),
                  wall=time.time() - start, peak_rss_mb=peak_kb / 1024, exit_code=status, stopped=stopped,
                  load_before=load_before, load_after=loadavg()[0])
    summary = os.path.join(d, "summary.json")
    if status == 0 and os.path.exists(summary):
        with open(summary) as f:
            s = json.load(f)
        with open(os.path.join(d, "forces.csv")) as f:
            last = list(csv.DictReader(f))[-1]
        result.update(
            particles=s["n_nodes"], dofs=s["n_dofs"], newton=s["newton_iterations_total"],
            solve_s=s["phase_seconds"]["linear solve"], assembly_s=s["phase_seconds"]["assembly"],
            program_wall_s=s["wall_seconds"], amg_gmres=s.get("amg_gmres_iterations", 0),
            amg_solves=s.get("amg_solves", 0), amg_setups=s.get("amg_setups", 0),
            amg_fallbacks=s.get("amg_fallbacks_to_factorization", 0),
            amg_setup_s=s.get("amg_setup_seconds", 0), amg_gmres_s=s.get("amg_gmres_seconds", 0),
            cutting_force=float(last["cutting_force"]), feed_force=float(last["feed_force"]))
    with open(os.path.join(d, "bench.json"), "w") as f:
        json.dump(result, f, indent=1)
    return result


def ok(r):
    return r.get("exit_code") == 0 and "solve_s" in r


def per_iteration(r):
    return r["solve_s"] / r["newton"]


def crossover(rows_a, rows_b):
    """N where the per-iteration times of the two series cross (log-log
    interpolation between the neighbouring sizes), or a bound."""
    pairs = [(a["particles"], per_iteration(a), per_iteration(b)) for a in rows_a for b in rows_b
             if a["n_target"] == b["n_target"]]
    pairs.sort()
    if not pairs:
        return "–"
    sign = [math.log(tb / ta) for _, ta, tb in pairs]  # > 0: a faster
    for (n0, _, _), (n1, _, _), s0, s1 in zip(pairs, pairs[1:], sign, sign[1:]):
        if s0 > 0 >= s1:
            return "%.3g" % math.exp(math.log(n0) + (math.log(n1) - math.log(n0)) * s0 / (s0 - s1))
    return ("above %d (not reached)" % pairs[-1][0]) if sign[-1] > 0 else ("below %d" % pairs[0][0])


def write_between(path, begin, end, text):
    """Replaces what lies between the markers `begin` and `end` of the page
    at `path` (appends both with the text if the page has none)."""
    page = open(path).read() if os.path.exists(path) else ""
    if begin in page and end in page:
        head, rest = page.split(begin, 1)
        tail = rest.split(end, 1)[1]
    else:
        head, tail = page.rstrip("\n") + "\n\n", "\n"
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(head + begin + "\n" + text + "\n" + end + tail)
    os.replace(tmp, path)


def fits_and_crossovers(results, args):
    """The power-law fits and the crossover table (both pages)."""
    out = ["Power-law fits of the linear-solve time per Newton iteration, t = a N^b (least squares in "
           "log–log over the completed runs of each solver; N = particles at the end):", "",
           "| dim | solver | exponent b | a [s] | runs | N range |", "|---|---|---|---|---|---|"]
    for dim in args.dims:
        for solver in SOLVERS:
            rows = [r for r in results if r["dim"] == dim and r["solver"] == solver and ok(r)]
            if len(rows) < 2:
                continue
            b, a = fit_power([r["particles"] for r in rows], [per_iteration(r) for r in rows])
            out.append("| %d | %s | **%.2f** | %.3g | %d | %d–%d |" % (
                dim, solver, b, a, len(rows), min(r["particles"] for r in rows), max(r["particles"] for r in rows)))
    out += ["", "Crossover N (particles) where `amg` becomes faster per Newton iteration than the direct solver:",
            "", "| dim | against umfpack | against direct (MUMPS) |", "|---|---|---|"]
    for dim in args.dims:
        series = {s: [r for r in results if r["dim"] == dim and r["solver"] == s and ok(r)] for s in SOLVERS}
        out.append("| %d | %s | %s |" % (dim, crossover(series["umfpack"], series["amg"]),
                                        crossover(series["direct"], series["amg"])))
    return out


def render(results, args):
    out = []
    started = min(r.get("utc_start", "?") for r in results)
    finished = max(r.get("utc_end", "?") for r in results)
    mi = machine_info()
    m = "%s, `nproc` = %s, %s RAM" % (mi["model"], mi["nproc"], mi["mem"])
    out.append("* machine: %s; runs one at a time, each single-threaded (`Solver/Threads = 1`, "
               "OMP/OpenBLAS threads 1)%s." % (m, ", pinned with taskset to core %s" % args.cpu if args.cpu else ""))
    out.append("* date (UTC): %s – %s; 1-min load average before/after each run in the table (1 = the run "
               "itself)." % (started, finished))
    out.append("* binary: `%s`, built from commit %s; %d steps per run (steps 1–2 without contact); "
               "`Remeshing/Adaptive refinement = false`, the scenes' other settings as shipped."
               % (args.binary_shown, args.commit, args.steps))
    out.append("")
    out.append("| dim | N (particles) | DoFs | solver | Newton its | linear solve / it [s] | GMRES its / solve "
               "| AMG setups / solves | setup share | fallbacks | peak RSS [MB] | wall [s] | Fc vs umfpack | load |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        if not ok(r):
            out.append("| %d | ≈%d (%s cells) | – | %s | – | %s | – | – | – | – | %.0f | %.0f | – | %.1f/%.1f |" % (
                r["dim"], r["n_target"], r["cells"], r["solver"],
                "stopped: " + r["stopped"] if r.get("stopped") else "failed (exit %s)" % r.get("exit_code"),
                r["peak_rss_mb"], r["wall"], r["load_before"], r["load_after"]))
            continue
        amg = r["solver"] == "amg"
        ref = [q for q in results if ok(q) and q["solver"] == "umfpack" and q["dim"] == r["dim"]
               and q["n_target"] == r["n_target"]]
        dfc = "%.1e" % abs(r["cutting_force"] / ref[0]["cutting_force"] - 1) if ref and r is not ref[0] else "–"
        out.append("| %d | %d | %d | %s | %d | %.4g | %s | %s | %s | %s | %.0f | %.1f | %s | %.1f/%.1f |" % (
            r["dim"], r["particles"], r["dofs"], r["solver"], r["newton"], per_iteration(r),
            "%.1f" % (r["amg_gmres"] / r["amg_solves"]) if amg else "–",
            "%d / %d" % (r["amg_setups"], r["amg_solves"]) if amg else "–",
            "%.0f%%" % (100 * r["amg_setup_s"] / max(r["solve_s"], 1e-30)) if amg else "–",
            r["amg_fallbacks"] if amg else "–", r["peak_rss_mb"], r["wall"], dfc,
            r["load_before"], r["load_after"]))
    out.append("")
    out += fits_and_crossovers(results, args)
    out.append("")
    out.append("Fc vs umfpack: relative difference of the last step's cutting force to the umfpack run of the "
               "same N. The solvers agree to the Newton tolerance, not to round-off: amg solves each Newton "
               "correction to 0.1 times the Newton residual, and a different last iterate is accepted.")
    return "\n".join(out)


def plot(results, args, path):
    """Linear-solve time per Newton iteration against N, both dimensions."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(args.dims), figsize=(5.5 * len(args.dims), 4.2), squeeze=False)
    for ax, dim in zip(axes[0], args.dims):
        for solver, marker in zip(SOLVERS, "osD"):
            rows = sorted((r for r in results if r["dim"] == dim and r["solver"] == solver and ok(r)),
                          key=lambda r: r["particles"])
            if rows:
                ax.loglog([r["particles"] for r in rows], [per_iteration(r) for r in rows], marker=marker,
                          label=solver)
        ax.set_title("%dD" % dim)
        ax.set_xlabel("particles N")
        ax.set_ylabel("linear solve per Newton iteration [s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--binary", required=True)
    p.add_argument("--outdir", required=True)
    p.add_argument("--doc", default="doc/linear_solvers.md")
    p.add_argument("--performance-doc", default="doc/performance.md",
                   help="the page that gets the fits and crossovers too")
    p.add_argument("--dims", default="2,3")
    p.add_argument("--sizes2", default="1000,3000,10000,30000,100000")
    p.add_argument("--sizes3", default="1000,3000,10000,30000,100000,300000")
    p.add_argument("--solvers", default=",".join(SOLVERS))
    p.add_argument("--amg-only-above", type=int, default=10 ** 9,
                   help="sizes above this run amg only (the direct solvers run out of time or memory)")
    p.add_argument("--steps", type=int, default=5)
    p.add_argument("--timeout", type=float, default=1800)
    p.add_argument("--max-rss-gb", type=float, default=20)
    p.add_argument("--cpu", default="", help="pin the runs with taskset -c CPU")
    p.add_argument("--reuse", action="store_true", help="keep the runs that have a bench.json")
    p.add_argument("--commit", default="", help="the commit the binary was built from (default: HEAD)")
    args = p.parse_args()
    args.dims = [int(x) for x in args.dims.split(",")]
    args.binary_shown = os.path.relpath(args.binary) if not os.path.isabs(args.binary) else "build/pfem_cut"
    if not args.commit:
        args.commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                                     text=True).stdout.strip()
    results = []
    for dim in args.dims:
        for n in [int(x) for x in getattr(args, "sizes%d" % dim).split(",")]:
            for solver in args.solvers.split(","):
                if n > args.amg_only_above and solver != "amg":
                    continue
                r = run_one(args, dim, n, solver)
                results.append(r)
                print("%dD N=%d %s: %s" % (dim, n, solver, ("%.3g s/it, %d Newton" % (
                    per_iteration(r), r["newton"])) if ok(r) else (r.get("stopped") or "failed")), flush=True)
    with open(os.path.join(args.outdir, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    section = render(results, args)
    figure = os.path.join(os.path.dirname(args.doc), "figures", "linear_solvers.png")
    os.makedirs(os.path.dirname(figure), exist_ok=True)
    plot(results, args, figure)
    section += "\n\n![linear solve per Newton iteration against N](figures/linear_solvers.png)"
    write_between(args.doc, BEGIN, END, section)
    summary = ["## Linear solvers against N", "",
               "From `contrib/bench_linear_solvers.py` (the first steps of `prm/cut2d.prm` and `prm/cut3d.prm` "
               "with uniform particles, one solver at a time, single-threaded; the runs, the method and what "
               "`Solver/Linear solver = auto` picks: `doc/linear_solvers.md`; dates %s – %s)." % (
                   min(r.get("utc_start", "?") for r in results), max(r.get("utc_end", "?") for r in results)),
               ""] + fits_and_crossovers(results, args)
    write_between(args.performance_doc, LINEAR_SOLVERS_BEGIN, LINEAR_SOLVERS_END, "\n".join(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
