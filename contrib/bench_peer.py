#!/usr/bin/python3
"""pfem_cut side by side with the SPH cutting code mfree_iwf-ul-cut-refine.

The peer (ETH Zürich IWF, Afrasiabi et al. 2019, Int. J. Mech. Sci.,
doi:10.1016/j.ijmecsci.2019.06.045; GPLv3, github.com/iwf-inspire/
mfree_iwf-ul-cut-refine) is the open code a researcher would run instead on
a CPU. Its model 1 (Ti6Al4V, 2.0 x 0.3 mm, 6231 particles at 10 µm, 500
m/min, explicit, Δt = 7.0e-10 s) is prm/ti64_peer.prm here. This script

  1. copies the peer's sources (src/ and the Release/ makefiles, never its
     objects) from --peer-source into a work directory, applies the three
     build fixes (#include <vector> in src/adaptivity.h, the profiling flag
     -p removed from the Release makefiles), sets the end time in the main
     program to travel / vc (the peer reads no end time at run time: its
     t_final is set in the scene function, 1 mm / vc, and the main program
     is where one line overrides it), and builds `make -C Release all`
     (the explicit target matters: once the .d files exist, make's default
     target is the first of them);
  2. runs the peer (`refine_paper -m 1` in its own run directory) and then
     pfem_cut on prm/ti64_peer.prm with Time/Number of steps for the same
     travel, one after the other;
  3. records wall and CPU time (the child's own rusage), /proc/loadavg
     before and after each run, particles (mean and final), the steady
     cutting and feed forces per mm of width over a window of tool travel,
     chip thickness, maximum temperature, and writes a markdown section.

It never downloads anything: without the peer's tree or a tool it needs it
says what is missing and exits with status 2.

Forces. The peer logs, at 150 instants of a run, the sum over particles of
the contact and friction forces on the workpiece (results/cutting_forces:
time, fx, fy), in N per m of width (its 2D masses are per unit thickness);
Fc = fx / 1000 and Ff = -fy / 1000 in N/mm (its tool moves in +x and cuts
below the top). pfem_cut's forces.csv is for Physics/Thickness [m]:
divided by the thickness in mm it is in N/mm.

Chip thickness, the same measure on both codes: the points (particles,
nodes) above the top surface + feed/2, in rows 10 µm high; in each row the
cluster of points (gaps <= 4 spacings) nearest to the rake face; its width
normal to the rake face (plus one spacing for particles, whose mass fills a
spacing around each; nodes lie on the surface); the median over
the lower half of the rows (the chip formed last). Exact for a chip that
rises along the 0° rake face with a parallel back, larger by 1/cos of the
lean otherwise. pfem_cut's own boundary measure (summary.json) is reported
too.

    /usr/bin/python3 contrib/bench_peer.py --peer-source /path/to/mfree_iwf-ul-cut-refine
    /usr/bin/python3 contrib/bench_peer.py --peer-source SRC --travel 2e-6 \\
        --window 0 2e-6 --markdown smoke.md                   # a smoke test: seconds
    /usr/bin/python3 contrib/bench_peer.py --skip-peer --set Solver/Threads=2
    /usr/bin/python3 contrib/bench_peer.py --peer-source SRC --work-dir DIR --keep --json out.json
"""

import argparse
import glob
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The peer's model 1 scene (src/benchmarks/test_cuttings.cpp,
# cutting_ref_single_resol): cutting speed, top of the block, feed, particle
# spacing, the rake face's x at t = 0 (tl.x + length of the tool polygon).
PEER_VC = 500.0 / 60.0
PEER_TOP = 0.6e-3
PEER_FEED = 1e-4
PEER_SPACING = 1e-5
PEER_RAKE_X0 = (-0.000410 - PEER_SPACING) + (-0.000086824 + 0.000500000)
PEER_TIME_LINE = "simulation_time *time = &simulation_time::getInstance();"


class Missing(Exception):
    """A prerequisite is absent: the message says which; exit status 2."""


# --------------------------------------------------------------- processes

def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def timed_run(cmd, cwd, log_path, nice):
    """Runs cmd with stdout+stderr to log_path; returns wall, CPU (the
    child's own user + sys from wait4), exit status and the load before and
    after."""
    before = loadavg()
    start = time.monotonic()
    with open(log_path, "w") as log:
        child = subprocess.Popen(cmd, cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                                 preexec_fn=(lambda: os.nice(nice)) if nice else None)
        _, status, usage = os.wait4(child.pid, 0)
    wall = time.monotonic() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    return {"wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime,
            "exit_status": child.returncode, "load_before": before, "load_after": loadavg(),
            "command": " ".join(cmd)}


# -------------------------------------------------------------- the peer

def check_peer_source(src):
    needed = ["src/refine_cut_main.cpp", "src/adaptivity.h", "src/benchmarks/test_cuttings.cpp",
              "Release/makefile", "Release/src/subdir.mk", "Release/src/benchmarks/subdir.mk"]
    if src is None:
        raise Missing("--peer-source PATH is required (or --skip-peer): the peer's source tree, "
                      "a checkout of github.com/iwf-inspire/mfree_iwf-ul-cut-refine; this script "
                      "does not download it")
    absent = [p for p in needed if not os.path.isfile(os.path.join(src, p))]
    if absent:
        raise Missing("the peer's source tree is not at %s (missing: %s); this script does not "
                      "download it: clone github.com/iwf-inspire/mfree_iwf-ul-cut-refine there"
                      % (src, ", ".join(absent)))
    for tool in ("g++", "make"):
        if shutil.which(tool) is None:
            raise Missing("%s is not installed (needed to build the peer)" % tool)
    probe = subprocess.run(["g++", "-fsyntax-only", "-x", "c++", "-"], input="#include <glm/glm.hpp>\n",
                           capture_output=True, text=True)
    if probe.returncode != 0:
        raise Missing("g++ finds no GLM headers (glm/glm.hpp): apt-get install libglm-dev")


def copy_peer_sources(src, dst):
    """src/ and the Release makefiles only: objects of another build (maybe
    with -p) must not be linked into this one."""
    shutil.copytree(os.path.join(src, "src"), os.path.join(dst, "src"))
    for mk in ("makefile", "sources.mk", "objects.mk", "src/subdir.mk", "src/benchmarks/subdir.mk"):
        path = os.path.join(src, "Release", mk)
        if os.path.isfile(path):
            os.makedirs(os.path.dirname(os.path.join(dst, "Release", mk)), exist_ok=True)
            shutil.copy2(path, os.path.join(dst, "Release", mk))


def edit_file(path, edit):
    with open(path) as f:
        text = f.read()
    new = edit(text)
    with open(path, "w") as f:
        f.write(new)
    return new != text


def patch_peer(tree, t_final):
    """The three build fixes (idempotent) and the end time in main."""
    edit_file(os.path.join(tree, "src/adaptivity.h"),
              lambda t: t if "#include <vector>" in t else t.replace(
                  "#include <glm/glm.hpp>", "#include <vector>\n#include <glm/glm.hpp>", 1))
    for mk in ("Release/makefile", "Release/src/subdir.mk", "Release/src/benchmarks/subdir.mk"):
        edit_file(os.path.join(tree, mk), lambda t: re.sub(r"(?<=\s)-p(?=\s)", "", t))
    main = os.path.join(tree, "src/refine_cut_main.cpp")
    with open(main) as f:
        text = f.read()
    if text.count(PEER_TIME_LINE) != 1:
        raise Missing("unexpected peer sources: %s does not contain the line '%s' exactly once"
                      % (main, PEER_TIME_LINE))
    text = text.replace(PEER_TIME_LINE, PEER_TIME_LINE +
                        "\n\ttime->set_t_final(%.17g); // contrib/bench_peer.py: travel / vc" % t_final)
    with open(main, "w") as f:
        f.write(text)


def build_peer(tree, nice):
    log = os.path.join(tree, "build.log")
    run = timed_run(["make", "-C", "Release", "all"], tree, log, nice)
    binary = os.path.join(tree, "Release", "refine_paper")
    if run["exit_status"] != 0 or not os.path.isfile(binary):
        with open(log) as f:
            tail = f.read()[-3000:]
        if "glm" in tail and "No such file" in tail:
            raise Missing("GLM headers are missing: apt-get install libglm-dev")
        sys.exit("the peer's build failed (%s); its last lines:\n%s" % (log, tail))
    return binary, run["wall_s"]


def read_peer_forces(run_dir):
    """(time, Fc, Ff) in s and N/mm from results/cutting_forces."""
    rows = []
    with open(os.path.join(run_dir, "results", "cutting_forces")) as f:
        for line in f:
            parts = line.split()
            if len(parts) == 3:
                t, fx, fy = map(float, parts)
                rows.append((t, fx / 1000.0, -fy / 1000.0))
    return rows


def read_vtk_frame(path, want_fields):
    """Point coordinates and the named scalar fields of one legacy VTK file
    of the peer (vtk_writer.cpp: POINTS, then SCALARS blocks)."""
    with open(path) as f:
        lines = f.read().split("\n")
    n = int(lines[5].split()[1])
    points = [tuple(map(float, lines[6 + k].split()[:2])) for k in range(n)]
    fields = {}
    for k, line in enumerate(lines):
        if line.startswith("SCALARS ") and line.split()[1] in want_fields:
            fields[line.split()[1]] = [float(v) for v in lines[k + 2:k + 2 + n]]
    return points, fields


def peer_frames(run_dir):
    """Particle count and maximum temperature of every VTK frame, and the
    particles of the last one."""
    counts, t_max, points = [], float("nan"), []
    for path in sorted(glob.glob(os.path.join(run_dir, "results", "out_*.vtk"))):
        points, fields = read_vtk_frame(path, {"temperature"})
        counts.append(len(points))
        t_max = max(fields["temperature"] + ([] if math.isnan(t_max) else [t_max]))
    return counts, t_max, points


def peer_results(run_dir, stdout_path, t_final):
    forces = read_peer_forces(run_dir)
    counts, t_max, points = peer_frames(run_dir)
    chip = float("nan")
    if points and forces:
        rake_x = PEER_RAKE_X0 + PEER_VC * forces[-1][0]
        across = [(x - rake_x, y) for x, y in points]
        chip = chip_thickness(across, PEER_TOP, PEER_FEED, PEER_SPACING, PEER_SPACING)
    with open(stdout_path) as f:
        out = f.read()
    dt = re.search(r"dt ([0-9.eE+-]+), num_part", out)
    runtime = re.search(r"Runtime: ([0-9.]+)", out)
    return {"forces": [(t * PEER_VC, fc, ff) for t, fc, ff in forces],
            "particles_mean": statistics.mean(counts) if counts else float("nan"),
            "particles_final": counts[-1] if counts else float("nan"),
            "max_temperature": t_max, "chip_thickness": chip,
            "dt": float(dt.group(1)) if dt else float("nan"),
            # The loop runs while time <= t_final (simulation_time::finished).
            "steps": int(t_final / float(dt.group(1))) + 1 if dt else 0,
            "loop_seconds": float(runtime.group(1)) if runtime else float("nan"),
            "frames": len(counts)}


def run_peer(args, work):
    check_peer_source(args.peer_source)
    tree = os.path.join(work, "peer_src")
    if os.path.exists(tree):
        shutil.rmtree(tree)
    copy_peer_sources(args.peer_source, tree)
    t_final = args.travel / PEER_VC
    patch_peer(tree, t_final)
    binary, build_s = build_peer(tree, args.nice)
    run_dir = os.path.join(work, "peer_run")
    if os.path.exists(run_dir):
        shutil.rmtree(run_dir)
    os.makedirs(os.path.join(run_dir, "results"))
    stdout_path = os.path.join(run_dir, "stdout.txt")
    run = timed_run([binary, "-m", "1"], run_dir, stdout_path, args.nice)
    if run["exit_status"] != 0:
        sys.exit("the peer stopped with status %d (%s)" % (run["exit_status"], stdout_path))
    result = peer_results(run_dir, stdout_path, t_final)
    result.update(run)
    result.update({"build_s": build_s, "t_final": t_final, "run_dir": run_dir})
    return result


# ----------------------------------------------------------------- pfem_cut

def read_prm(path, sets):
    """{'Section/Sub/Name': value} of a deal.II parameter file, with the
    --set overrides ('Section/Name=value') applied."""
    values, stack = {}, []
    with open(path) as f:
        for raw in f:
            line = raw.split("#", 1)[0].strip()
            if line.startswith("subsection "):
                stack.append(line[len("subsection "):].strip())
            elif line == "end" and stack:
                stack.pop()
            elif line.startswith("set ") and "=" in line:
                name, value = line[4:].split("=", 1)
                values["/".join(stack + [name.strip()])] = value.strip()
    for s in sets:
        name, value = s.split("=", 1)
        values[name.strip()] = value.strip()
    return values


def floats(text):
    return [float(v) for v in text.replace(",", " ").split()]


def pfem_scene(prm):
    """Travel per step, top, feed, spacing and the rake face's x at t = 0
    of the box scene in the parameter file."""
    v = floats(prm.get("Tool/Velocity", "-3.3333, 0"))
    tip = floats(prm["Tool/Tip position"])
    top = floats(prm["Geometry/Upper corner"])[1]
    lower = floats(prm.get("Geometry/Lower corner", "0, 0"))[1]
    ny = floats(prm["Geometry/Subdivisions"])[1]
    return {"travel_per_step": float(prm["Time/Time step"]) * math.hypot(*v[:2]),
            "thickness_mm": float(prm.get("Physics/Thickness", "1e-3")) * 1e3,
            "top": top, "feed": top - tip[1], "spacing": (top - lower) / ny,
            "front_x0": tip[0] - float(prm["Tool/Edge radius"])}


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        return [dict(zip(header, map(float, line.split(",")))) for line in f if line.strip()]


def pfem_results(out_dir, scene):
    rows = read_csv(os.path.join(out_dir, "forces.csv"))
    with open(os.path.join(out_dir, "summary.json")) as f:
        summary = json.load(f)
    per_mm = scene["thickness_mm"]
    forces = [(r["tool_displacement"], r["cutting_force"] / per_mm, r["feed_force"] / per_mm) for r in rows]
    chip = float("nan")
    snapshots = sorted(glob.glob(os.path.join(out_dir, "nodes-*.csv")))
    if snapshots and rows:
        front = scene["front_x0"] - rows[-1]["tool_displacement"]
        across = [(front - n["x"], n["y"]) for n in read_csv(snapshots[-1])]
        chip = chip_thickness(across, scene["top"], scene["feed"], scene["spacing"], 0.0)
    nodes = [int(r["n_nodes"]) for r in rows]
    own_chip = summary.get("chip_thickness")
    return {"forces": forces, "particles_mean": statistics.mean(nodes) if nodes else float("nan"),
            "particles_final": nodes[-1] if nodes else float("nan"),
            "max_temperature": summary.get("max_temperature", float("nan")),
            "chip_thickness": chip,
            "chip_thickness_own": own_chip if own_chip is not None else float("nan"),
            "steps": summary.get("steps", 0), "status": summary.get("status", "?"),
            "cut_backs": summary.get("time_step_cut_backs"),
            "newton_iterations": summary.get("newton_iterations_total"),
            "wall_seconds_own": summary.get("wall_seconds")}


def check_pfem(args):
    for path, what in ((args.pfem_binary, "pfem_cut binary (--pfem-binary; build it: cmake --build "
                        "build --target pfem_cut)"), (args.prm, "parameter file (--prm)")):
        if not os.path.isfile(path):
            raise Missing("the %s is not at %s" % (what, os.path.abspath(path)))


def run_pfem(args, work):
    binary = os.path.abspath(args.pfem_binary)
    prm_path = os.path.abspath(args.prm)
    scene = pfem_scene(read_prm(prm_path, args.set))
    steps = max(1, int(round(args.travel / scene["travel_per_step"])))
    out_dir = os.path.join(work, "pfem_run")
    if os.path.exists(out_dir):
        shutil.rmtree(out_dir)
    sets = ["Time/Number of steps=%d" % steps, "Output/Output directory=%s" % out_dir,
            "Output/Quiet=true"] + list(args.set)
    cmd = [binary, prm_path] + [a for s in sets for a in ("--set", s)]
    os.makedirs(out_dir)
    run = timed_run(cmd, REPO, os.path.join(work, "pfem_stdout.txt"), args.nice)
    if not os.path.isfile(os.path.join(out_dir, "summary.json")):
        sys.exit("pfem_cut wrote no summary.json (status %d, %s)"
                 % (run["exit_status"], os.path.join(work, "pfem_stdout.txt")))
    result = pfem_results(out_dir, scene)
    result.update(run)
    result.update({"requested_steps": steps, "run_dir": out_dir})
    return result


# --------------------------------------------------------------- measures

def chip_thickness(across, top, feed, spacing, pad):
    """The row-width measure of the module docstring. across: (distance
    from the rake face into the material, y) per point."""
    base, row_h = top + 0.5 * feed, 1e-5
    rows = {}
    for d, y in across:
        if y > base and -spacing <= d <= 5 * feed:
            rows.setdefault(int((y - base) // row_h), []).append(d)
    widths = []
    for k in sorted(rows):
        ds = sorted(rows[k])
        end = ds[0]
        for d in ds[1:]:
            if d - end > 4 * max(spacing, 1e-6):
                break
            end = d
        widths.append(max(end, 0.0) - max(ds[0], 0.0) + pad)
    lower = widths[:max(1, len(widths) // 2)] if len(widths) >= 3 else []
    return statistics.median(lower) if lower else float("nan")


def steady(forces, window):
    """Mean Fc and Ff over the samples in the travel window (1 nm of slack:
    pfem_cut's travel is a sum of steps, 6.9999997 µm after 7 of 1 µm)."""
    inside = [(fc, ff) for s, fc, ff in forces if window[0] - 1e-9 <= s <= window[1] + 1e-9]
    if not inside:
        return float("nan"), float("nan"), 0
    return (statistics.mean(fc for fc, _ in inside), statistics.mean(ff for _, ff in inside),
            len(inside))


# ----------------------------------------------------------------- report

def fmt(value, digits=1):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "n/a"
    return "%.*f" % (digits, value) if isinstance(value, float) else str(value)


def ratio(a, b, digits=1):
    try:
        return fmt(a / b, digits) if b and not math.isnan(a / b) else "n/a"
    except (TypeError, ZeroDivisionError):
        return "n/a"


def machine():
    model = "?"
    if os.path.isfile("/proc/cpuinfo"):
        with open("/proc/cpuinfo") as f:
            found = re.search(r"model name\s*:\s*(.*)", f.read())
            model = found.group(1).strip() if found else model
    return "%s, %d logical CPUs" % (model, os.cpu_count() or 0)


def table_rows(peer, pfem, travel_mm, window):
    """(label, peer cell, pfem_cut cell, peer/pfem_cut ratio) per row."""
    p, q = peer or {}, pfem or {}
    fc_p, ff_p, n_p = steady(p.get("forces", []), window)
    fc_q, ff_q, n_q = steady(q.get("forces", []), window)
    per_mm_p = p["wall_s"] / travel_mm if p else float("nan")
    per_mm_q = q["wall_s"] / travel_mm if q else float("nan")
    step_p = p["wall_s"] / p["steps"] if p.get("steps") else float("nan")
    step_q = q["wall_s"] / q["steps"] if q.get("steps") else float("nan")
    return [
        ("wall time [s]", fmt(p.get("wall_s")), fmt(q.get("wall_s")), ratio(p.get("wall_s"), q.get("wall_s"))),
        ("**wall time per mm of cut [s/mm]**", fmt(per_mm_p, 0), fmt(per_mm_q, 0), ratio(per_mm_p, per_mm_q)),
        ("CPU time, user + sys [s]", fmt(p.get("cpu_s")), fmt(q.get("cpu_s")), ratio(p.get("cpu_s"), q.get("cpu_s"))),
        ("time steps (accepted)", fmt(p.get("steps")), fmt(q.get("steps")), ratio(p.get("steps"), q.get("steps"), 0)),
        ("wall time per step [ms]", fmt(1e3 * step_p, 2), fmt(1e3 * step_q, 0), ""),
        ("particles / nodes, mean", fmt(p.get("particles_mean"), 0), fmt(q.get("particles_mean"), 0), ""),
        ("particles / nodes, final", fmt(p.get("particles_final")), fmt(q.get("particles_final")), ""),
        ("steady Fc [N/mm] (samples)", "%s (%d)" % (fmt(fc_p), n_p), "%s (%d)" % (fmt(fc_q), n_q), ratio(fc_p, fc_q, 2)),
        ("steady Ff [N/mm] (samples)", "%s (%d)" % (fmt(ff_p), n_p), "%s (%d)" % (fmt(ff_q), n_q), ratio(ff_p, ff_q, 2)),
        ("chip thickness, row-width measure [µm]", fmt(1e6 * p.get("chip_thickness", float("nan")), 0),
         fmt(1e6 * q.get("chip_thickness", float("nan")), 0), ""),
        ("chip thickness, pfem_cut's summary.json [µm]", "", fmt(1e6 * q.get("chip_thickness_own", float("nan")), 0), ""),
        ("max temperature [K]", fmt(p.get("max_temperature"), 0), fmt(q.get("max_temperature"), 0), ""),
        ("load average before → after", "%s → %s" % (p.get("load_before", "-"), p.get("load_after", "-")),
         "%s → %s" % (q.get("load_before", "-"), q.get("load_after", "-")), ""),
    ]


def portable(command, work):
    """A command line as the page shows it: paths in the repository relative
    to its root, paths in the work directory under WORK/ (no machine's paths)."""
    return command.replace(work + os.sep, "WORK/").replace(REPO + os.sep, "")


def markdown(args, peer, pfem, work):
    travel_mm = args.travel * 1e3
    lines = ["## pfem_cut and mfree_iwf-ul-cut-refine side by side: %.4g mm of travel" % travel_mm, "",
             "Made by `contrib/bench_peer.py` on %s (%s), %s UTC. Steady window: %.4g–%.4g µm of tool travel."
             % (os.uname().nodename, machine(), time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
                args.window[0] * 1e6, args.window[1] * 1e6), "",
             "| | mfree_iwf-ul-cut-refine (SPH, explicit) | pfem_cut (PFEM, implicit) | ratio peer / pfem_cut |",
             "|---|---|---|---|"]
    lines += ["| %s | %s | %s | %s |" % row for row in table_rows(peer, pfem, travel_mm, args.window)]
    lines.append("")
    if peer:
        lines.append("Peer: model 1, Δt = %s s, %d VTK frames, its own loop time %s s (the wall time above "
                     "includes its start-up and output); build %.0f s (not counted). `%s`."
                     % ("%.4g" % peer["dt"], peer["frames"], fmt(peer["loop_seconds"]),
                        peer["build_s"], portable(peer["command"], work)))
    if pfem:
        lines.append("pfem_cut: status %s, %d steps (%d requested), %s Δt cut-backs, %s Newton iterations; "
                     "`%s`." % (pfem["status"], pfem["steps"], pfem["requested_steps"], pfem["cut_backs"],
                                pfem["newton_iterations"], portable(pfem["command"], work)))
    lines.append("")
    return "\n".join(lines)


def plot(path, peer, pfem):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot", file=sys.stderr)
        return
    fig, ax = plt.subplots(figsize=(7, 4))
    for result, name, style in ((peer, "mfree_iwf-ul-cut-refine", "-"), (pfem, "pfem_cut", "--")):
        if result and result["forces"]:
            s = [1e6 * f[0] for f in result["forces"]]
            ax.plot(s, [f[1] for f in result["forces"]], style, label=name + " Fc")
            ax.plot(s, [f[2] for f in result["forces"]], style, label=name + " Ff")
    ax.set_xlabel("tool travel [µm]")
    ax.set_ylabel("force [N/mm]")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)


# ------------------------------------------------------------------- main

def parse_args():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--peer-source", help="the peer's source tree (never downloaded)")
    ap.add_argument("--travel", type=float, default=0.15e-3, help="tool travel [m] (default 0.15e-3)")
    ap.add_argument("--window", type=float, nargs=2, default=[110e-6, 150e-6], metavar=("FROM", "TO"),
                    help="steady window of tool travel [m] (default 110e-6 150e-6)")
    ap.add_argument("--pfem-binary", default=os.path.join(REPO, "build", "pfem_cut"))
    ap.add_argument("--prm", default=os.path.join(REPO, "prm", "ti64_peer.prm"))
    ap.add_argument("--set", action="append", default=[], metavar="Section/Name=value",
                    help="an override passed to pfem_cut (repeatable)")
    ap.add_argument("--skip-peer", action="store_true")
    ap.add_argument("--skip-pfem", action="store_true")
    ap.add_argument("--work-dir", help="where the peer is built and both run (default: a temporary "
                    "directory, removed at the end unless --keep)")
    ap.add_argument("--keep", action="store_true", help="keep the temporary work directory")
    ap.add_argument("--nice", type=int, default=0, help="niceness added to both runs")
    ap.add_argument("--markdown", help="write the section here instead of stdout")
    ap.add_argument("--json", help="also write the raw results (force histories included)")
    ap.add_argument("--plot", help="also plot the force histories (PNG; needs matplotlib)")
    return ap.parse_args()


def main():
    args = parse_args()
    work = os.path.abspath(args.work_dir) if args.work_dir else tempfile.mkdtemp(prefix="bench_peer_")
    os.makedirs(work, exist_ok=True)
    peer = pfem = None
    try:
        if not args.skip_pfem:
            check_pfem(args)
        if not args.skip_peer:
            check_peer_source(args.peer_source)
            peer = run_peer(args, work)
        if not args.skip_pfem:
            pfem = run_pfem(args, work)
    except Missing as missing:
        print("bench_peer.py: %s" % missing, file=sys.stderr)
        return 2
    finally:
        if not args.work_dir and not args.keep:
            shutil.rmtree(work, ignore_errors=True)
    text = markdown(args, peer, pfem, work)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)
    else:
        print(text)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"peer": peer, "pfem_cut": pfem, "travel": args.travel, "window": args.window}, f, indent=1)
    if args.plot:
        plot(args.plot, peer, pfem)
    return 0


if __name__ == "__main__":
    sys.exit(main())
