#!/usr/bin/python3
"""Speed against error for the 2D cutting scene.

One command runs prm/cut2d.prm over a grid
  * initial particle spacings h (uniform particles, TOL refinement off),
  * the same spacings with TOL refinement on,
  * time-step sizes at one spacing (same tool travel),
  * an N-scaling series: a few steps of the same scene at particle counts
    N = (nx+1)(ny+1) of about 1e3 ... 1e5 (time per step, linear solve and
    assembly per Newton iteration, remeshing per remesh, power-law fits),
  * a solvers series: does a parallel direct solver help?  UMFPACK with the
    system (serial) OpenBLAS and with the pthread OpenBLAS at 1/2 threads,
    Amesos MUMPS at OMP_NUM_THREADS = 1/2 and with the pthread OpenBLAS, on a
    small and a large 2D system and a 3D one (linear solve per Newton
    iteration, wall, cutting force; each variant twice, alternating),
  * a replicas series: every spacing on several jittered lattices
    (Geometry/Jitter = 0.1, Geometry/Jitter seed = 1, 2, ...), whose
    ensemble means and standard errors give the error of a spacing without
    the luck of one particle placement,
records per run wall/CPU time, peak memory, particles/DoFs, Newton
iterations, the per-phase times of summary.json (deal.II TimerOutput
sections and the program's sub-phase accumulators), the steady
cutting/feed force and the maximum temperature, and writes
doc/performance.md, doc/figures/perf_*.png and doc/figures/perf_*.csv.
Every number in the markdown is computed here from the run outputs.

    /usr/bin/python3 contrib/bench_cut.py --quick          # < 10 min
    /usr/bin/python3 contrib/bench_cut.py                  # full grid, 500 steps (> 30 min here)
    /usr/bin/python3 contrib/bench_cut.py --binary /path/to/pfem_cut
    /usr/bin/python3 contrib/bench_cut.py --quick --reuse  # re-render from existing runs
    /usr/bin/python3 contrib/bench_cut.py --quick --reuse --full-dir DIR  # + completed full runs in DIR
    /usr/bin/python3 contrib/bench_cut.py --list           # the full grid with every command line
    /usr/bin/python3 contrib/bench_cut.py --quick --series scaling --threads 1  # only the N series, 1 thread
    /usr/bin/python3 contrib/bench_cut.py --solvers --doc perf.md  # only the solvers series, its own page

Runs are sequential (one pfem_cut at a time); per-run CPU time and peak
memory come from os.wait4 on the child (its own rusage), cross-checked with
resource.getrusage(RUSAGE_CHILDREN) deltas.  The runs of the N-scaling series
print their progress lines (Output/Quiet = false) into a pipe that this script
timestamps line by line: that gives the wall time of every single step.
"""

import argparse
import datetime
import json
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import NullFormatter  # noqa: E402

# The section of doc/performance.md that contrib/bench_linear_solvers.py owns.
LINEAR_SOLVERS_BEGIN = "<!-- linear solvers: begin (contrib/bench_linear_solvers.py) -->"
LINEAR_SOLVERS_END = "<!-- linear solvers: end -->"

BLOCK_X = 3.7  # mm
BLOCK_Y = 1.8  # mm
TRAVEL_MM = 2.22  # 500 × 1.33e-6 s × 3.3333 m/s
DT_NOMINAL = 1.33e-6
TOOL_SPEED = 3.3333  # m/s
STEPS_NOMINAL = 500

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

# Placeholders the page prints for the run directories (--outdir, --full-dir):
# they are machine-specific, the page's commands run from the repo root.
RUNS_PLACEHOLDER = "RUNS"
FULL_RUNS_PLACEHOLDER = "FULL_RUNS"


def shown_path(path, args):
    """path as performance.md prints it: relative to the binary's source tree
    (or to this repo) when inside one, since the page's commands run from the
    repo root; a run directory as RUNS/... or FULL_RUNS/...; anything else by
    its base name only, so that no machine path reaches the page."""
    ap_ = os.path.abspath(path)
    for root, name in ((getattr(args, "outdir", None), RUNS_PLACEHOLDER),
                       (getattr(args, "full_dir", None), FULL_RUNS_PLACEHOLDER)):
        if root and (ap_ == os.path.abspath(root) or ap_.startswith(os.path.abspath(root) + os.sep)):
            rel = os.path.relpath(ap_, os.path.abspath(root))
            return name if rel == "." else name + "/" + rel
    for root in (getattr(args, "tree", None), REPO):
        if root and ap_.startswith(os.path.abspath(root) + os.sep):
            return os.path.relpath(ap_, os.path.abspath(root))
    return os.path.basename(ap_)

# ----------------------------------------------------------------- the grid

# Each variant: spacings [mm] of the uniform and TOL series, the spacing of
# the time-step series and its Δt factors, and the fraction of the 500
# nominal steps (the travel shrinks with it; Δt stays 1.33e-6 s).
# scaling_n: target particle counts of the N-scaling series, run for
# scaling_steps steps each (uniform particles, TOL off, nominal Δt).  The tool
# starts 10 µm from the workpiece and moves 4.4 µm per step, so steps 1–2 have
# no contact; with 5 steps, steps 3–5 do (the harness reads which steps had
# contact from forces.csv rather than assuming it).
VARIANTS = {
    "quick": dict(spacings=[0.2, 0.15, 0.1, 0.075], tol_spacings=[0.2, 0.15, 0.1, 0.075],
                  dt_spacing=0.1, dt_factors=[2.0, 1.0, 0.5], step_fraction=0.16,
                  scaling_n=[1e3, 3e3, 1e4, 3e4], scaling_steps=5,
                  replica_spacings=[0.2, 0.15, 0.1], replica_seeds=[1, 2, 3]),
    "full": dict(spacings=[0.2, 0.15, 0.1, 0.075, 0.05, 0.035, 0.025], tol_spacings=[0.2, 0.15, 0.1],
                 dt_spacing=0.1, dt_factors=[2.0, 1.0, 0.5], step_fraction=1.0,
                 scaling_n=[1e3, 3e3, 1e4, 3e4, 1e5], scaling_steps=5,
                 replica_spacings=[0.2, 0.15, 0.1, 0.075, 0.05], replica_seeds=[1, 2, 3, 4]),
}
SERIES = ("uniform", "tol", "dt", "scaling", "solvers", "replicas")
# ---- the "replicas" series: the steady forces fluctuate with the chip, and
# where the particles happen to sit decides the phase of those fluctuations
# (and which particles the remesher removes).  Each spacing is run on
# several jittered lattices (Geometry/Jitter = REPLICA_JITTER, one
# Geometry/Jitter seed each): statistically equivalent particle placements.
# The ensemble mean and its standard error over the seeds measure the error
# of a spacing without the luck of one placement.
REPLICA_JITTER = 0.1
GRID_SERIES = ("uniform", "tol", "dt")

# ---- the "solvers" series: does a parallel direct solver help?  The same
# scene solved with each variant of the linear solve, everything else equal
# (same binary, scene, Solver/Threads).  The program runs on one MPI rank
# (MPI_COMM_SELF), so "parallel" can only mean threads inside one rank:
# a multithreaded BLAS under UMFPACK/MUMPS, or OpenMP inside MUMPS.
# The pthread OpenBLAS is selected per run via LD_LIBRARY_PATH (Debian's
# libopenblas0-pthread; the system alternative for libblas.so.3 stays as it
# is); the loaded library is checked per variant (LD_DEBUG=libs).
OPENBLAS_PTHREAD_DIR = "/usr/lib/x86_64-linux-gnu/openblas-pthread"
SOLVER_VARIANTS = [
    # key, Solver/Linear solver, BLAS ("system" = what the loader picks by default, i.e. the libblas.so.3
    # alternative; "pthread" = OPENBLAS_PTHREAD_DIR first in LD_LIBRARY_PATH), OPENBLAS_NUM_THREADS,
    # OMP_NUM_THREADS, label
    ("umfpack", "umfpack", "system", 1, 1, "UMFPACK, system BLAS (the default)"),
    ("umfpack-pthread1", "umfpack", "pthread", 1, 1, "UMFPACK, pthread OpenBLAS, 1 thread (control)"),
    ("umfpack-pthread2", "umfpack", "pthread", 2, 1, "UMFPACK, pthread OpenBLAS, 2 threads"),
    ("mumps-omp1", "direct", "system", 1, 1, "MUMPS (Amesos), system BLAS, OMP_NUM_THREADS=1"),
    ("mumps-omp2", "direct", "system", 1, 2, "MUMPS (Amesos), system BLAS, OMP_NUM_THREADS=2"),
    ("mumps-pthread2", "direct", "pthread", 2, 1, "MUMPS (Amesos), pthread OpenBLAS, 2 threads"),
]
SOLVER_BASELINE = "umfpack"
# Scenes of the series: tag, scene file (next to the 2D one), Subdivisions
# (None: the file's own; a number: subdivisions_for_n of that particle count),
# steps (None: the grid's steps of the variant), label.
SOLVER_SCENES = {
    "quick": [("2d_prm", "cut2d.prm", None, None, "2D, the scene file's particles"),
              ("2d_N1e4", "cut2d.prm", 1e4, 5, "2D, N ≈ 1e4 particles"),
              ("3d_prm", "cut3d.prm", None, 5, "3D, the scene file's particles")],
    "full": [("2d_prm", "cut2d.prm", None, None, "2D, the scene file's particles"),
             ("2d_N3e4", "cut2d.prm", 3e4, 5, "2D, N ≈ 3e4 particles"),
             ("3d_h0.075", "cut3d.prm", "49,24,4", 5, "3D, h = 0.075 mm")],
}
SOLVER_REPEATS = 2  # runs per variant and scene, alternating the variants
NOISE = 0.15  # run-to-run spread of wall times on this shared machine (±15%)

# Settings of every run (no field output, no progress lines on the terminal).
COMMON_SETS = {"Output/Output interval": "0", "Output/Write CSV snapshots": "false",
               "Output/Write HDF5": "false", "Output/Quiet": "true"}

QUANTITIES = [("steady_cutting_force_mean", "cutting force", "N"),
              ("steady_feed_force_mean", "feed force", "N"),
              ("max_temperature", "max temperature", "K")]


def subdivisions(h):
    return max(1, round(BLOCK_X / h)), max(1, round(BLOCK_Y / h))


def subdivisions_for_n(n_target):
    """Cells nx, ny at the block's aspect (square cells) whose particle count
    (nx+1)(ny+1) is closest to n_target (in log)."""
    best = None
    for ny in range(1, 2000):
        nx = max(1, round(ny * BLOCK_X / BLOCK_Y))
        d = abs(math.log((nx + 1) * (ny + 1) / n_target))
        if best is None or d < best[0]:
            best = (d, nx, ny)
    return best[1], best[2]


def n_tag(n):
    """1000 -> '1e3', 30000 -> '3e4'."""
    e = int(math.floor(math.log10(n) + 1e-9))
    m = n / 10 ** e
    return ("%ge%d" % (round(m, 1), e)).replace(".", "p")


def solver_variant_env(blas, blas_threads, omp_threads):
    """Environment of a variant of the solvers series (added to the harness's own)."""
    env = {"OPENBLAS_NUM_THREADS": str(blas_threads), "OMP_NUM_THREADS": str(omp_threads)}
    if blas == "pthread":
        old = os.environ.get("LD_LIBRARY_PATH")
        env["LD_LIBRARY_PATH"] = OPENBLAS_PTHREAD_DIR + (":" + old if old else "")
    return env


def make_runs(variant, tol, min_size_factor, max_size_factor, series=SERIES, steps_override=None,
              solver_repeats=SOLVER_REPEATS):
    """The grid of a variant.  series: which series to include; steps_override
    (testing only): this many steps for the uniform/TOL/Δt series (the Δt
    series keeps its travel), for the scaling and the solvers series."""
    v = VARIANTS[variant]
    steps = max(1, round(STEPS_NOMINAL * v["step_fraction"]))
    scaling_steps = v["scaling_steps"]
    if steps_override:
        steps = scaling_steps = steps_override
    runs = []

    def add(series, h, refine, dt_factor):
        nx, ny = subdivisions(h)
        n = max(1, round(steps / dt_factor))
        name = "h%.3f_%s_dt%.2f" % (h, "tol" if refine else "uni", dt_factor)
        sets = {"Geometry/Subdivisions": "%d,%d" % (nx, ny),
                "Time/Time step": "%.6g" % (DT_NOMINAL * dt_factor),
                "Time/Number of steps": str(n),
                "Remeshing/Adaptive refinement": "true" if refine else "false"}
        if refine:
            sets["Remeshing/Refinement tolerance"] = "%.6g" % tol
            sets["Remeshing/Minimum element size"] = "%.6g" % (min_size_factor * h * 1e-3)
            sets["Remeshing/Maximum element size"] = "%.6g" % (max_size_factor * h * 1e-3)
        for r in runs:
            if r["name"] == name:
                r["series"].append(series)
                return
        runs.append(dict(name=name, series=[series], h=h, nx=nx, ny=ny, refine=refine,
                         dt_factor=dt_factor, dt=DT_NOMINAL * dt_factor, steps=n, sets=sets))

    if "uniform" in series:
        for h in v["spacings"]:
            add("uniform", h, False, 1.0)
    if "tol" in series:
        for h in v["tol_spacings"]:
            add("tol", h, True, 1.0)
    if "dt" in series:
        for f in v["dt_factors"]:
            add("dt", v["dt_spacing"], False, f)
    if "scaling" in series:
        for n_target in v["scaling_n"]:
            nx, ny = subdivisions_for_n(n_target)
            sets = {"Geometry/Subdivisions": "%d,%d" % (nx, ny),
                    "Time/Time step": "%.6g" % DT_NOMINAL,
                    "Time/Number of steps": str(scaling_steps),
                    "Remeshing/Adaptive refinement": "false",
                    # progress lines to the pipe, timestamped per step
                    "Output/Quiet": "false"}
            runs.append(dict(name="N%s_s%d" % (n_tag(n_target), scaling_steps), series=["scaling"],
                             h=0.5 * (BLOCK_X / nx + BLOCK_Y / ny), nx=nx, ny=ny, refine=False, dt_factor=1.0,
                             dt=DT_NOMINAL, steps=scaling_steps, sets=sets, n_target=n_target,
                             timestamps=True))
    if "replicas" in series:
        for h in v["replica_spacings"]:
            nx, ny = subdivisions(h)
            for seed in v["replica_seeds"]:
                sets = {"Geometry/Subdivisions": "%d,%d" % (nx, ny),
                        "Geometry/Jitter": "%g" % REPLICA_JITTER,
                        "Geometry/Jitter seed": str(seed),
                        "Time/Time step": "%.6g" % DT_NOMINAL,
                        "Time/Number of steps": str(steps),
                        "Remeshing/Adaptive refinement": "false"}
                runs.append(dict(name="h%.3f_jit_s%d" % (h, seed), series=["replicas"], h=h, nx=nx, ny=ny,
                                 refine=False, dt_factor=1.0, dt=DT_NOMINAL, steps=steps, sets=sets, seed=seed))
    if "solvers" in series:
        # rep 1 of every variant, then rep 2, ...: the variants alternate, so a
        # slow phase of the shared machine does not hit one variant only.
        for tag, prm_name, subdiv, n_steps, label in SOLVER_SCENES[variant]:
            n_steps = steps_override or n_steps or steps
            sets = {"Time/Number of steps": str(n_steps)}
            if isinstance(subdiv, float):
                nx, ny = subdivisions_for_n(subdiv)
                sets["Geometry/Subdivisions"] = "%d,%d" % (nx, ny)
                label += " (`Geometry/Subdivisions` = %d,%d)" % (nx, ny)
            elif subdiv:
                sets["Geometry/Subdivisions"] = subdiv
                label += " (`Geometry/Subdivisions` = %s)" % subdiv
            for rep in range(1, solver_repeats + 1):
                for key, solver, blas, nb, nomp, vlabel in SOLVER_VARIANTS:
                    rs = dict(sets)
                    rs["Solver/Linear solver"] = solver
                    runs.append(dict(name="solv_%s_s%d_%s_r%d" % (tag, n_steps, key, rep), series=["solvers"],
                                     h=float("nan"), nx=0, ny=0, refine=False, dt_factor=1.0, dt=DT_NOMINAL,
                                     steps=n_steps, sets=rs, prm_name=prm_name, scene=tag, scene_label=label,
                                     solver_variant=key, variant_label=vlabel, blas=blas, rep=rep,
                                     env=solver_variant_env(blas, nb, nomp)))
    return runs, steps

# ----------------------------------------------------------------- running


def read_json(path):
    with open(path) as f:
        text = f.read()
    # C++ streams write nan/inf, which JSON does not know.
    text = re.sub(r"(?<=[:\s])-?nan\b", "NaN", text)
    text = re.sub(r"(?<=[:\s])inf\b", "Infinity", text)
    text = re.sub(r"(?<=[:\s])-inf\b", "-Infinity", text)
    return json.loads(text)


def read_forces(path):
    rows = []
    if not os.path.exists(path):
        return rows
    with open(path) as f:
        header = f.readline().strip().split(",")
        for line in f:
            parts = line.strip().split(",")
            if len(parts) == len(header):
                try:
                    rows.append({k: float(x) for k, x in zip(header, parts)})
                except ValueError:
                    pass
    return rows


def loadavg():
    try:
        return os.getloadavg()
    except OSError:
        return (float("nan"),) * 3


THREAD_ENV = ("DEAL_II_NUM_THREADS", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")

# A converged step's progress line (a failed attempt prints no "nodes").
STEP_LINE = re.compile(r"^step (\d+) \(.*\bNewton (\d+):.*\bnodes (\d+)")


def build_cmd(binary, prm, run, d, threads=None):
    sets = dict(COMMON_SETS)
    sets.update(run["sets"])
    if threads is not None:
        sets["Solver/Threads"] = str(threads)
    sets["Output/Output directory"] = d
    if run.get("prm_name"):  # a scene file next to the 2D one (solvers series)
        prm = os.path.join(os.path.dirname(prm), run["prm_name"])
    cmd = [binary, prm]
    for k, v in sets.items():
        cmd += ["--set", "%s=%s" % (k, v)]
    return cmd


def same_cmd(a, b):
    """Same run settings: the binary's and the output directory's paths aside."""
    def norm(c):
        return [x for x in c[1:] if not x.startswith("Output/Output directory=")]
    return norm(a) == norm(b)


def run_one(binary, prm, run, outdir, reuse, threads=None):
    d = os.path.join(outdir, run["name"])
    meta_path = os.path.join(d, "bench_meta.json")
    cmd = build_cmd(binary, prm, run, d, threads)
    run_env = run.get("env") or {}  # variables this run sets on top of the harness's environment
    child_env = dict(os.environ)
    child_env.update(run_env)
    if reuse and os.path.exists(meta_path) and os.path.exists(os.path.join(d, "summary.json")):
        with open(meta_path) as f:
            meta = json.load(f)
        same = same_cmd(meta.get("cmd", []), cmd) and (meta.get("run_env") or {}) == run_env
        print("  reuse %s%s" % (run["name"], "" if same else " (its command line differs from the current grid's)"),
              flush=True)
    else:
        if os.path.isdir(d):
            shutil.rmtree(d)
        os.makedirs(d)
        la0 = loadavg()
        ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        line_times = []  # [seconds since spawn, line] of every output line (timestamped runs)
        t0 = time.perf_counter()
        with open(os.path.join(d, "bench_stdout.txt"), "w") as out:
            if run.get("timestamps"):
                p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, bufsize=1,
                                     text=True, errors="replace", env=child_env)
                for line in p.stdout:
                    t = time.perf_counter() - t0
                    out.write("%.6f\t%s" % (t, line))
                    line_times.append([t, line.rstrip("\n")])
                p.stdout.close()
            else:
                p = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=child_env)
            _, status, ru = os.wait4(p.pid, 0)
            p.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        la1 = loadavg()
        # step number, seconds since spawn, Newton iterations, particles
        step_times = []
        for t, line in line_times:
            m = STEP_LINE.match(line)
            if m:
                step_times.append([int(m.group(1)), t, int(m.group(2)), int(m.group(3))])
        header_time = next((t for t, line in line_times if line.startswith("pfem_cut:")), None)
        meta = dict(cmd=cmd, returncode=p.returncode, wall=wall,
                    cpu_user=ru.ru_utime, cpu_sys=ru.ru_stime, maxrss_kb=ru.ru_maxrss,
                    cpu_children_delta=(ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime),
                    maxrss_children_kb=ru1.ru_maxrss, load_before=la0, load_after=la1,
                    env={k: child_env.get(k) for k in THREAD_ENV + ("LD_LIBRARY_PATH",)}, run_env=run_env,
                    threads=threads,
                    step_times=step_times if run.get("timestamps") else None, header_time=header_time,
                    git=git_info(binary, None))
        with open(meta_path, "w") as f:
            json.dump(meta, f, indent=1)
        print("  %-22s rc=%d wall %.1f s cpu %.1f s rss %.0f MB load %.1f" %
              (run["name"], p.returncode, wall, ru.ru_utime + ru.ru_stime, ru.ru_maxrss / 1024, la1[0]),
              flush=True)
    res = dict(run)
    res.update(meta)
    res["t_end"] = os.path.getmtime(meta_path)  # also right for reused runs
    res["t_start"] = res["t_end"] - meta["wall"]
    res["cpu"] = meta["cpu_user"] + meta["cpu_sys"]
    sp = os.path.join(d, "summary.json")
    res["summary"] = read_json(sp) if os.path.exists(sp) else {}
    res["forces"] = read_forces(os.path.join(d, "forces.csv"))
    s = res["summary"]
    res["ok"] = meta["returncode"] == 0 and s.get("status") == "completed"
    res["partial"] = (not res["ok"] and "scaling" not in run["series"] and
                      travel_m(res) >= PARTIAL_FRACTION * run["steps"] * run["dt"] * TOOL_SPEED)
    res["status"] = s.get("status", "no summary (rc=%d)" % meta["returncode"])
    fr = res["forces"]
    res["mean_nodes"] = sum(r["n_nodes"] for r in fr) / len(fr) if fr else s.get("n_nodes", float("nan"))
    res["steps_done"] = s.get("steps", len(fr))
    res["time_per_step"] = meta["wall"] / res["steps_done"] if res["steps_done"] else float("nan")
    res["cmd_differs"] = not (same_cmd(meta.get("cmd", []), cmd) and (meta.get("run_env") or {}) == run_env)
    if "scaling" in run["series"]:
        scaling_metrics(res)
    if "solvers" in run["series"]:
        solver_metrics(res)
    return res


def solver_metrics(r):
    """Linear solve per Newton iteration, the program's wall time, CPU/wall of a run of the solvers series."""
    nan = float("nan")
    s = r["summary"]
    its = s.get("newton_iterations_total") or nan
    r["solve_per_it"] = phase(r, "linear solve") / its
    r["prog_wall"] = s.get("wall_seconds", nan)
    r["cpu_over_wall"] = r["cpu"] / r["wall"] if r["wall"] > 0 else nan


def loaded_libraries(binary, env):
    """{basename: path} of the shared libraries the dynamic loader initialises
    for `binary --help` with env added to this environment (LD_DEBUG=libs):
    the libraries a run with that environment really gets.  None if the probe
    could not run."""
    e = dict(os.environ)
    e.update(env)
    e["LD_DEBUG"] = "libs"
    e.pop("LD_DEBUG_OUTPUT", None)
    try:
        p = subprocess.run([binary, "--help"], env=e, capture_output=True, text=True, errors="replace",
                           timeout=120)
    except (OSError, subprocess.SubprocessError):
        return None
    libs = {}
    for m in re.finditer(r"calling init: (\S+)", p.stderr):
        libs[os.path.basename(m.group(1))] = m.group(1)
    return libs or None


def openmp_usage(path):
    """Whether a shared library uses OpenMP: libgomp/libomp among its NEEDED
    entries (readelf -d) and the OpenMP runtime symbols it imports (nm -D)."""
    if not path or not shutil.which("readelf") or not shutil.which("nm"):
        return None
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[(.*?)\]", sh(["readelf", "-d", path]))
    und = sh(["nm", "-D", "--undefined-only", path]).split()
    syms = sorted({x for x in und if x.startswith(("GOMP_", "omp_", "__kmpc_"))})
    return dict(path=path, needed_omp=[n for n in needed if "gomp" in n or "libomp" in n or "iomp" in n],
                symbols=syms, n_needed=len(needed))


def probe_solver_variants(binary):
    """Per variant of the solvers series: its environment, the BLAS the loader
    really picks with it, and whether the variant can run here."""
    info = {}
    for key, solver, blas, nb, nomp, label in SOLVER_VARIANTS:
        env = solver_variant_env(blas, nb, nomp)
        libs = loaded_libraries(binary, env) or {}
        blas_path = libs.get("libblas.so.3")
        d = dict(key=key, solver=solver, blas=blas, label=label, env=env, libs=libs,
                 blas_loaded=os.path.realpath(blas_path) if blas_path else None,
                 openblas_loaded=os.path.realpath(libs["libopenblas.so.0"]) if "libopenblas.so.0" in libs else None,
                 available=True, reason="")
        if blas == "pthread":
            if not os.path.exists(os.path.join(OPENBLAS_PTHREAD_DIR, "libblas.so.3")):
                d.update(available=False, reason="no %s/libblas.so.3 (Debian package libopenblas0-pthread not "
                         "installed)" % OPENBLAS_PTHREAD_DIR)
            elif not libs:
                d.update(available=False, reason="the loader probe (LD_DEBUG=libs) did not run")
            elif not (d["blas_loaded"] or "").startswith(OPENBLAS_PTHREAD_DIR + "/"):
                d.update(available=False, reason="with LD_LIBRARY_PATH=%s the loader picks %s, not the pthread "
                         "OpenBLAS" % (env["LD_LIBRARY_PATH"], d["blas_loaded"]))
        info[key] = d
    libs = next((d["libs"] for d in info.values() if d["libs"]), {})
    info["_mumps_openmp"] = [openmp_usage(path) for name, path in sorted(libs.items())
                             if name.startswith(("libdmumps", "libmumps_common"))]
    return info


def scaling_metrics(r):
    """Per-step and per-Newton-iteration times of a run of the N series."""
    nan = float("nan")
    s = r["summary"]
    st = r.get("step_times") or []
    # wall time of step k = time between the progress lines of steps k-1 and k:
    # output of k-1, the remesh before k, Newton and thermal of k.  Step 1
    # (from the program's first line, after setup) has no remesh.
    r["step_wall"] = {}
    for i, (k, t, _, _) in enumerate(st):
        prev = st[i - 1][1] if i > 0 else r.get("header_time")
        if prev is not None and (i == 0 or st[i - 1][0] == k - 1):
            r["step_wall"][k] = t - prev
    contact = {int(row["step"]) for row in r["forces"] if row.get("active_contact_nodes", 0) > 0}
    r["contact_steps"] = sorted(contact)
    r["free_steps"] = sorted(k for k in range(1, (r["steps_done"] or 0) + 1) if k not in contact)
    cs = [r["step_wall"][k] for k in r["contact_steps"] if k in r["step_wall"]]
    r["contact_step_wall"] = sum(cs) / len(cs) if cs else nan
    r["contact_newton"] = [int(row["newton_iterations"]) for row in r["forces"] if int(row["step"]) in contact]
    nd = r["steps_done"] or nan
    r["wall_per_step"] = s.get("wall_seconds", nan) / nd
    its = s.get("newton_iterations_total") or nan
    ph = phase_breakdown(r)
    r["solve_per_it"] = ph["linear solve"] / its
    r["assembly_per_it"] = ph["assembly (excl. contact)"] / its
    r["contact_per_it"] = ph["contact"] / its
    r["remesh_per_remesh"] = ph["remeshing"] / (s.get("remeshes") or nan)

# ----------------------------------------------------------------- analysis


def richardson(hs, fs):
    """f(h) = f0 + C h^p through the three finest points (any ratios).
    Returns (f0, p) or None if the sequence is not monotone/asymptotic."""
    if len(hs) < 3:
        return None
    pts = sorted(zip(hs, fs))[:3]
    (h1, f1), (h2, f2), (h3, f3) = pts
    d21, d32 = f2 - f1, f3 - f2
    if d21 == 0 or d32 == 0 or (d21 > 0) != (d32 > 0):
        return None
    r21, r32 = h2 / h1, h3 / h2

    def g(p):  # d32/d21 = h2^p (r32^p - 1) / (h1^p (r21^p - 1))
        return r21 ** p * (r32 ** p - 1) / (r21 ** p - 1) - d32 / d21

    lo, hi = 0.2, 6.0
    if g(lo) * g(hi) > 0:
        return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if g(lo) * g(mid) <= 0:
            hi = mid
        else:
            lo = mid
    p = 0.5 * (lo + hi)
    if not P_RANGE[0] <= p <= P_RANGE[1]:
        return None
    C = d21 / (h2 ** p - h1 ** p)
    return f1 - C * h1 ** p, p


# Observed orders outside this range are taken as "not in the asymptotic
# range" (P1 elements: 1 to 2 expected) and the extrapolation is not used.
P_RANGE = (0.5, 3.0)


def fit_power(xs, ys):
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    n = len(lx)
    if n < 2:
        return float("nan"), float("nan")
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((x - mx) ** 2 for x in lx)
    b = sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sxx
    return b, math.exp(my - b * mx)


PARTIAL_FRACTION = 0.75  # a failed run that got this far along its travel still measures errors
FORCE_COLUMN = {"steady_cutting_force_mean": "cutting_force", "steady_feed_force_mean": "feed_force",
                "max_temperature": "max_temperature"}


def travel_m(run):
    """Tool travel [m] of the last accepted step (forces.csv)."""
    return run["forces"][-1]["tool_displacement"] if run["forces"] else 0.0


def window_value(run, key, length):
    """A steady quantity of the run restricted to the first `length` metres of
    travel: the mean force over its last third, or the maximum temperature
    up to there (forces.csv)."""
    rows = [x for x in run["forces"] if x["tool_displacement"] <= length * (1 + 1e-12)]
    col = FORCE_COLUMN[key]
    if not rows or col not in rows[0]:
        return float("nan")
    if key == "max_temperature":
        return max(x[col] for x in rows)
    sel = [x[col] for x in rows if x["tool_displacement"] >= 2.0 / 3.0 * length]
    return sum(sel) / len(sel) if sel else float("nan")


def steady_standard_error(run, key, batches=5):
    """Standard error of a steady force mean (summary.json's window: the last
    third of the travel, forces.csv) by batch means: the window cut into
    `batches` consecutive pieces of equal length, SE = std(piece means)/√B.
    The force fluctuates with the chip on a time scale of tens of steps, so
    successive steps are not independent and the plain σ/√n would be far too
    small. NaN for the temperature (a maximum, not a mean) and for runs that
    did not complete."""
    if key == "max_temperature" or not run["ok"] or not run["forces"]:
        return float("nan")
    col = FORCE_COLUMN[key]
    length = travel_m(run)
    sel = [x[col] for x in run["forces"] if x["tool_displacement"] >= 2.0 / 3.0 * length]
    if len(sel) < 2 * batches:
        return float("nan")
    size = len(sel) // batches
    means = [sum(sel[i * size:(i + 1) * size]) / size for i in range(batches)]
    m = sum(means) / batches
    var = sum((x - m) ** 2 for x in means) / (batches - 1)
    return math.sqrt(var / batches)


def error_uncertainty(run, reference, key):
    """1σ of the relative error |f − f_ref|/|f_ref| from the two runs'
    standard errors (independent runs): √(SE² + SE_ref²)/|f_ref|."""
    if reference is None:
        return float("nan")
    b = reference["summary"].get(key)
    if not b:
        return float("nan")
    se, se_ref = steady_standard_error(run, key), steady_standard_error(reference, key)
    if run is reference:
        return float("nan")
    return math.sqrt(se * se + se_ref * se_ref) / abs(b)


def relative_error(run, reference, key):
    """|f − f_ref| / |f_ref| of a summary.json quantity; NaN if either is
    missing, the reference is 0, or there is no reference run."""
    v = run["summary"].get(key)
    b = reference["summary"].get(key) if reference else None
    if reference is not None and (not run["ok"] or not reference["ok"]):
        # A run that failed late (run["partial"]) on either side: both over
        # the travel that both completed, from forces.csv.
        length = min(travel_m(run), travel_m(reference))
        v, b = window_value(run, key, length), window_value(reference, key, length)
        if not (math.isfinite(v) and math.isfinite(b)) or b == 0:
            return float("nan")
        return abs(v - b) / abs(b)
    if v is None or b is None or b == 0:
        return float("nan")
    return abs(v - b) / abs(b)


def phase(res, *keys):
    """The first of keys found in summary.json phase_seconds (NaN if none)."""
    ps = res["summary"].get("phase_seconds", {})
    for key in keys:
        if key in ps:
            return float(ps[key])
    return float("nan")


# Column of the phase table -> how it is computed from summary.json
# phase_seconds (in this order; the remeshing columns add up to `remeshing`,
# the Newton columns to `mechanics (Newton)`).
PHASE_COLUMNS = [
    ("smoothing/transfer", "`remeshing: smoothing Gauss -> nodes` + `remeshing: transfer nodes -> Gauss`"),
    ("Delaunay + α-shape + quality", "`Delaunay` + `alpha-shape and quality`"),
    ("refinement", "`refinement and bodies`"),
    ("rebuild", "`remeshing: rebuild mesh + DoFs + matrix`"),
    ("remeshing rest", "`remeshing` − the four columns before"),
    ("assembly (excl. contact)", "`assembly` − `contact`"),
    ("contact", "`contact`"),
    ("linear solve", "`linear solve`"),
    ("Newton rest", "`mechanics (Newton)` − `assembly` − `linear solve`"),
    ("thermal", "`thermal`"),
    ("output", "`output`"),
]


def phase_breakdown(r):
    """The phase-table columns of one run (NaN where the run's summary.json
    lacks a key: runs of older binaries)."""
    rem, newt = phase(r, "remeshing"), phase(r, "mechanics (Newton)")
    asm, sol, con = phase(r, "assembly"), phase(r, "linear solve"), phase(r, "contact")
    b = {"remeshing": rem, "mechanics (Newton)": newt, "assembly": asm}
    b["smoothing/transfer"] = phase(r, "remeshing: smoothing Gauss -> nodes") + \
        phase(r, "remeshing: transfer nodes -> Gauss")
    b["Delaunay + α-shape + quality"] = phase(r, "Delaunay") + phase(r, "alpha-shape and quality")
    b["refinement"] = phase(r, "refinement and bodies")
    b["rebuild"] = phase(r, "remeshing: rebuild mesh + DoFs + matrix", "remeshing: rebuild mesh, DoFs, matrix")
    b["remeshing rest"] = rem - b["smoothing/transfer"] - b["Delaunay + α-shape + quality"] - \
        b["refinement"] - b["rebuild"]
    b["assembly (excl. contact)"] = asm - con
    b["contact"] = con
    b["linear solve"] = sol
    b["Newton rest"] = newt - asm - sol
    b["thermal"], b["output"] = phase(r, "thermal"), phase(r, "output")
    b["wall"] = r["summary"].get("wall_seconds", r["wall"])
    b["untimed"] = b["wall"] - rem - newt - b["thermal"] - b["output"]
    return b


def pareto(points):
    """Non-dominated (time, error) points, sorted by time."""
    pts = sorted(p for p in points if p[1] > 0 and math.isfinite(p[1]))
    front, best = [], float("inf")
    for t, e, lab in pts:
        if e < best:
            front.append((t, e, lab))
            best = e
    return front

# ----------------------------------------------------------------- output


def sh(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return ""


def machine_info():
    model = ""
    for line in sh(["lscpu"]).splitlines():
        if line.startswith("Model name"):
            model = line.split(":", 1)[1].strip()
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal"):
                    mem = "%.1f GB" % (int(line.split()[1]) / 1024 ** 2)
    except OSError:
        pass
    return dict(nproc=sh(["nproc"]), model=model, mem=mem, host=os.uname().nodename,
                kernel=os.uname().release)


def git_info(binary, source):
    if source is None:
        # build/pfem_cut → the source tree above it
        source = os.path.dirname(os.path.dirname(os.path.abspath(binary)))
    commit = sh(["git", "-C", source, "rev-parse", "HEAD"])
    dirty = sh(["git", "-C", source, "status", "--porcelain", "--untracked-files=no"])
    subject = sh(["git", "-C", source, "log", "-1", "--format=%s"])
    return dict(source=source, commit=commit or "unknown", dirty=bool(dirty), subject=subject)


# Quantities of the N-scaling series: key in the run, label, marker, colour.
SCALING_METRICS = [
    ("wall_per_step", "wall / step, all steps", "o", "C0"),
    ("contact_step_wall", "wall / step, steps with contact", "s", "C3"),
    ("solve_per_it", "linear solve / Newton iteration", "^", "C1"),
    ("assembly_per_it", "assembly (excl. contact) / Newton iteration", "v", "C2"),
    ("remesh_per_remesh", "remeshing / remesh", "D", "C4"),
]


def fmt(x, spec="%.3g"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return spec % x


def legend(ax):
    if ax.get_legend_handles_labels()[0]:  # no warning for an empty plot (a series not run)
        ax.legend(fontsize=7)


def header_lines(results, args, started, finished, raw):
    """Title, machine and code, rerun line of the page (results: all runs,
    raw: the CSV files written under doc/figures)."""
    mi = machine_info()
    # The source state recorded when each run was made (older run directories
    # lack it: then the tree's state now, which may differ from the binary's).
    recorded = [r.get("git") for r in results if r.get("git")]
    commits = sorted({(g["commit"], g["dirty"]) for g in recorded})
    if len(commits) > 1:
        # The state of the grid heads the page; the note says which series
        # were run at which state (e.g. a solvers series reused with --reuse).
        def state(g):
            return (g["commit"], g["dirty"])
        by_state = {c: [r for r in results if r.get("git") and state(r["git"]) == c] for c in commits}
        # (the grid's runs count first: the page is about them)
        main_state = max(commits, key=lambda c: (sum("solvers" not in r["series"] for r in by_state[c]),
                                                 len(by_state[c])))
        gi = next(g for g in recorded if state(g) == main_state)
        parts = []
        for c in commits:
            series = sorted({s_ for r in by_state[c] for s_ in r["series"]})
            parts.append("%s%s: %d runs (%s)" % (c[0][:10], "+dirty" if c[1] else "", len(by_state[c]),
                                                 ", ".join(series)))
        gi = dict(gi, subject=gi["subject"] + "; NOTE: the runs were made at %d different source states: %s" % (
            len(commits), "; ".join(parts)))
    else:
        gi = recorded[0] if len(recorded) == len(results) else git_info(args.binary, args.source)
    L = []
    w = L.append
    rerun = ["/usr/bin/python3", "contrib/bench_cut.py"] + (["--quick"] if args.quick else []) + \
        ["--binary", shown_path(args.binary, args)]
    if args.threads is not None:
        rerun += ["--threads", str(args.threads)]
    if set(args.series_list) != set(SERIES):
        rerun += ["--series", ",".join(args.series_list)]
    if "solvers" in args.series_list and args.solver_repeats != SOLVER_REPEATS:
        rerun += ["--solver-repeats", str(args.solver_repeats)]
    if args.full_dir:
        rerun += ["--full-dir", FULL_RUNS_PLACEHOLDER]
    if args.outdir != "/tmp/bench_cut_" + ("quick" if args.quick else "full"):
        rerun += ["--outdir", RUNS_PLACEHOLDER]
    w("# Performance: speed against error (2D cut)\n")
    w("Generated by `%s`; every number on this page is computed by that script from "
      "the run outputs (`summary.json`, `forces.csv`, the timestamped progress lines, the child's rusage); "
      "none is typed in by hand. Raw data: %s.\n" % (
          " ".join(rerun[1:]), ", ".join("`doc/figures/%s`" % f for f in raw)))
    w("## Machine and code\n")
    w("* machine: %s, `nproc` = %s, %s RAM, Linux %s" % (mi["model"], mi["nproc"], mi["mem"], mi["kernel"]))
    w("* binary: `%s`, built from commit `%s`%s (\"%s\")" %
      (shown_path(args.binary, args), gi["commit"], " **with uncommitted changes**" if gi["dirty"] else "", gi["subject"]))
    w("* date (UTC): %s – %s, %.1f min from the start of the first run to the end of the last" %
      (started.strftime("%Y-%m-%d %H:%M"), finished.strftime("%H:%M"), (finished - started).total_seconds() / 60))
    las = [r["load_before"][0] for r in results] + [r["load_after"][0] for r in results]
    las = [x for x in las if math.isfinite(x)]
    if las:
        w("* %sthe 1-min load average before/after each run was %.1f–%.1f on %s cores (the benchmarked run "
          "itself accounts for about 1; more means other processes competed for the cores).%s" % (
              "**shared machine**: " if max(las) > 1.5 else "", min(las), max(las), mi["nproc"],
              " Wall times are therefore pessimistic and noisy; CPU times are the better measure of cost."
              if max(las) > 1.5 else ""))
    thr = sorted({str(r.get("threads")) for r in results})
    # the environment of the runs outside the solvers series (that one states its own per variant)
    envs = sorted({", ".join("%s=%s" % (k, (r.get("env") or {}).get(k) or "unset") for k in THREAD_ENV)
                   for r in results if r.get("env") and "solvers" not in r["series"]})
    w("* threads: `Solver/Threads` = %s (TBB cell assembly; 0 = all cores); environment of the runs: %s%s." % (
        " / ".join("program default (0)" if t == "None" else t for t in thr),
        "; ".join(envs) if envs else ("–" if all("solvers" in r["series"] for r in results)
                                      else "not recorded (runs of an older harness)"),
        "; the runs of the solvers series set their own (see its section)"
        if any("solvers" in r["series"] for r in results) else ""))
    w("* runs are sequential, one `pfem_cut` at a time, without output (%s); the grid runs are quiet, the "
      "N-scaling runs print their progress lines into a pipe that the harness timestamps (one line per step)."
      % ", ".join("`%s = %s`" % kv for kv in COMMON_SETS.items() if kv[0] != "Output/Quiet"))
    reused_diff = [r["name"] for r in results if r.get("cmd_differs")]
    if reused_diff:
        w("* reused runs whose command line differs from the current grid's (run by an older harness; see "
          "`bench_meta.json` in their directories): %s." % ", ".join("`%s`" % n for n in reused_diff))
    w("")
    w("Rerun: `%s` (`--reuse` re-renders this page from the existing run directories under `--outdir`, "
      "called `%s` on this page; `--list` prints every run with its command line; without `--quick` the full "
      "grid runs).\n" % (" ".join(rerun), RUNS_PLACEHOLDER))
    w("The hand-written kernels (P1 shape tables, CSR layout and scatter, the UMFPACK wrapper, the transfer's "
      "small dense solve) are timed against deal.II, Trilinos and Eigen in `doc/performance_kernels.md` "
      "(`contrib/bench/`).\n")
    return L


def solver_csv(runs, path):
    cols = ["name", "scene", "variant", "rep", "status", "linear_solver", "blas", "LD_LIBRARY_PATH",
            "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "n_dofs", "steps", "newton_total", "linear_solve_s",
            "linear_solve_per_it_s", "wall_program_s", "wall_s", "cpu_s", "cpu_over_wall", "maxrss_MB", "Fc_N",
            "Ff_N", "load_before", "load_after"]
    with open(path, "w") as f:
        f.write(",".join(cols) + "\n")
        for r in runs:
            s = r["summary"]
            e = r.get("run_env") or {}
            vals = [r["name"], r["scene"], r["solver_variant"], r["rep"], r["status"].replace(",", ";"),
                    r["sets"]["Solver/Linear solver"], r["blas"], e.get("LD_LIBRARY_PATH", ""),
                    e.get("OPENBLAS_NUM_THREADS", ""), e.get("OMP_NUM_THREADS", ""), s.get("n_dofs"),
                    r["steps_done"], s.get("newton_iterations_total"), phase(r, "linear solve"),
                    r.get("solve_per_it"), r.get("prog_wall"), r["wall"], r["cpu"], r.get("cpu_over_wall"),
                    r["maxrss_kb"] / 1024, s.get("steady_cutting_force_mean"), s.get("steady_feed_force_mean"),
                    r["load_before"][0], r["load_after"][0]]
            f.write(",".join("" if v is None else (("%.6g" % v) if isinstance(v, float) else str(v))
                             for v in vals) + "\n")


def solver_section(runs, args):
    """The markdown section of the solvers series: does a parallel direct solver help?"""
    L = []
    w = L.append
    probe = getattr(args, "solver_probe", None) or {}
    nan = float("nan")
    variant = "quick" if args.quick else "full"
    labels = {k: lab for k, _, _, _, _, lab in SOLVER_VARIANTS}
    scenes = [sc for sc in SOLVER_SCENES[variant] if any(r["scene"] == sc[0] for r in runs)]

    def mean(xs):
        xs = [x for x in xs if math.isfinite(x)]
        return sum(xs) / len(xs) if xs else nan

    def mini(xs):
        xs = [x for x in xs if math.isfinite(x)]
        return min(xs) if xs else nan

    def short(p_):
        return p_.replace("/usr/lib/x86_64-linux-gnu/", "…/") if p_ else "–"

    threads = "program default (0 = all cores)" if args.threads is None else str(args.threads)
    w("## Parallel direct solver\n")
    w("Does a parallel direct solver help? `pfem_cut` runs on **one MPI rank** (the matrix and "
      "vectors live on `MPI_COMM_SELF`), so on this machine \"parallel\" can only mean threads inside that rank: "
      "a multithreaded BLAS under the sparse direct solver's dense frontal kernels, or OpenMP inside MUMPS. "
      "Each scene below is run with every variant of the linear solve, everything else equal (same binary, "
      "scene and `Solver/Threads` = %s for the TBB cell assembly); the variants alternate (all variants once, "
      "then all again: %d runs per variant and scene), so that a slow phase of the shared machine does not hit "
      "one variant only. Metric: summary.json `linear solve` / `newton_iterations_total` (the mechanics' "
      "u–p solves; the heat equation's solver is not varied), min and mean over the runs; wall = the "
      "program's time loop (`wall_seconds`); CPU/wall from the child's rusage (1 = one core busy, 2 = both); "
      "Fc = steady cutting force, which must not change with the solver.\n" % (
          threads, max((r["rep"] for r in runs), default=0)))
    w("`umfpack` factorizes the Trilinos CSR arrays with UMFPACK and reuses the symbolic factorization while the "
      "mesh stays (within a step); `direct` is Trilinos `Amesos_Mumps` (a new `SolverDirect` per solve: "
      "analysis, factorization and solve in every Newton iteration) on the one rank.\n")
    w("Variants and their environment (set by the harness on top of its own; `LD_LIBRARY_PATH` selects the "
      "pthread OpenBLAS of Debian's `libopenblas0-pthread` for that run only, the system's `libblas.so.3` "
      "alternative is left as it is). The BLAS column is what the dynamic loader really initialises with that "
      "environment (`LD_DEBUG=libs pfem_cut --help`):\n")
    w("| variant | `Solver/Linear solver` | `LD_LIBRARY_PATH` | `OPENBLAS_NUM_THREADS` | `OMP_NUM_THREADS` | "
      "libblas.so.3 loaded | libopenblas.so.0 loaded | status |")
    w("|---|---|---|---|---|---|---|---|")
    for key, solver, blas, nb, nomp, lab in SOLVER_VARIANTS:
        d = probe.get(key) or {}
        env = d.get("env") or solver_variant_env(blas, nb, nomp)
        ran = any(r["solver_variant"] == key for r in runs)
        status = ("**not available**: " + d["reason"]) if d and not d["available"] else \
            ("run" if ran else "not run")
        w("| %s | `%s` | %s | %s | %s | %s | %s | %s |" % (
            lab, solver, "`%s`" % env["LD_LIBRARY_PATH"] if "LD_LIBRARY_PATH" in env else "unchanged (%s)" % (
                "`%s`" % os.environ["LD_LIBRARY_PATH"] if os.environ.get("LD_LIBRARY_PATH") else "unset"),
            env["OPENBLAS_NUM_THREADS"], env["OMP_NUM_THREADS"], short(d.get("blas_loaded")) if d else "not probed",
            short(d.get("openblas_loaded")) if d else "not probed", status))
    mo = [x for x in probe.get("_mumps_openmp") or [] if x]
    if mo:
        w("\nMUMPS and OpenMP: %s. %s\n" % (
            "; ".join("`%s`: OpenMP runtime among its %d NEEDED libraries: %s; OpenMP symbols imported: %s" % (
                x["path"], x["n_needed"], ", ".join(x["needed_omp"]) or "none",
                ", ".join("`%s`" % y for y in x["symbols"][:6]) or "none") for x in mo),
            "So this MUMPS is **built without OpenMP**: `OMP_NUM_THREADS` cannot change it, and its only route to a "
            "second core is the BLAS (variant \"pthread OpenBLAS, 2 threads\")." if not any(
                x["needed_omp"] or x["symbols"] for x in mo) else
            "So this MUMPS uses OpenMP: `OMP_NUM_THREADS` sets its threads."))
    else:
        w("\nMUMPS and OpenMP: not checked (no MUMPS library found by the loader probe, or `readelf`/`nm` "
          "missing).\n")
    w("MUMPS on 2 MPI ranks (its own parallelism) is **not measured and not possible** without making the program "
      "MPI-parallel: `Amesos_Mumps` distributes over the communicator of the matrix, and `pfem_cut` builds its "
      "triangulation, DoFs, matrix and vectors on one rank (`MPI_COMM_SELF`). Starting it under `mpirun -np 2` "
      "would only run two independent copies.\n")

    verdicts = []
    for tag, prm_name, subdiv, n_steps, slabel in scenes:
        rs = [r for r in runs if r["scene"] == tag]
        by = {}
        for r in rs:
            by.setdefault(r["solver_variant"], []).append(r)
        base = [r for r in by.get(SOLVER_BASELINE, []) if r["ok"]]
        b_mean, b_min = mean([r["solve_per_it"] for r in base]), mini([r["solve_per_it"] for r in base])
        bw_mean = mean([r["prog_wall"] for r in base])
        b_fc = mean([r["summary"].get("steady_cutting_force_mean", nan) for r in base])
        dofs = sorted({r["summary"].get("n_dofs") for r in rs if r["summary"].get("n_dofs")})
        las = [x for r in rs for x in (r["load_before"][0], r["load_after"][0]) if math.isfinite(x)]
        prm_path = rs[0]["cmd"][1] if len(rs[0].get("cmd", [])) > 1 else prm_name
        # The parameters the run itself used (its parameters.prm), not the
        # scene file as it is now: a reused run may predate an edit of it.
        for a in rs[0].get("cmd", []):
            if a.startswith("Output/Output directory="):
                used = os.path.join(a.split("=", 1)[1], "parameters.prm")
                if os.path.exists(used):
                    prm_path = used
        if "Geometry/Subdivisions" not in rs[0]["sets"]:
            try:
                with open(prm_path) as f:
                    m = re.search(r"set\s+Subdivisions\s*=\s*([\d ,]+)", f.read())
                if m:
                    slabel += " (`Geometry/Subdivisions` = %s)" % ",".join(x.strip() for x in m.group(1).split(","))
            except OSError:
                pass
        w("### %s, %d steps\n" % (slabel, rs[0]["steps"]))
        w("Scene `%s`, %s u–p DoFs at the end; 1-min load average %s during these runs. Ratios: mean (and min) "
          "linear solve per iteration over that of the default variant (%s); < 1 is faster.\n" % (
              shown_path(prm_path, args), "/".join(str(x) for x in dofs) or "–",
              ("%.1f–%.1f" % (min(las), max(las))) if las else "–", labels[SOLVER_BASELINE]))
        w("| variant | runs ok | Newton its | linear solve / it, min [s] | mean [s] | vs default, mean (min) | "
          "wall, min [s] | mean [s] | wall vs default, mean | CPU / wall | Fc [N] | ΔFc vs default |")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|")
        stats = {}
        for key, solver, blas, nb, nomp, lab in SOLVER_VARIANTS:
            d = probe.get(key) or {}
            vr = by.get(key, [])
            if not vr:
                w("| %s | %s | | | | | | | | | | |" % (
                    lab, "**not available**" if d and not d["available"] else "not run"))
                continue
            ok_ = [r for r in vr if r["ok"]]
            st = stats[key] = dict(
                mean=mean([r["solve_per_it"] for r in ok_]), min=mini([r["solve_per_it"] for r in ok_]),
                wmean=mean([r["prog_wall"] for r in ok_]), wmin=mini([r["prog_wall"] for r in ok_]),
                cw=mean([r["cpu_over_wall"] for r in ok_]),
                fc=mean([r["summary"].get("steady_cutting_force_mean", nan) for r in ok_]),
                its=sorted({r["summary"].get("newton_iterations_total") for r in ok_}))
            fcs = [r["summary"].get("steady_cutting_force_mean", nan) for r in ok_]
            dfc = max((abs(x - b_fc) / abs(b_fc) for x in fcs if math.isfinite(x)), default=nan) \
                if b_fc and math.isfinite(b_fc) else nan
            failed = [r for r in vr if not r["ok"]]
            w("| %s | %d/%d%s | %s | %s | %s | %s (%s) | %s | %s | %s | %s | %s | %s |" % (
                lab, len(ok_), len(vr), (" (" + "; ".join(r["status"][:80] for r in failed) + ")") if failed else "",
                "/".join(str(x) for x in st["its"]) or "–", fmt(st["min"], "%.4g"), fmt(st["mean"], "%.4g"),
                fmt(st["mean"] / b_mean if b_mean else nan, "%.2f"), fmt(st["min"] / b_min if b_min else nan, "%.2f"),
                fmt(st["wmin"], "%.3g"), fmt(st["wmean"], "%.3g"),
                fmt(st["wmean"] / bw_mean if bw_mean else nan, "%.2f"), fmt(st["cw"], "%.2f"),
                fmt(st["fc"], "%.3f"), fmt(100 * dfc, "%.1e%%") if math.isfinite(dfc) and dfc > 0 else
                ("0" if dfc == 0 else "–")))
        # verdict: a two-thread variant helps if its mean and min are both more
        # than the machine's noise below those of its one-thread control and
        # of the default.
        pairs = [("umfpack-pthread2", "umfpack-pthread1"), ("mumps-pthread2", "mumps-omp1"),
                 ("mumps-omp2", "mumps-omp1")]
        parts = []
        helps = []
        for par, ctl in pairs:
            if par not in stats or ctl not in stats:
                continue
            rp, rc = stats[par], stats[ctl]
            q_mean, q_min = rp["mean"] / rc["mean"], rp["min"] / rc["min"]
            parts.append("%s against %s: %s (min %s)" % (labels[par], labels[ctl].split(", ", 1)[-1],
                                                         fmt(q_mean, "%.2f"), fmt(q_min, "%.2f")))
            if SOLVER_BASELINE in stats:
                qb = rp["mean"] / stats[SOLVER_BASELINE]["mean"]
                qbm = rp["min"] / stats[SOLVER_BASELINE]["min"]
                if max(q_mean, q_min, qb, qbm) < 1 - NOISE:
                    helps.append(labels[par])
        one_thread = {k for k, _, _, nb, nomp, _ in SOLVER_VARIANTS if nb == 1 and nomp == 1}

        def best(keys):
            return min((k for k in keys if k in stats and math.isfinite(stats[k]["mean"])),
                       key=lambda k: stats[k]["mean"], default=None)

        def rel(k, q="mean"):
            return stats[k][q] / stats[SOLVER_BASELINE][q] if SOLVER_BASELINE in stats else nan
        fastest, fastest1 = best(stats), best(one_thread)
        w("")
        if parts:
            w("Two threads against one (linear solve per iteration, mean ratio): %s." % "; ".join(parts))
        if fastest:
            w("Fastest mean linear solve: %s (%s of the default; wall %s)%s. %s\n" % (
                labels[fastest], fmt(rel(fastest), "%.2f"), fmt(rel(fastest, "wmean"), "%.2f"),
                "" if fastest == fastest1 or fastest1 is None else
                "; fastest with one thread: %s (%s of the default; wall %s)" % (
                    labels[fastest1], fmt(rel(fastest1), "%.2f"), fmt(rel(fastest1, "wmean"), "%.2f")),
                ("**A second thread helps here** (mean and min more than %d%% below both its one-thread control "
                 "and the default): %s." % (100 * NOISE, ", ".join(helps))) if helps else
                ("**No two-thread variant is more than %d%% (the run-to-run noise) faster** than both its "
                 "one-thread control and the default in mean and min." % (100 * NOISE))))
        verdicts.append((slabel, helps, fastest1, rel(fastest1) if fastest1 else nan))
    if verdicts:
        w("Summary: %s.\n" % "; ".join(
            "%s: %s%s" % (sl, ("a second thread helps (%s)" % ", ".join(h)) if h else
                          "no measurable gain from a second thread",
                          "" if f in (None, SOLVER_BASELINE) or not q < 1 - NOISE else
                          "; with one thread, %s takes %s of the default's linear solve per iteration" % (
                              labels[f], fmt(q, "%.2f")))
            for sl, h, f, q in verdicts))
    las = [x for r in runs for x in (r["load_before"][0], r["load_after"][0]) if math.isfinite(x)]
    ncpu = os.cpu_count() or 1
    if las and sum(las) / len(las) > ncpu + 0.5:  # the run itself accounts for up to ncpu
        w("Caution: the 1-min load average was %.1f–%.1f (mean %.1f) during this series on %d cores, i.e. other "
          "processes kept the cores busy; a second solver thread then often has no free core, and a variant that "
          "uses two threads is measured as it would run on such a shared machine, not on an idle one.\n" % (
              min(las), max(las), sum(las) / len(las), ncpu))
    w("Per-run data: `doc/figures/perf_solvers.csv` (every run with its environment and load).\n")
    return L


# ----------------------------------------------------------------- replicas

ENSEMBLE_KEYS = [("steady_cutting_force_mean", "Fc", "N"), ("steady_feed_force_mean", "Ff", "N"),
                 ("max_temperature", "Tmax", "K")]


def replica_ensembles(replica_res):
    """Per spacing: the members (all seeds), the completed ones, and per
    quantity the ensemble mean, its standard error std/√K over the completed
    members (NaN for K < 2) and the members' values."""
    out = []
    for h in sorted({r["h"] for r in replica_res}, reverse=True):
        members = sorted([r for r in replica_res if r["h"] == h], key=lambda r: r["seed"])
        done = [r for r in members if r["ok"]]
        e = dict(h=h, members=members, done=done, wall=[r["wall"] for r in done], cpu=[r["cpu"] for r in done])
        for key, _, _ in ENSEMBLE_KEYS:
            vals = [r["summary"][key] for r in done if r["summary"].get(key) is not None]
            k = len(vals)
            mean = sum(vals) / k if k else float("nan")
            sd = math.sqrt(sum((x - mean) ** 2 for x in vals) / (k - 1)) if k > 1 else float("nan")
            e[key] = dict(values=vals, mean=mean, sd=sd, se=sd / math.sqrt(k) if k > 1 else float("nan"))
        out.append(e)
    finest = min(out, key=lambda e: e["h"]) if out else None
    while finest is not None and len(finest["done"]) < 2:  # a reference needs a standard error
        rest = [e for e in out if e["h"] > finest["h"]]
        finest = min(rest, key=lambda e: e["h"]) if rest else None
    for e in out:
        e["ref"] = finest
        for key, _, _ in ENSEMBLE_KEYS:
            q, qr = e[key], finest[key] if finest else None
            if finest is None or e is finest or not math.isfinite(q["mean"]) or not qr["mean"]:
                q["err"] = q["err_sigma"] = float("nan")
                continue
            q["err"] = abs(q["mean"] - qr["mean"]) / abs(qr["mean"])
            q["err_sigma"] = math.sqrt(q["se"] ** 2 + qr["se"] ** 2) / abs(qr["mean"])
    return out


def replica_outputs(ensembles, uni, figdir):
    """perf_replicas.csv (one row per member) and perf_replicas.png (steady
    cutting and feed force against h: members, ensemble means ± 2 SE, and
    the regular-lattice runs of the uniform series)."""
    with open(os.path.join(figdir, "perf_replicas.csv"), "w") as f:
        f.write("name,h_mm,seed,status,steps,cut_backs,wall_s,cpu_s,Fc_N,Ff_N,Tmax_K\n")
        for e in ensembles:
            for r in e["members"]:
                sm = r["summary"]
                f.write(",".join(str(x) for x in [
                    r["name"], r["h"], r["seed"], r["status"].replace(",", ";"), r["steps_done"],
                    sm.get("time_step_cut_backs", ""), "%.3f" % r["wall"], "%.3f" % r["cpu"],
                    fmt(sm.get("steady_cutting_force_mean"), "%.3f"), fmt(sm.get("steady_feed_force_mean"), "%.3f"),
                    fmt(sm.get("max_temperature"), "%.2f")]) + "\n")
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.8))
    for ax, (key, label, unit) in zip(axes, ENSEMBLE_KEYS[:2]):
        for e in ensembles:
            ax.plot([e["h"]] * len(e[key]["values"]), e[key]["values"], ".", color="C0", alpha=0.5, ms=5)
        es = [e for e in ensembles if math.isfinite(e[key]["se"])]
        ax.errorbar([e["h"] for e in es], [e[key]["mean"] for e in es], yerr=[2 * e[key]["se"] for e in es],
                    fmt="o-", color="C0", capsize=3, label="jittered lattices: mean ± 2 SE (dots: members)")
        ru = [r for r in uni if r["summary"].get(key) is not None]
        ax.plot([r["h"] for r in ru], [r["summary"][key] for r in ru], "s--", color="C3", mfc="none",
                label="regular lattice (uniform series)")
        ax.set_xlabel("initial particle spacing h [mm]")
        ax.set_ylabel("steady %s [%s]" % ("cutting force" if label == "Fc" else "feed force", unit))
        ax.invert_xaxis()
        ax.grid(True, lw=0.3)
        legend(ax)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "perf_replicas.png"), dpi=110)
    plt.close(fig)


def replica_section(ensembles, uni, ref):
    L = []
    w = L.append
    seeds = sorted({r["seed"] for e in ensembles for r in e["members"]})
    fin = ensembles[0]["ref"] if ensembles else None
    w("## Particle placement: ensembles of jittered lattices\n")
    w("One run measures one placement of the particles. The chip's fluctuations, the remesher's removals and "
      "where the tool edge meets the lattice all depend on it, so two placements at the same spacing give "
      "different steady forces. Here every spacing runs on %d jittered lattices (`Geometry/Jitter` = %g, "
      "`Geometry/Jitter seed` = %s; each interior lattice node moved by a pseudo-random fraction in "
      "(−%g, %g) of the spacing per axis, face nodes within their faces), TOL off, Δt = %.3g s, the steps of "
      "the grid. The ensemble mean over the seeds that completed, with its standard error SE = sd/√K, "
      "is the result of a spacing without the luck of one placement; errors are against the finest ensemble "
      "with K ≥ 2 (%s), σ = √(SE² + SE_ref²)/|ref|. Members that failed are listed and not averaged." % (
          len(seeds), REPLICA_JITTER, ", ".join(map(str, seeds)), REPLICA_JITTER, REPLICA_JITTER, DT_NOMINAL,
          "h = %g mm" % fin["h"] if fin else "none"))
    w("")
    w("| h [mm] | completed | failed members | Fc members [N] | Fc mean ± SE [N] | err Fc ± σ | Ff mean ± SE [N] | "
      "err Ff ± σ | Tmax mean ± SE [K] | err Tmax ± σ | regular lattice Fc [N] | wall mean [s] | CPU mean [s] |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for e in ensembles:
        failed = [r for r in e["members"] if not r["ok"]]
        reg = [r for r in uni if abs(r["h"] - e["h"]) < 1e-9]

        def ms(key, spec):
            q = e[key]
            return "%s ± %s" % (fmt(q["mean"], spec), fmt(q["se"], spec))

        def er(key):
            q = e[key]
            if e is fin:
                return "(reference)"
            return "%s ± %s" % (fmt(100 * q["err"], "%.2f%%"), fmt(100 * q["err_sigma"], "%.1f%%"))
        w("| %g | %d/%d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            e["h"], len(e["done"]), len(e["members"]),
            "; ".join("seed %d: %s" % (r["seed"], r["status"][:160]) for r in failed) or "–",
            ", ".join("%.0f" % x for x in e["steady_cutting_force_mean"]["values"]) or "–",
            ms("steady_cutting_force_mean", "%.1f"), er("steady_cutting_force_mean"),
            ms("steady_feed_force_mean", "%.1f"), er("steady_feed_force_mean"),
            ms("max_temperature", "%.0f"), er("max_temperature"),
            fmt(reg[0]["summary"].get("steady_cutting_force_mean"), "%.1f") if reg else "–",
            fmt(sum(e["wall"]) / len(e["wall"]) if e["wall"] else float("nan"), "%.1f"),
            fmt(sum(e["cpu"]) / len(e["cpu"]) if e["cpu"] else float("nan"), "%.1f")))
    w("")
    # The regular lattice against the ensemble of its spacing: is it a typical placement?
    rows = []
    for e in ensembles:
        reg = [r for r in uni if abs(r["h"] - e["h"]) < 1e-9 and r["summary"].get("steady_cutting_force_mean")]
        q = e["steady_cutting_force_mean"]
        if reg and math.isfinite(q["sd"]):
            d = reg[0]["summary"]["steady_cutting_force_mean"] - q["mean"]
            rows.append("h = %g mm: %+.1f%% (%.1f member standard deviations)" % (
                e["h"], 100 * d / q["mean"], d / q["sd"] if q["sd"] > 0 else float("nan")))
    if rows:
        w("Steady cutting force of the regular lattice against the ensemble mean of its spacing: %s." %
          "; ".join(rows))
    # Richardson through the three finest ensemble means (less noisy than single runs).
    for key, label, unit in ENSEMBLE_KEYS:
        pts = [(e["h"], e[key]["mean"]) for e in ensembles if len(e["done"]) >= 2 and math.isfinite(e[key]["mean"])]
        rr = richardson([p_[0] for p_ in pts], [p_[1] for p_ in pts])
        if rr is None:
            w("* %s: Richardson extrapolation through the three finest ensemble means not applicable (not "
              "monotone, or observed order outside [%g, %g])." % (label, P_RANGE[0], P_RANGE[1]))
        else:
            f0 = rr[0]
            w("* %s: Richardson extrapolation through the three finest ensemble means: f0 = %.4g %s, observed "
              "order p = %.2f; ensemble errors against f0: %s." % (
                  label, f0, unit, rr[1], ", ".join("h = %g mm: %.2f%%" % (e["h"], 100 * abs(e[key]["mean"] - f0) / abs(f0))
                                                    for e in ensembles if math.isfinite(e[key]["mean"]))))
    w("")
    ok = [e for e in ensembles if e is not fin and math.isfinite(e["steady_cutting_force_mean"]["err"])]
    if fin is not None:
        strict = [e for e in ok if e["steady_cutting_force_mean"]["err"] <= 0.02]
        within = [e for e in ok if e["steady_cutting_force_mean"]["err"] <=
                  max(0.02, 2 * e["steady_cutting_force_mean"]["err_sigma"])]
        w("Coarsest spacing whose ensemble cutting-force error is ≤ 2%% against the h = %g mm ensemble: %s. "
          "Within 2σ of 2%% or of 0: %s.\n" % (
              fin["h"],
              ("h = %g mm" % max(e["h"] for e in strict)) if strict else "none",
              ("h = %g mm" % max(e["h"] for e in within)) if within else "none"))
    w("![steady forces against h: jittered ensembles and regular lattice](figures/perf_replicas.png)\n")
    return L


def refinement_pays_section(w, uni, tol, ref):
    """Does refinement pay?  For every TOL run: its larger steady force error
    (max of the Fc and Ff errors against the reference), and the cheapest
    uniform run (not the reference) whose larger error is at most that, with
    the ratios of particles and of wall time.  All from the runs' numbers."""
    forces = ("steady_cutting_force_mean", "steady_feed_force_mean")

    def worst(r):
        return max(r["err"][k] for k in forces)

    cand = [r for r in uni if r is not ref and all(math.isfinite(r["err"][k]) for k in forces)]
    rows = [r for r in tol if all(math.isfinite(r["err"][k]) for k in forces)]
    if not rows or not cand:
        return
    w("\n### Does refinement pay?\n")
    w("For each TOL run: its steady Fc and Ff errors against `%s`, and the cheapest uniform run (fewest "
      "particles, reference excluded) whose larger error of the two is at most the TOL run's larger error. "
      "Ratios below 1: the TOL run needs fewer particles and less wall time for that accuracy.\n" %
      (ref["name"] if ref else "–"))
    w("| TOL run | err Fc | err Ff | N mean | wall [s] | uniform run at least as accurate | its err Fc | its err Ff | "
      "N mean | wall [s] | N ratio | wall ratio |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        good = [u for u in cand if worst(u) <= worst(r)]
        u = min(good, key=lambda u: u["mean_nodes"]) if good else None
        cells = ["none: more accurate than every uniform run but the reference"] + ["–"] * 6 if u is None else [
            u["name"], fmt(100 * u["err"][forces[0]], "%.2f%%"), fmt(100 * u["err"][forces[1]], "%.2f%%"),
            fmt(u["mean_nodes"], "%.0f"), fmt(u["wall"], "%.1f"), fmt(r["mean_nodes"] / u["mean_nodes"], "%.2f"),
            fmt(r["wall"] / u["wall"], "%.2f")]
        w("| %s | %s | %s | %s | %s | %s |" % (
            r["name"], fmt(100 * r["err"][forces[0]], "%.2f%%"), fmt(100 * r["err"][forces[1]], "%.2f%%"),
            fmt(r["mean_nodes"], "%.0f"), fmt(r["wall"], "%.1f"), " | ".join(cells)))
    w("")


def write_outputs(results, args, steps, started, finished):
    figdir = args.figdir
    os.makedirs(figdir, exist_ok=True)
    # the solvers series has its own section and CSV; the rest of the page is
    # about the other series
    solver_res = [r for r in results if "solvers" in r["series"]]
    replica_res = [r for r in results if "replicas" in r["series"]]
    results = [r for r in results if "solvers" not in r["series"] and "replicas" not in r["series"]]
    if solver_res:
        solver_csv(solver_res, os.path.join(figdir, "perf_solvers.csv"))
    if solver_res and not results:
        # --series solvers alone: a page with that section only (the figures
        # and CSV files of the other series are left as they are)
        L = header_lines(solver_res, args, started, finished, ["perf_solvers.csv"]) + solver_section(solver_res, args)
        with open(args.doc, "w") as f:
            f.write("\n".join(L) + "\n")
        print("wrote %s and %s/perf_solvers.csv" % (args.doc, figdir))
        return
    ok = [r for r in results if r["ok"]]
    grid = [r for r in results if "scaling" not in r["series"]]  # the speed-against-error grid
    gok = [r for r in grid if r["ok"]]
    scal = sorted([r for r in ok if "scaling" in r["series"]], key=lambda r: r["mean_nodes"])
    uni = sorted([r for r in ok if "uniform" in r["series"]], key=lambda r: -r["h"])
    tol = sorted([r for r in ok if "tol" in r["series"]], key=lambda r: -r["h"])
    dts = sorted([r for r in ok if "dt" in r["series"]], key=lambda r: -r["dt"])

    # Reference: the finest uniform run at nominal Δt (spatial), the
    # smallest Δt of the Δt series (temporal). A finest run that failed late
    # (≥ PARTIAL_FRACTION of the travel) still serves, over the common travel.
    uni_pool = uni + [r for r in results if r.get("partial") and "uniform" in r["series"]]
    ref = min(uni_pool, key=lambda r: r["h"]) if uni_pool else None
    ref_dt = min(dts, key=lambda r: r["dt"]) if dts else None
    rich = {}
    for key, _, _ in QUANTITIES:
        pts = [(r["h"], r["summary"].get(key)) for r in uni if r["summary"].get(key) is not None]
        rich[key] = richardson([p[0] for p in pts], [p[1] for p in pts])

    def err(r, key):
        base = ref_dt if ("dt" in r["series"] and "uniform" not in r["series"] and ref_dt) else ref
        return relative_error(r, base, key)

    def err_sigma(r, key):
        base = ref_dt if ("dt" in r["series"] and "uniform" not in r["series"] and ref_dt) else ref
        return error_uncertainty(r, base, key)

    def err_rich(r, key):
        if rich.get(key) is None:
            return float("nan")
        v = r["summary"].get(key)
        f0 = rich[key][0]
        return abs(v - f0) / abs(f0) if v is not None and f0 != 0 else float("nan")

    for r in results:
        use = (r["ok"] or r.get("partial")) and "scaling" not in r["series"]  # scaling: a few steps of transient
        r["err"] = {k: (err(r, k) if use else float("nan")) for k, _, _ in QUANTITIES}
        r["err_sigma"] = {k: (err_sigma(r, k) if use else float("nan")) for k, _, _ in QUANTITIES}
        r["err_rich"] = {k: (err_rich(r, k) if use else float("nan")) for k, _, _ in QUANTITIES}

    # ---- CSV of everything
    cols = ["name", "series", "h_mm", "nx", "ny", "refine", "dt", "steps", "status", "wall_s", "cpu_s",
            "cpu_over_wall", "maxrss_MB", "n_nodes_final", "n_nodes_mean", "n_dofs_final", "newton_total",
            "newton_per_step", "cut_backs", "time_per_step_s", "Fc_N", "Fc_std_N", "Ff_N", "Ff_std_N",
            "Tmax_K", "err_Fc", "err_Ff", "err_Tmax", "err_rich_Fc", "err_rich_Ff", "err_rich_Tmax",
            "load_before", "load_after"]
    phase_keys = []
    for r in results:
        for k in r["summary"].get("phase_seconds", {}):
            if k not in phase_keys:
                phase_keys.append(k)
    with open(os.path.join(figdir, "perf_runs.csv"), "w") as f:
        f.write(",".join(cols + ["phase_" + k.replace(" ", "_").replace("(", "").replace(")", "")
                                 for k in phase_keys]) + "\n")
        for r in results:
            s = r["summary"]
            nd = r["steps_done"] or float("nan")
            vals = [r["name"], "+".join(r["series"]), r["h"], r["nx"], r["ny"], int(r["refine"]), r["dt"],
                    r["steps"], r["status"].replace(",", ";"), r["wall"], r["cpu"], r["cpu"] / r["wall"],
                    r["maxrss_kb"] / 1024, s.get("n_nodes"), r["mean_nodes"], s.get("n_dofs"),
                    s.get("newton_iterations_total"), (s.get("newton_iterations_total") or 0) / nd,
                    s.get("time_step_cut_backs"), r["time_per_step"],
                    s.get("steady_cutting_force_mean"), s.get("steady_cutting_force_std"),
                    s.get("steady_feed_force_mean"), s.get("steady_feed_force_std"), s.get("max_temperature"),
                    r["err"]["steady_cutting_force_mean"], r["err"]["steady_feed_force_mean"],
                    r["err"]["max_temperature"], r["err_rich"]["steady_cutting_force_mean"],
                    r["err_rich"]["steady_feed_force_mean"], r["err_rich"]["max_temperature"],
                    r["load_before"][0], r["load_after"][0]]
            vals += [s.get("phase_seconds", {}).get(k) for k in phase_keys]
            f.write(",".join("" if v is None else (("%.6g" % v) if isinstance(v, float) else str(v))
                             for v in vals) + "\n")

    # ---- Pareto plots, one per quantity
    markers = {"uniform": ("o", "C0", "uniform particles"), "tol": ("s", "C1", "TOL refinement on"),
               "dt": ("^", "C2", "Δt series (h = %g mm), vs smallest Δt" % (dts[0]["h"] if dts else 0))}
    for key, label, unit in QUANTITIES:
        fig, ax = plt.subplots(figsize=(6, 4.2))
        allpts = []
        for series, (m, c, lab) in markers.items():
            rs = [r for r in gok if series in r["series"] and r["err"][key] > 0]
            if series == "dt":
                rs = [r for r in rs if "uniform" not in r["series"]]
            if not rs:
                continue
            ax.loglog([r["wall"] for r in rs], [r["err"][key] for r in rs], m, color=c, label=lab, ms=7)
            for r in rs:
                tag = ("h=%g" % r["h"]) if series != "dt" else ("Δt×%g" % r["dt_factor"])
                ax.annotate(tag, (r["wall"], r["err"][key]), textcoords="offset points", xytext=(4, 3),
                            fontsize=7)
                if series != "dt":
                    allpts.append((r["wall"], r["err"][key], r["name"]))
        front = pareto(allpts)
        if len(front) > 1:
            ax.loglog([p[0] for p in front], [p[1] for p in front], "k--", lw=0.8, label="Pareto front")
        ax.axhline(0.02, color="grey", lw=0.6, ls=":", label="2 %")
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("relative error in steady %s" % label if "force" in label else "relative error in %s" % label)
        ax.set_title("%s error vs wall time (ref. %s, not shown)" % (label, ref["name"] if ref else "–"),
                     fontsize=9)
        ax.grid(True, which="both", lw=0.3)
        legend(ax)
        fig.tight_layout()
        fig.savefig(os.path.join(figdir, "perf_pareto_%s.png" % key.split("_")[1 if "steady" in key else 0]),
                    dpi=110)
        plt.close(fig)

    # ---- time per step vs N
    nom = [r for r in gok if r["dt_factor"] == 1.0]
    fit_uni = fit_power([r["mean_nodes"] for r in uni], [r["time_per_step"] for r in uni]) if len(uni) >= 2 \
        else (float("nan"), float("nan"))
    fit_all = fit_power([r["mean_nodes"] for r in nom], [r["time_per_step"] for r in nom]) if len(nom) >= 2 \
        else (float("nan"), float("nan"))
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for series, (m, c, lab) in list(markers.items())[:2]:
        rs = [r for r in nom if series in r["series"]]
        if rs:
            ax.loglog([r["mean_nodes"] for r in rs], [r["time_per_step"] for r in rs], m, color=c, label=lab)
            rs_solve = [r for r in rs if phase(r, "linear solve") > 0]
            ax.loglog([r["mean_nodes"] for r in rs_solve],
                      [phase(r, "linear solve") / r["steps_done"] for r in rs_solve], m, mfc="none", color=c,
                      label=lab + ": linear solve only")
    if uni and math.isfinite(fit_uni[0]):
        xs = [min(r["mean_nodes"] for r in nom), max(r["mean_nodes"] for r in nom)]
        ax.loglog(xs, [fit_uni[1] * x ** fit_uni[0] for x in xs], "k--", lw=0.8,
                  label="fit (uniform): ∝ N^%.2f" % fit_uni[0])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("N = particles (mean over the run)")
    ax.set_ylabel("wall time per step [s]")
    ax.grid(True, which="both", lw=0.3)
    legend(ax)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "perf_time_per_step.png"), dpi=110)
    plt.close(fig)

    # ---- N-scaling series: fits, CSV, figure
    scal_fits = {}
    for key, _, _, _ in SCALING_METRICS:
        pts = [(r["mean_nodes"], r[key]) for r in scal if math.isfinite(r.get(key, float("nan"))) and r[key] > 0]
        scal_fits[key] = fit_power([p_[0] for p_ in pts], [p_[1] for p_ in pts]) if len(pts) >= 2 else \
            (float("nan"), float("nan"))
        scal_fits[key + "_range"] = (min((p_[0] for p_ in pts), default=float("nan")),
                                     max((p_[0] for p_ in pts), default=float("nan")), len(pts))
    scaling_all = [r for r in results if "scaling" in r["series"]]
    if scaling_all:
        with open(os.path.join(figdir, "perf_scaling.csv"), "w") as f:
            keys = [k for k, _, _, _ in SCALING_METRICS]
            f.write("name,status,nx,ny,n_particles_mean,n_dofs,steps,contact_steps,newton_per_step,cut_backs,"
                    "remeshes,wall_seconds,%s,step_walls,cpu_s,maxrss_MB,load_before,load_after\n" % ",".join(keys))
            for r in scaling_all:
                sm = r["summary"]
                f.write(",".join(str(x) for x in [
                    r["name"], r["status"].replace(",", ";"), r["nx"], r["ny"], "%.1f" % r["mean_nodes"],
                    sm.get("n_dofs", ""), r["steps_done"], " ".join(map(str, r.get("contact_steps", []))),
                    " ".join("%d" % row["newton_iterations"] for row in r["forces"]),
                    sm.get("time_step_cut_backs", ""), sm.get("remeshes", ""), sm.get("wall_seconds", "")]
                    + ["%.6g" % r.get(k, float("nan")) for k in keys]
                    + [" ".join("%d:%.4f" % (k, t) for k, t in sorted(r.get("step_wall", {}).items())),
                       "%.3f" % r["cpu"], "%.1f" % (r["maxrss_kb"] / 1024), r["load_before"][0],
                       r["load_after"][0]]) + "\n")
    if scal:
        fig, ax = plt.subplots(figsize=(6.4, 4.6))
        for key, lab, m, c in SCALING_METRICS:
            pts = [(r["mean_nodes"], r[key]) for r in scal if math.isfinite(r.get(key, float("nan"))) and r[key] > 0]
            if not pts:
                continue
            b, a = scal_fits[key]
            ax.loglog([p_[0] for p_ in pts], [p_[1] for p_ in pts], m, color=c, ms=6,
                      label="%s: ∝ N^%s" % (lab, fmt(b, "%.2f")))
            if math.isfinite(b):
                xs = [pts[0][0], pts[-1][0]]
                ax.loglog(xs, [a * x ** b for x in xs], "--", color=c, lw=0.8)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("N = particles")
        ax.set_ylabel("wall time [s]")
        ax.set_title("N-scaling, %s steps of prm/cut2d.prm per N (dashed: least-squares power laws)" %
                     "/".join(sorted({str(r["steps_done"]) for r in scal})), fontsize=8)
        ax.grid(True, which="both", lw=0.3)
        legend(ax)
        fig.tight_layout()
        fig.savefig(os.path.join(figdir, "perf_scaling.png"), dpi=110)
        plt.close(fig)

    # ---- markdown
    ensembles = replica_ensembles(replica_res)
    if replica_res:
        replica_outputs(ensembles, uni, figdir)
    L = header_lines(results + solver_res + replica_res, args, started, finished,
                     ["perf_runs.csv"] + (["perf_scaling.csv"] if scaling_all else []) +
                     (["perf_solvers.csv"] if solver_res else []) + (["perf_replicas.csv"] if replica_res else []))
    w = L.append
    variant = "quick" if args.quick else "full"
    v = VARIANTS[variant]
    travel = steps * DT_NOMINAL * 3.3333e3

    w("## The grid (%s variant)\n" % variant)
    w("* scene: `%s` with %d steps of Δt = %.3g s (%.0f%% of the 500 nominal steps): %.3f mm of tool "
      "travel instead of %.2f mm. Steady values are the mean over the last third of that travel "
      "(summary.json), so they are the quantities *of this shortened scene*." %
      (shown_path(args.prm, args), steps, DT_NOMINAL, 100 * steps / STEPS_NOMINAL, travel, TRAVEL_MM))

    def skipped(series):
        return "" if series in args.series_list else " **Not run this time** (`--series %s`)." % args.series
    w("* uniform particles: h = %s mm (`Geometry/Subdivisions` = round(3.7/h), round(1.8/h)).%s" %
      (", ".join("%g" % h for h in v["spacings"]), skipped("uniform")))
    w("* TOL refinement on: h = %s mm, `Refinement tolerance` = %g W/m, `Minimum element size` = %g·h, `Maximum element size` = %g·h (coarsening of the cold bulk "
      "allowed up to that).%s" % (", ".join("%g" % h for h in v["tol_spacings"]), args.tol, args.min_size_factor,
                                 args.max_size_factor, skipped("tol")))
    w("* time steps: h = %g mm, Δt = %s × 1.33e-6 s, the same travel.%s" %
      (v["dt_spacing"], ", ".join("%g" % f for f in v["dt_factors"]), skipped("dt")))
    w("* error: relative to the **finest uniform run** `%s` (h = %g mm) for the spatial series, and to the "
      "smallest Δt (`%s`) for the Δt series. Richardson extrapolation f(h) = f0 + C h^p through the three "
      "finest uniform runs:" % (ref["name"] if ref else "–", ref["h"] if ref else float("nan"),
                                ref_dt["name"] if ref_dt else "–"))
    if ref is not None and not ref["ok"]:
        w("* **the finest uniform run failed late**, at %.0f%% of its travel (%.3f mm; a failed run counts "
          "when it got at least %.0f%% of the way). It still serves as the reference: every error against it "
          "compares the two runs over the travel both completed, L = min(L_run, L_ref), i.e. the mean force "
          "over [2L/3, L] and the maximum temperature up to L, from forces.csv. The same rule gives errors to "
          "the other runs that failed late." % (
              100 * travel_m(ref) / (ref["steps"] * ref["dt"] * TOOL_SPEED), 1e3 * travel_m(ref),
              100 * PARTIAL_FRACTION))
    for key, label, unit in QUANTITIES:
        rr = rich[key]
        if rr is None:
            w("  * %s: not applicable (the three finest values are not monotone, or the observed order is "
              "outside [%g, %g]: not in the asymptotic range); errors against the finest run only." %
              (label, P_RANGE[0], P_RANGE[1]))
        else:
            w("  * %s: f0 = %.4g %s, observed order p = %.2f (column `err_rich_*` of perf_runs.csv)." %
              (label, rr[0], unit, rr[1]))
    if tol and ref and args.min_size_factor * min(r["h"] for r in tol) < ref["h"]:
        w("* caution: TOL refinement refines the shear zone down to %g·h, i.e. to %g mm in `%s`, finer than "
          "the uniform reference (%g mm). There the \"error\" of the TOL runs contains the reference's own "
          "discretization error and is not an error of the TOL run alone." %
          (args.min_size_factor, args.min_size_factor * min(r["h"] for r in tol),
           min(tol, key=lambda r: r["h"])["name"], ref["h"]))
    if scaling_all:
        w("* N-scaling series: %s; uniform particles, TOL off, Δt = %.3g s, %s steps each (details in its "
          "section below)." % (", ".join("N ≈ %s (`Geometry/Subdivisions` = %d,%d: %d particles)" % (
              n_tag(r["n_target"]).replace("p", "."), r["nx"], r["ny"], (r["nx"] + 1) * (r["ny"] + 1))
              for r in scaling_all), DT_NOMINAL, "/".join(sorted({str(r["steps"]) for r in scaling_all}))))
    failed = [r for r in results if not r["ok"]]
    if failed:
        w("* failed runs (not in the plots): " + "; ".join("`%s`: %s" % (r["name"], r["status"]) for r in failed))
    w("")

    def pm(r, key):
        e, sg = r["err"][key], r.get("err_sigma", {}).get(key, float("nan"))
        if not math.isfinite(sg):
            return fmt(100 * e, "%.2f%%")
        return "%s ± %.1f%%" % (fmt(100 * e, "%.2f%%"), 100 * sg)

    w("## Results\n")
    w("| run | h [mm] | TOL | Δt [s] | steps | N mean (final) | DoFs final | Newton/step | cut-backs | wall [s] | "
      "CPU [s] | s/step | peak RSS [MB] | Fc [N] | Ff [N] | Tmax [K] | err Fc | err Ff | err Tmax |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in grid:
        s = r["summary"]
        nd = r["steps_done"] or float("nan")
        w("| %s | %g | %s | %.3g | %s | %s (%s) | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["name"] + ("" if r["ok"] else " (**%s**)" % r["status"]), r["h"], "on" if r["refine"] else "off",
            r["dt"], r["steps_done"], fmt(r["mean_nodes"], "%.0f"), s.get("n_nodes", "–"), s.get("n_dofs", "–"),
            fmt((s.get("newton_iterations_total") or float("nan")) / nd, "%.2f"), s.get("time_step_cut_backs", "–"),
            fmt(r["wall"], "%.1f"), fmt(r["cpu"], "%.1f"), fmt(r["time_per_step"], "%.3f"),
            fmt(r["maxrss_kb"] / 1024, "%.0f"),
            fmt(s.get("steady_cutting_force_mean"), "%.1f"), fmt(s.get("steady_feed_force_mean"), "%.1f"),
            fmt(s.get("max_temperature"), "%.0f"),
            pm(r, "steady_cutting_force_mean"), pm(r, "steady_feed_force_mean"),
            fmt(100 * r["err"]["max_temperature"], "%.2f%%")))
    w("\nerr Fc and err Ff: the relative error ± its 1σ uncertainty, from the batch-means standard errors "
      "of the two steady means (the last third of the travel cut into 5 consecutive pieces; "
      "SE = std(piece means)/√5; σ = √(SE² + SE_ref²)/|f_ref|). The chip makes the forces fluctuate on a "
      "time scale of tens of steps, so a steady mean carries an uncertainty of a few per cent, and errors "
      "below about 2σ are not resolved by these runs.\n")
    # temporal errors of the Δt series (against its smallest Δt)
    if ref_dt is not None and len(dts) > 1:
        w("\nΔt series at h = %g mm, errors against the smallest Δt (`%s`):\n" % (ref_dt["h"], ref_dt["name"]))
        w("| run | Δt [s] | steps | Newton/step | cut-backs | wall [s] | CPU [s] | Fc [N] | Ff [N] | Tmax [K] | "
          "err Fc | err Ff | err Tmax |")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in dts:
            s = r["summary"]
            e = r["err_dt"] = {key: relative_error(r, ref_dt, key) for key, _, _ in QUANTITIES}
            w("| %s | %.3g | %d | %.2f | %s | %.1f | %.1f | %s | %s | %s | %s | %s | %s |" % (
                r["name"], r["dt"], r["steps_done"], (s.get("newton_iterations_total") or 0) / r["steps_done"],
                s.get("time_step_cut_backs", "–"), r["wall"], r["cpu"],
                fmt(s.get("steady_cutting_force_mean"), "%.1f"), fmt(s.get("steady_feed_force_mean"), "%.1f"),
                fmt(s.get("max_temperature"), "%.0f"),
                fmt(100 * e["steady_cutting_force_mean"], "%.2f%%"), fmt(100 * e["steady_feed_force_mean"], "%.2f%%"),
                fmt(100 * e["max_temperature"], "%.2f%%")))
    w("\nErrors of the reference runs are 0 by definition; in the first table the Δt-only runs are compared "
      "with the smallest Δt, all others with the finest uniform run. N mean is the particle count averaged over the "
      "steps (forces.csv), DoFs are those of the u–p system at the end (3 per particle in 2D).\n")
    refinement_pays_section(w, uni, tol, ref)
    w("![cutting force error vs wall time](figures/perf_pareto_cutting.png)\n")
    w("![feed force error vs wall time](figures/perf_pareto_feed.png)\n")
    w("![max temperature error vs wall time](figures/perf_pareto_max.png)\n")

    # phases
    w("## Phase breakdown (summary.json `phase_seconds`)\n")
    w("`pfem_cut` reports the deal.II TimerOutput sections `mechanics (Newton)`, `remeshing`, `thermal`, "
      "`output` and, inside `remeshing`, the scopes `remeshing: smoothing Gauss -> nodes`, "
      "`remeshing: Delaunay + alpha-shape + quality + refinement`, `remeshing: rebuild mesh + DoFs + matrix`, "
      "`remeshing: transfer nodes -> Gauss`; and accumulated timers: `assembly`, `linear solve` (inside "
      "`mechanics (Newton)`), `contact` (inside `assembly`), `Delaunay`, `alpha-shape and quality`, "
      "`refinement and bodies` (inside the remesher call, i.e. inside the Delaunay + α-shape + quality + "
      "refinement scope). The columns below are computed from them as follows (seconds, in parentheses the "
      "share of the program's wall time):\n")
    for col, how in PHASE_COLUMNS:
        w("* %s = %s" % (col, how))
    w("* non-solve / solve = (wall − `linear solve`) / `linear solve`; remeshing / step = `remeshing` / wall "
      "(the share of the step time spent remeshing)\n")
    w("`Delaunay` is every Delaunay (re)triangulation of a remesh (the first one and those after particle "
      "removal and insertion); `alpha-shape and quality` the α-shape with the tool-aware removal and the "
      "boundary classification; `refinement and bodies` the rest of the remesher call (sliver/short-edge "
      "quality control, TOL insertion and coarsening, body detection, the output cloud). Rebuild = new "
      "triangulation, DoF numbering, sparsity pattern and matrix. Every `assemble()` call (at each Newton "
      "iterate and at each line-search trial point, always residual and matrix, return mapping included) "
      "is in `assembly`, so \"Newton rest\" is the initial guess, the norms and convergence tests and the "
      "line-search updates. Newton attempts that fail before a Δt cut-back are included in all Newton "
      "columns. Remeshing rest is the particle cloud built from the fields before the remesh plus the "
      "difference between the TimerOutput scope and the remesher's own timer.\n")
    cols = [c for c, _ in PHASE_COLUMNS]
    w("| run | wall [s] | remeshing | %s | Newton | %s | non-solve / solve | remeshing / step |" % (
        " | ".join(cols[:5]), " | ".join(cols[5:])))
    w("|---" * (len(cols) + 6) + "|")
    untimed, dagger = [], False
    for r in gok + scal:
        b = phase_breakdown(r)
        total, sol, rem = b["wall"], b["linear solve"], b["remeshing"]
        r["non_solve_ratio"] = (total - sol) / sol if sol > 0 else float("nan")
        r["remesh_frac"] = rem / total if total > 0 else float("nan")
        if total > 0 and math.isfinite(b["untimed"]):
            untimed.append(b["untimed"] / total)

        def pc(x):
            if not (math.isfinite(x) and total > 0):
                return "–"
            q = 100 * x / total
            return "%s (%s%%)" % (fmt(x, "%.3g"), ("%.1f" if abs(q) < 10 else "%.0f") % q)
        cells = [pc(b[c]) for c in cols]
        if not math.isfinite(b["contact"]) and math.isfinite(b["assembly"]):
            cells[cols.index("assembly (excl. contact)")] = pc(b["assembly"]) + " †"
            dagger = True
        w("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["name"], fmt(total, "%.3g"), pc(rem), " | ".join(cells[:5]), pc(b["mechanics (Newton)"]),
            " | ".join(cells[5:]), fmt(r["non_solve_ratio"], "%.2f"), fmt(100 * r["remesh_frac"], "%.1f%%")))
    w("\nwall = the program's own wall time of the time loop (summary.json `wall_seconds`; setup before the "
      "time loop excluded). The remeshing columns add up to `remeshing`, the Newton columns to "
      "`mechanics (Newton)`; remeshing + Newton + thermal + output leave %s of the wall time untimed "
      "(state commit, displacement update, log lines). The `N…` rows are the few-step runs of the N-scaling "
      "series (mostly the start of the cut, see below), the others the grid runs.%s%s\n" % (
          ("%.1f–%.1f%%" % (100 * min(untimed), 100 * max(untimed))) if untimed else "–",
          " † `contact` not reported by that run's binary: assembly including contact." if dagger else "",
          " A – means that the run's summary.json (older binary) lacks the key." if any(
              not math.isfinite(phase_breakdown(r)["rebuild"]) for r in gok + scal) else ""))

    w("## Time per step against N: the grid runs\n")
    w("![time per step vs N](figures/perf_time_per_step.png)\n")
    nmin = min((r["mean_nodes"] for r in nom), default=float("nan"))
    nmax = max((r["mean_nodes"] for r in nom), default=float("nan"))
    w("Least-squares fit of log(wall time per step) against log(N) at Δt = 1.33e-6 s over the whole "
      "(shortened) scene of the grid runs, wall time of the harness including setup: **exponent %s** over the "
      "uniform runs (N = %s–%s), %s over uniform and TOL runs together (N = %s–%s). The N-scaling series "
      "below covers N ≈ 1e3–1e5 with a few steps per N.\n" % (
          fmt(fit_uni[0], "%.2f"), fmt(min((r["mean_nodes"] for r in uni), default=float("nan")), "%.0f"),
          fmt(max((r["mean_nodes"] for r in uni), default=float("nan")), "%.0f"),
          fmt(fit_all[0], "%.2f"), fmt(nmin, "%.0f"), fmt(nmax, "%.0f")))

    if scaling_all:
        w("## N-scaling: time per step against N (%s particles)\n" % "–".join(
            n_tag(x).replace("p", ".") for x in (min(r["n_target"] for r in scaling_all),
                                                 max(r["n_target"] for r in scaling_all))))
        free = sorted({tuple(r.get("free_steps", [])) for r in scal})
        csteps = sorted({tuple(r.get("contact_steps", [])) for r in scal})
        w("Each run is `%s` with uniform particles at the `Geometry/Subdivisions` below, TOL refinement off, "
          "Δt = %.3g s and `Time/Number of steps` = %s, no output. The tool starts 10 µm from the workpiece "
          "and advances 4.4 µm per step, so the first steps have no contact: in these runs the steps without "
          "contact were %s and the steps with contact %s (forces.csv `active_contact_nodes` > 0). So the "
          "series measures the **start of the cut** (first contact, a few µm of tool travel), not steady "
          "cutting. What is measured:\n" % (
              shown_path(args.prm, args), DT_NOMINAL,
              "/".join(sorted({str(r["steps"]) for r in scaling_all})),
              " / ".join(", ".join(map(str, t)) or "none" for t in free) or "–",
              " / ".join(", ".join(map(str, t)) or "none" for t in csteps) or "–"))
        w("* **wall / step, all steps** = summary.json `wall_seconds` / steps: the program's time loop, "
          "**including** the contact-free steps (1 Newton iteration each; step 1 has no remesh), setup "
          "excluded.")
        w("* **wall / step, steps with contact** = mean over the steps with contact of that step's wall time, "
          "which the harness takes between consecutive progress lines (timestamps of the pipe): the output of "
          "the previous step, the remesh before the step, Newton and thermal. The contact-free steps are "
          "**excluded**.")
        w("* **linear solve / Newton iteration** = `linear solve` / Newton iterations of all steps (one "
          "UMFPACK solve per iteration; the symbolic factorization is redone after every remesh, i.e. in the "
          "first iteration of each step).")
        w("* **assembly / Newton iteration** = (`assembly` − `contact`) / Newton iterations (there is one "
          "assembly more per step than iterations, plus one per line-search cut).")
        w("* **remeshing / remesh** = `remeshing` / summary.json `remeshes` (no remesh before step 1).")
        w("* Newton iterations are those of the converged steps (summary.json, forces.csv); the time of failed "
          "attempts before a Δt cut-back is in the totals (cut-backs: column below).\n")
        w("| run | cells | N | DoFs | steps | Newton its per step | cut-backs | wall [s] | wall / step, all [s] | "
          "wall / step, contact [s] | linear solve / it [s] | assembly / it [s] | remeshing / remesh [s] | "
          "CPU / wall | peak RSS [MB] | load |")
        w("|---" * 16 + "|")
        for r in sorted(scaling_all, key=lambda r: r["n_target"]):
            sm = r["summary"]
            w("| %s | %d×%d | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                r["name"] + ("" if r["ok"] else " (**%s**)" % r["status"][:120]), r["nx"], r["ny"],
                fmt(r["mean_nodes"], "%.0f"), sm.get("n_dofs", "–"), r["steps_done"],
                " ".join("%d" % row["newton_iterations"] for row in r["forces"]) or "–",
                sm.get("time_step_cut_backs", "–"), fmt(sm.get("wall_seconds"), "%.3g"),
                fmt(r.get("wall_per_step"), "%.3g"), fmt(r.get("contact_step_wall"), "%.3g"),
                fmt(r.get("solve_per_it"), "%.3g"), fmt(r.get("assembly_per_it"), "%.3g"),
                fmt(r.get("remesh_per_remesh"), "%.3g"), fmt(r["cpu"] / r["wall"] if r["wall"] else None, "%.2f"),
                fmt(r["maxrss_kb"] / 1024, "%.0f"),
                "%.1f/%.1f" % (r["load_before"][0], r["load_after"][0])))
        w("\nPower-law fits t = a·N^b (least squares in log–log over the completed runs; N = particles, mean "
          "over the steps):\n")
        w("| quantity | exponent b | a [s] | runs | N range |")
        w("|---|---|---|---|---|")
        for key, lab, _, _ in SCALING_METRICS:
            b, a = scal_fits[key]
            lo, hi, npts = scal_fits[key + "_range"]
            w("| %s | **%s** | %s | %d | %s–%s |" % (lab, fmt(b, "%.2f"), fmt(a, "%.3g"), npts, fmt(lo, "%.0f"),
                                                   fmt(hi, "%.0f")))
        w("\n![time per step vs N, N-scaling series](figures/perf_scaling.png)\n")
        w("A run of a few steps per N is short (for small N a fraction of a second), so its times carry "
          "the noise of the machine (load column: 1-min load average before/after the run).\n")

    # targets
    # completed runs of the full variant (500 steps), if any: --full-dir
    full = []
    if args.full_dir and os.path.isdir(args.full_dir):
        for fr_ in make_runs("full", args.tol, args.min_size_factor, args.max_size_factor, series=GRID_SERIES)[0]:
            if os.path.exists(os.path.join(args.full_dir, fr_["name"], "bench_meta.json")):
                full.append(run_one(args.binary, args.prm, fr_, args.full_dir, True, args.threads))
    if full:
        fok = [r for r in full if r["ok"] and "uniform" in r["series"]]
        fref = min(fok, key=lambda r: r["h"]) if fok else None
        w("## Full scene (500 steps, 2.22 mm): the runs of the full variant that completed\n")
        w("From `%s` (same binary, same harness, run %s UTC). Only these runs of the full grid exist (not "
          "run/completed: %s); together they took %.1f min wall on "
          "this loaded machine (the missing runs would add to that). Errors against the finest of them (`%s`).\n" % (
              FULL_RUNS_PLACEHOLDER, datetime.datetime.fromtimestamp(min(r["t_start"] for r in full),
                                                              datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
              ", ".join("`%s`" % n for n in sorted(set(x["name"] for x in make_runs(
                  "full", args.tol, args.min_size_factor, args.max_size_factor, series=GRID_SERIES)[0]) -
                  set(r["name"] for r in full)))
              or "none", sum(r["wall"] for r in full) / 60, fref["name"] if fref else "–"))
        w("| run | status | steps | cut-backs | N mean | Newton/step | wall [s] | CPU [s] | s/step | Fc [N] | "
          "Ff [N] | Tmax [K] | err Fc | err Ff | err Tmax | non-solve / solve | remeshing / step |")
        w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in full:
            sm = r["summary"]
            e = r["err_full"] = {key: (relative_error(r, fref, key) if r["ok"] else float("nan"))
                                 for key, _, _ in QUANTITIES}
            sol = phase(r, "linear solve")
            tot = sm.get("wall_seconds", r["wall"])
            w("| %s | %s | %s | %s | %s | %s | %.1f | %.1f | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                r["name"], "ok" if r["ok"] else r["status"][:90], r["steps_done"], sm.get("time_step_cut_backs", "–"),
                fmt(r["mean_nodes"], "%.0f"),
                fmt((sm.get("newton_iterations_total") or float("nan")) / (r["steps_done"] or float("nan")), "%.2f"),
                r["wall"], r["cpu"], fmt(r["time_per_step"], "%.3f"),
                fmt(sm.get("steady_cutting_force_mean"), "%.1f"), fmt(sm.get("steady_feed_force_mean"), "%.1f"),
                fmt(sm.get("max_temperature"), "%.0f"),
                fmt(100 * e["steady_cutting_force_mean"], "%.2f%%"), fmt(100 * e["steady_feed_force_mean"], "%.2f%%"),
                fmt(100 * e["max_temperature"], "%.2f%%"),
                fmt((tot - sol) / sol if sol > 0 else float("nan"), "%.2f"),
                fmt(100 * phase(r, "remeshing") / tot if tot else float("nan"), "%.1f%%")))
        fu = [r for r in fok if r is not fref and r["err_full"]["steady_cutting_force_mean"] <= 0.02]
        dflt = max(fu, key=lambda r: r["h"]) if fu else fref
        if dflt is not None:
            w("\nFull scene, target 1: the coarsest completed uniform spacing with a steady cutting-force error "
              "≤ 2%% against `%s` is h = %g mm (`%s`%s): **%.1f s wall, %.1f s CPU for the 500-step scene — "
              "target ≤ 60 s %s.**\n" % (
                  fref["name"], dflt["h"], dflt["name"],
                  ", the reference itself: no coarser run qualifies" if dflt is fref else
                  ", error %.2f%%" % (100 * dflt["err_full"]["steady_cutting_force_mean"]),
                  dflt["wall"], dflt["cpu"], "met" if dflt["wall"] <= 60 else "not met"))
    if replica_res:
        L.extend(replica_section(ensembles, uni, ref))
    if solver_res:
        L.extend(solver_section(solver_res, args))
    w("## Speed targets (from the %s grid above)\n" % variant)
    w("Items 2 and 3 give the value at the target resolution of item 1 and the range over the grid runs, items 4 and 5 the range over the grid runs (not the few-step N-scaling runs, whose values are in their own rows of the phase table).\n")
    # target resolution: the coarsest completed uniform run
    # whose cutting-force error is ≤ 2 %; its feed-force error is reported.
    cand = [r for r in uni if r is not ref and r["err"]["steady_cutting_force_mean"] <= 0.02]
    default = max(cand, key=lambda r: r["h"]) if cand else (ref if ref is not None and ref["ok"] else None)
    if default is not None:
        full_scene = default["steps"] == STEPS_NOMINAL
        if full_scene:
            est, how = default["wall"], "measured: the whole 500-step scene took %.1f s wall (%.1f s CPU)" % (
                default["wall"], default["cpu"])
        else:
            est = default["time_per_step"] * STEPS_NOMINAL
            how = ("estimated from the shortened scene: %.3f s per step × 500 = %.0f s wall (%.0f s CPU)" %
                   (default["time_per_step"], est, default["cpu"] / default["steps_done"] * STEPS_NOMINAL))
        w("1. **≤ 60 s for the full scene at the target resolution — %s.** The coarsest completed uniform "
          "spacing whose steady cutting-force error is ≤ 2%% against the finest run (h = %g mm) is h = %g mm "
          "(`%s`, cutting-force error %.2f%%, feed-force error %.2f%%)%s. At that resolution: %s, against the "
          "target 60 s." % (
              ("met" if est <= 60 else "not met") + ("" if full_scene else " (estimate)"),
              ref["h"], default["h"], default["name"], 100 * default["err"]["steady_cutting_force_mean"],
              100 * default["err"]["steady_feed_force_mean"],
              " — that is the reference itself, so no coarser run qualifies" if default is ref else "", how))
        # The errors against their uncertainty (batch means, Results table).
        w("   Cutting-force errors of the coarser uniform runs, ± 1σ: %s." % ", ".join(
            "h = %g mm: %.2f%% ± %.1f%%" % (r["h"], 100 * r["err"]["steady_cutting_force_mean"],
                                            100 * r["err_sigma"]["steady_cutting_force_mean"])
            for r in sorted(uni, key=lambda r: -r["h"]) if r is not ref and r["ok"]))
        # The same rule within the resolution of the runs: an error that is
        # not larger than 2σ is not distinguishable from 0 here.
        within = [r for r in uni if r is not ref and r["ok"] and
                  r["err"]["steady_cutting_force_mean"] <= max(0.02, 2 * r["err_sigma"]["steady_cutting_force_mean"])]
        if within and default is ref:
            c = max(within, key=lambda r: r["h"])
            w("   Within the uncertainty of the runs (error ≤ 2%% or ≤ 2σ), the coarsest qualifying spacing is "
              "h = %g mm (`%s`, %.2f%% ± %.1f%%), which took %.1f s wall for %d steps." % (
                  c["h"], c["name"], 100 * c["err"]["steady_cutting_force_mean"],
                  100 * c["err_sigma"]["steady_cutting_force_mean"], c["wall"], c["steps_done"]))
        # The spacing of the scene file itself (Geometry/Subdivisions).
        h_prm, refined_prm = None, False
        try:
            with open(args.prm or os.path.join(REPO, "prm", "cut2d.prm")) as f:
                text = f.read()
            m = re.search(r"set\s+Subdivisions\s*=\s*(\d+)\s*,\s*(\d+)", text)
            if m:
                h_prm = BLOCK_X / int(m.group(1))
            refined_prm = re.search(r"set\s+Adaptive refinement\s*=\s*true", text) is not None
        except OSError:
            pass
        dp = [r for r in (tol if refined_prm else uni) if h_prm is not None and abs(r["h"] - h_prm) < 0.05 * h_prm]
        if dp:
            r = dp[0]
            w("   The current `prm/cut2d.prm` (h = %g mm%s, `%s`) took %.1f s wall, %.1f s CPU for %d steps "
              "(%.3f s per step), with errors %.2f%% (Fc) and %.2f%% (Ff)." % (
                  r["h"], ", TOL refinement" if refined_prm else "", r["name"], r["wall"], r["cpu"],
                  r["steps_done"], r["time_per_step"], 100 * r["err"]["steady_cutting_force_mean"],
                  100 * r["err"]["steady_feed_force_mean"]))
        else:
            w("   The resolution of the current `prm/cut2d.prm` was not run in this variant.")
    # Items 2 and 3 at the target resolution of item 1 (the run the speed
    # targets are about), and over the whole grid.
    at_default = default if default is not None and math.isfinite(default.get("non_solve_ratio", float("nan"))) \
        else None

    def verdict(x, limit):
        return "met" if x <= limit else "not met"
    ratios = [r["non_solve_ratio"] for r in gok if math.isfinite(r.get("non_solve_ratio", float("nan")))]
    if ratios:
        w("2. **Non-solve ≤ 50%% of the linear-solve time — %s.** (wall − linear solve) / linear solve "
          "is %s; over the grid runs it is %.2f–%.2f (median %.2f; %s)." % (
              ("%s at the target resolution" % verdict(at_default["non_solve_ratio"], 0.5)) if at_default else
              "no target resolution",
              ("%.2f at the target resolution (`%s`)" % (at_default["non_solve_ratio"], at_default["name"]))
              if at_default else "–",
              min(ratios), max(ratios), sorted(ratios)[len(ratios) // 2],
              "≤ 0.5 in all" if max(ratios) <= 0.5 else "above 0.5 in %s" % ", ".join(
                  "`%s` (%.2f)" % (r["name"], r["non_solve_ratio"]) for r in gok
                  if r.get("non_solve_ratio", 0) > 0.5)))
    fr = [r["remesh_frac"] for r in gok if math.isfinite(r.get("remesh_frac", float("nan")))]
    if fr:
        w("3. **Remeshing ≤ 10%% of the step time — %s.** Remeshing takes %s; over the grid "
          "runs %.1f–%.1f%% (median %.1f%%; %s)." % (
              ("%s at the target resolution" % verdict(at_default["remesh_frac"], 0.10)) if at_default else
              "no target resolution",
              ("%.1f%% of the wall time at the target resolution" % (100 * at_default["remesh_frac"]))
              if at_default else "–",
              100 * min(fr), 100 * max(fr), 100 * sorted(fr)[len(fr) // 2],
              "≤ 10% in all" if max(fr) <= 0.10 else "above 10%% in %s" % ", ".join(
                  "`%s` (%.1f%%)" % (r["name"], 100 * r["remesh_frac"]) for r in gok
                  if r.get("remesh_frac", 0) > 0.10)))
    cw = [r["cpu"] / r["wall"] for r in gok if r["wall"] > 0]
    if cw:
        one = all(r.get("threads") == 1 for r in gok)
        w("4. Both cores: CPU/wall = %.2f–%.2f per run (1.0 = one core busy, 2.0 = both). %s" % (
              min(cw), max(cw), "These runs were limited to one assembly thread (`--threads 1`), so they do not "
              "test the parallel part." if one else
              "No run kept more than one core busy: on this loaded machine the runs did not "
              "even get one full core, and the program shows no parallel speed-up to measure here." if max(cw) < 1.2
              else "Values above 1 show the parallel part (assembly/solver threads)."))
    nps = [(r["summary"].get("newton_iterations_total") or 0) / r["steps_done"] for r in gok if r["steps_done"]]
    if nps:
        w("5. Newton: %.2f–%.2f iterations per step (mean over each run)." % (min(nps), max(nps)))
    if solver_res:
        w("6. Whether a parallel direct solver helps: section \"Parallel direct solver\" above.")
    else:
        w("6. Whether a parallel direct solver helps: not run this time (`--series solvers`).")
    w("\nAllocations in hot loops are not measured by this harness: the ctest `hot_loop_allocations` "
      "asserts them (per-call counts independent of the number of cells and quadrature points).\n")

    # The section that contrib/bench_linear_solvers.py writes stays.
    kept = ""
    if os.path.exists(args.doc):
        old_page = open(args.doc).read()
        if LINEAR_SOLVERS_BEGIN in old_page and LINEAR_SOLVERS_END in old_page:
            kept = old_page[old_page.index(LINEAR_SOLVERS_BEGIN):old_page.index(LINEAR_SOLVERS_END)]
            kept = "\n" + kept + LINEAR_SOLVERS_END + "\n"
    with open(args.doc, "w") as f:
        f.write("\n".join(L) + "\n" + kept)
    print("wrote %s and %s/perf_*" % (args.doc, figdir))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="coarse grid, fewer steps (< 10 min)")
    ap.add_argument("--binary", default=os.path.join(REPO, "build", "pfem_cut"))
    ap.add_argument("--source", default=None, help="git tree of the binary (default: two levels above it)")
    ap.add_argument("--prm", default=None,
                    help="scene (default: prm/cut2d.prm of the binary's source tree, so that scene and "
                         "binary stay consistent while others edit the main tree)")
    ap.add_argument("--outdir", default=None, help="run directories (default /tmp/bench_cut_<variant>)")
    ap.add_argument("--doc", default=os.path.join(REPO, "doc", "performance.md"))
    ap.add_argument("--figdir", default=os.path.join(REPO, "doc", "figures"))
    ap.add_argument("--tol", type=float, default=2e4, help="Refinement tolerance for the TOL runs [W/m]")
    ap.add_argument("--min-size-factor", type=float, default=0.5,
                    help="Minimum element size = this × h for the TOL runs")
    ap.add_argument("--max-size-factor", type=float, default=2.0,
                    help="Maximum element size (coarsening limit) = this × h for the TOL runs")
    ap.add_argument("--reuse", action="store_true", help="do not rerun runs whose outputs exist")
    ap.add_argument("--no-run", action="store_true",
                    help="render from the existing run directories only, leave missing runs out")
    ap.add_argument("--full-dir", default=None,
                    help="also tabulate the completed runs of the full variant found in this directory")
    ap.add_argument("--series", default=",".join(SERIES),
                    help="comma-separated series to run and render (default: all of %s)" % ",".join(SERIES))
    ap.add_argument("--solvers", action="store_true",
                    help="only the solvers series (same as --series solvers): every variant of the linear "
                         "solve (UMFPACK/MUMPS, serial/pthread OpenBLAS, threads) on the series' scenes")
    ap.add_argument("--solver-repeats", type=int, default=SOLVER_REPEATS,
                    help="runs per variant and scene in the solvers series, variants alternating (default %d)" %
                         SOLVER_REPEATS)
    ap.add_argument("--threads", type=int, default=None,
                    help="Solver/Threads of every run (default: not set, i.e. the program's 0 = all cores)")
    ap.add_argument("--steps-override", type=int, default=None, help=argparse.SUPPRESS)  # testing only
    ap.add_argument("--list", action="store_true", help="print every run of the grid with its command line and exit")
    args = ap.parse_args()
    if args.solvers:
        args.series = "solvers"
    args.series_list = [x.strip() for x in args.series.split(",") if x.strip()]
    bad = [x for x in args.series_list if x not in SERIES]
    if bad:
        sys.exit("unknown series %s (known: %s)" % (", ".join(bad), ", ".join(SERIES)))
    variant = "quick" if args.quick else "full"
    if args.outdir is None:
        args.outdir = "/tmp/bench_cut_" + variant
    args.binary = os.path.abspath(args.binary)
    # the binary's source tree: the page prints the binary and scene relative to it
    args.tree = args.source or os.path.dirname(os.path.dirname(args.binary))
    if args.prm is None:
        src = args.tree
        args.prm = os.path.join(src, "prm", "cut2d.prm")
        if not os.path.exists(args.prm):
            args.prm = os.path.join(REPO, "prm", "cut2d.prm")
    runs, steps = make_runs(variant, args.tol, args.min_size_factor, args.max_size_factor,
                            series=args.series_list, steps_override=args.steps_override,
                            solver_repeats=args.solver_repeats)
    args.solver_probe = None
    if "solvers" in args.series_list and os.access(args.binary, os.X_OK):
        # which BLAS each variant really loads; variants that cannot run here
        # (no pthread OpenBLAS) are left out and reported as not available
        args.solver_probe = probe_solver_variants(args.binary)
        for key, d in args.solver_probe.items():
            if not key.startswith("_"):
                print("  solver variant %-17s libblas.so.3 -> %s%s" % (
                    key, d["blas_loaded"], "" if d["available"] else "  NOT AVAILABLE: " + d["reason"]), flush=True)
        runs = [r for r in runs if "solvers" not in r["series"] or args.solver_probe[r["solver_variant"]]["available"]]
    if args.list:
        print("%s variant: %d runs, binary %s, scene %s, run directories under %s" % (
            variant, len(runs), args.binary, args.prm, args.outdir))
        for r in runs:
            extra = (", N = %d particles (target %s)" % ((r["nx"] + 1) * (r["ny"] + 1), n_tag(r["n_target"]))
                     if "scaling" in r["series"] else ", h = %g mm" % r["h"])
            if "solvers" in r["series"]:
                extra = ", %s; %s" % (r["scene_label"], r["variant_label"])
            print("%s  [%s]  %d steps, Δt = %.3g s%s" % (r["name"], "+".join(r["series"]), r["steps"], r["dt"],
                                                        extra))
            print("    " + " ".join("%s=%s" % kv for kv in (r.get("env") or {}).items()) +
                  (" " if r.get("env") else "") + " ".join(("'%s'" % a) if " " in a else a for a in
                                   build_cmd(args.binary, args.prm, r, os.path.join(args.outdir, r["name"]),
                                             args.threads)))
        return 0
    if not os.access(args.binary, os.X_OK):
        sys.exit("no executable %s" % args.binary)
    os.makedirs(args.outdir, exist_ok=True)
    started = datetime.datetime.now(datetime.timezone.utc)
    print("%s variant, %d runs, binary %s, outputs in %s" % (variant, len(runs), args.binary, args.outdir),
          flush=True)
    if args.no_run:
        missing = [r["name"] for r in runs
                   if not os.path.exists(os.path.join(args.outdir, r["name"], "bench_meta.json"))]
        if missing:
            print("not run (left out): " + ", ".join(missing))
        runs = [r for r in runs if r["name"] not in missing]
        args.reuse = True
    results = [run_one(args.binary, args.prm, r, args.outdir, args.reuse, args.threads) for r in runs]
    finished = datetime.datetime.now(datetime.timezone.utc)
    if results:  # the span of the runs themselves (also when they are reused)
        utc = datetime.timezone.utc
        started = datetime.datetime.fromtimestamp(min(r["t_start"] for r in results), utc)
        finished = datetime.datetime.fromtimestamp(max(r["t_end"] for r in results), utc)
    write_outputs(results, args, steps, started, finished)
    return 0


if __name__ == "__main__":
    sys.exit(main())
