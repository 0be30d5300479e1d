"""What one run of the ensemble did, read from its folder.

Sources: run.json (written by the harness: exit code, timeout, wall and CPU
time), summary.json, statistics.csv, forces.csv, log.txt, parameters.prm
and the first and last nodes/cells CSV snapshots.  Every reader tolerates a
missing or truncated file (a crashed or killed run): the quantity is then
None and the page prints "–".
"""

import csv
import glob
import json
import math
import os
import re
import statistics

DEFAULT_T_MELT = 1793.0  # K, the default of Johnson-Cook's Tmelt


def read_json(path):
    """A JSON file, or None.  summary.json's status line carries the
    failure message verbatim; if a quote in it breaks the JSON, the numbers
    are read one by one."""
    try:
        with open(path) as f:
            text = f.read()
    except OSError:
        return None
    try:
        return json.loads(text)
    except ValueError:
        data = {k: float(v) for k, v in re.findall(r'"(\w+)":\s*(-?[0-9.eE+-]+|nan|inf)', text)}
        m = re.search(r'"status":\s*"(.*)",\s*$', text, re.M)
        if m:
            data["status"] = m.group(1)
        return data or None


def read_rows(path):
    try:
        with open(path, newline="") as f:
            return [row for row in csv.DictReader(f)]
    except (OSError, csv.Error):
        return []


def column(rows, name):
    values = []
    for row in rows:
        try:
            values.append(float(row[name]))
        except (KeyError, TypeError, ValueError):
            pass
    return values


def read_prm(path):
    """'Section/Sub/Name' -> value of a .prm file (parameters.prm as written)."""
    values, stack = {}, []
    try:
        with open(path) as f:
            lines = f.readlines()
    except OSError:
        return values
    for line in lines:
        line = line.split("#", 1)[0].strip()
        if line.startswith("subsection "):
            stack.append(line[len("subsection "):].strip())
        elif line == "end" and stack:
            stack.pop()
        elif line.startswith("set ") and "=" in line:
            key, value = line[4:].split("=", 1)
            values["/".join(stack + [key.strip()])] = value.strip()
    return values


def prm_float(prm, key, default):
    try:
        return float(prm[key])
    except (KeyError, ValueError):
        return default


def snapshot_measures(folder, number, bulk_modulus=None):
    """(measure, elastic change) of snapshot `number`, from one read of its
    nodes/cells CSV files.  measure: the total area (2D) or volume (3D)
    [m^2, m^3].  elastic change: sum over the cells of |K| p_K / bulk
    modulus over sum |K|, with p_K the mean of the vertices' Kirchhoff
    pressure (tension positive).  Plastic flow is isochoric, so J - 1 = p/K
    to first order is all of the volume change that the solution itself
    makes; the rest of a drift is the remeshes' and the discretization's.
    None where unknown (no bulk modulus, no pressure column)."""
    nodes = read_rows(os.path.join(folder, "nodes-%s.csv" % number))
    cells = read_rows(os.path.join(folder, "cells-%s.csv" % number))
    if not nodes or not cells:
        return None, None
    dim = 3 if "z" in nodes[0] else 2
    try:
        x = [[float(n[c]) for c in ("x", "y", "z")[:dim]] for n in nodes]
        cell_vertices = [[int(cell["v%d" % i]) for i in range(dim + 1)] for cell in cells]
        measures = [abs(simplex_measure([x[i] for i in v])) for v in cell_vertices]
    except (KeyError, ValueError, IndexError):
        return None, None
    total = sum(measures)
    try:
        p = [float(n["pressure"]) for n in nodes]
        weighted = sum(m * sum(p[i] for i in v) / (dim + 1) for m, v in zip(measures, cell_vertices))
        elastic = weighted / bulk_modulus / total if bulk_modulus and total > 0 else None
    except (KeyError, ValueError):
        elastic = None
    return total, elastic


def simplex_measure(p):
    e = [[p[i][d] - p[0][d] for d in range(len(p[0]))] for i in range(1, len(p))]
    if len(e) == 2:
        return 0.5 * (e[0][0] * e[1][1] - e[0][1] * e[1][0])
    cross = (e[1][1] * e[2][2] - e[1][2] * e[2][1], e[1][2] * e[2][0] - e[1][0] * e[2][2],
             e[1][0] * e[2][1] - e[1][1] * e[2][0])
    return sum(e[0][d] * cross[d] for d in range(3)) / 6.0


def measure_drift(folder, bulk_modulus):
    """(first, last, last/first - 1, elastic change of the last) of the total
    area/volume over the snapshots; the last snapshot of a failed Newton
    step is its last converged state.  None where a snapshot is missing."""
    numbers = sorted(os.path.basename(p)[6:11] for p in glob.glob(os.path.join(folder, "cells-[0-9]*.csv")))
    if len(numbers) < 2:
        return None, None, None, None
    first = snapshot_measures(folder, numbers[0])[0]
    last, elastic = snapshot_measures(folder, numbers[-1], bulk_modulus)
    if not first or last is None:
        return first, last, None, elastic
    return first, last, last / first - 1.0, elastic


def failure_line(summary, log_text, stderr_text):
    """Why the run stopped: the summary's status, else the log's ERROR line,
    else the last line of stderr (an exception or a signal)."""
    status = (summary or {}).get("status", "")
    if isinstance(status, str) and status.startswith("failed"):
        return status[len("failed: "):] if status.startswith("failed: ") else status
    errors = [l[len("ERROR: "):] for l in log_text.splitlines() if l.startswith("ERROR: ")]
    if errors:
        return errors[-1]
    lines = [l.strip() for l in stderr_text.splitlines() if l.strip() and not set(l.strip()) <= set("-=")]
    return " ".join(lines[-3:])[:400] if lines else ""


def failure_kind(line, status):
    """A short class of the failure for the page's counts."""
    if status == "completed":
        return ""
    if status in ("timeout", "not run"):
        return status
    rules = [("body was lost", "remesh: body lost"), ("area/volume changed", "remesh: area change"),
             ("remeshing failed", "remesh: other"), ("heat equation", "heat equation"),
             ("inverted", "minimum dt: inverted element"), ("Newton did not converge", "minimum dt: Newton"),
             ("the minimum", "minimum dt: other"), ("xception", "exception"), ("Signal", "signal")]
    for needle, kind in rules:
        if needle in line:
            return kind
    return "crash" if status == "crashed" else "other"


def read_text(path):
    try:
        with open(path, errors="replace") as f:
            return f.read()
    except OSError:
        return ""


def run_status(record, summary):
    if record is None:
        return "not run"
    if record.get("timed_out"):
        return "timeout"
    status = (summary or {}).get("status", "")
    if status == "completed" and record.get("exit_code") == 0:
        return "completed"
    if isinstance(status, str) and status.startswith("failed"):
        return "failed"
    return "crashed"


def progress(stats, forces, prm):
    """Last step and time reached, fraction of the nominal end time."""
    steps, times = column(stats, "step"), column(stats, "time")
    if not times:
        steps, times = column(forces, "step"), column(forces, "time")
    end_time = prm_float(prm, "Time/Number of steps", float("nan")) * prm_float(prm, "Time/Time step", float("nan"))
    last_t = times[-1] if times else 0.0
    fraction = last_t / end_time if end_time > 0 else None
    return (int(steps[-1]) if steps else 0), last_t, fraction


def newton_per_step(stats):
    its = column(stats, "newton_iterations")
    return (statistics.median(its) if its else None), (max(its) if its else None)


def count_cut_backs(log_text):
    return sum(1 for l in log_text.splitlines() if l.lstrip().startswith("cut-back "))


def count_self_contact_steps(forces, log_text):
    """Accepted steps with vertices held by self-contact (2D: the workpiece
    pressed on its own surface, e.g. a curled chip on the uncut surface):
    forces.csv `self_contact_nodes` > 0. Runs whose forces.csv lacks the
    column: the log's step lines that report self-contact, the last line of
    each step number (a failed attempt logs its line too, then the retry)."""
    counts = column(forces, "self_contact_nodes")
    if counts:
        return sum(1 for c in counts if c > 0)
    last = {}
    for line in log_text.splitlines():
        if line.startswith("step "):
            last[line.split()[1]] = "  self-contact " in line
    return sum(last.values())


def collect(run, folder):
    """All quantities of one run (a dict; None where unknown)."""
    record = read_json(os.path.join(folder, "run.json"))
    summary = read_json(os.path.join(folder, "summary.json")) or {}
    stats = read_rows(os.path.join(folder, "statistics.csv"))
    forces = read_rows(os.path.join(folder, "forces.csv"))
    log_text, stderr_text = read_text(os.path.join(folder, "log.txt")), read_text(os.path.join(folder, "stderr.txt"))
    prm = read_prm(os.path.join(folder, "parameters.prm"))
    status = run_status(record, summary)
    step, t, fraction = progress(stats, forces, prm)
    median_its, max_its = newton_per_step(stats)
    young = prm_float(prm, "Constitutive model/J2 plasticity/Young modulus", None)
    poisson = prm_float(prm, "Constitutive model/J2 plasticity/Poisson ratio", None)
    bulk = young / (3 * (1 - 2 * poisson)) if young and poisson is not None and poisson < 0.5 else None
    first, last, drift, elastic = measure_drift(folder, bulk)
    t_melt = prm_float(prm, "Constitutive model/J2 plasticity/Johnson-Cook/Tmelt", DEFAULT_T_MELT)
    t_max = summary.get("max_temperature")
    if t_max is None and column(forces, "max_temperature"):
        t_max = max(column(forces, "max_temperature"))
    why = "" if status == "completed" else failure_line(summary, log_text, stderr_text)
    if status == "timeout":
        why = "killed after %.0f s (--timeout)%s" % ((record or {}).get("timeout", 0), "; " + why if why else "")
    cut_backs = summary.get("time_step_cut_backs")
    return dict(run.as_dict(), status=status, failure=why, failure_kind=failure_kind(why, status),
                exit_code=(record or {}).get("exit_code"), last_step=step, last_time=t, travel_fraction=fraction,
                cut_backs=cut_backs if cut_backs is not None else count_cut_backs(log_text),
                self_contact_steps=count_self_contact_steps(forces, log_text),
                newton_median=median_its, newton_max=max_its, line_search_cuts=summary.get("line_search_cuts_total"),
                max_remesh_measure_change=summary.get("max_remesh_measure_change"),
                measure_first=first, measure_last=last, measure_drift=drift, elastic_change=elastic,
                drift_beyond_elastic=(drift - elastic if drift is not None and elastic is not None else None),
                max_temperature=t_max, t_melt=t_melt,
                temperature_over_melt=(t_max / t_melt if t_max and t_melt else None),
                cutting_force=summary.get("steady_cutting_force_mean"), feed_force=summary.get("steady_feed_force_mean"),
                n_nodes=summary.get("n_nodes"), wall_seconds=(record or {}).get("wall_seconds"),
                cpu_seconds=(record or {}).get("cpu_seconds"), started=(record or {}).get("started"),
                finished=(record or {}).get("finished"), commit=(record or {}).get("commit"))


def unreadable(run, why):
    """The record of a run whose folder could not be read."""
    result = {key: None for key in ("exit_code", "travel_fraction", "newton_median", "newton_max", "line_search_cuts",
                                    "max_remesh_measure_change", "measure_first", "measure_last", "measure_drift",
                                    "elastic_change", "drift_beyond_elastic",
                                    "max_temperature", "t_melt", "temperature_over_melt", "cutting_force",
                                    "feed_force", "n_nodes", "wall_seconds", "cpu_seconds", "started", "finished",
                                    "cut_backs", "self_contact_steps")}
    return dict(run.as_dict(), **result, status="unreadable", failure=why, failure_kind="harness",
                last_step=0, last_time=0.0)


def is_number(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
