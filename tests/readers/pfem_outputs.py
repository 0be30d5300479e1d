"""What a pfem_cut run says about its own outputs, read from the plain-text
files (parameters.prm, summary.json, statistics.csv, log.txt, the CSV
snapshots), for the reader tests to compare VTK, h5py and ParaView against.
Only the standard library and numpy: pvbatch's Python imports it too."""
import glob
import json
import os
import re
import sys
import xml.etree.ElementTree as ET

import numpy as np


class Mismatch(Exception):
    """A check failed; the message says what was compared."""


def check(ok, what):
    """Prints one compared quantity; raises Mismatch if it does not hold."""
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        raise Mismatch(what)


def run_checks(main):
    """Runs main(); exits 1 with the failed comparison on a mismatch."""
    try:
        main()
    except Mismatch as m:
        print(f"{os.path.basename(sys.argv[0])}: mismatch: {m}")
        sys.exit(1)
    print(f"{os.path.basename(sys.argv[0])}: all checks passed")


def close(a, b, rel):
    """|a - b| <= rel |b| (b the reference)."""
    return abs(a - b) <= rel * abs(b)


def parameter(out, name):
    """A value from the run's parameters.prm (first 'set NAME = VALUE')."""
    with open(os.path.join(out, "parameters.prm")) as f:
        for line in f:
            m = re.match(r"\s*set\s+" + re.escape(name) + r"\s*=\s*([^#]*)", line)
            if m:
                return m.group(1).strip()
    raise Mismatch(f"parameters.prm has no '{name}'")


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def dimension(out):
    return int(parameter(out, "Dimension"))


def expected_snapshot_steps(out):
    """Steps whose fields pfem_cut writes (Simulator::run): step 0, every
    multiple of Output interval, and the last step of a completed run."""
    interval = int(parameter(out, "Output interval"))
    steps = summary(out)["steps"]
    if interval == 0:
        return []
    return sorted({0, steps} | set(range(0, steps + 1, interval)))


def mesh_sizes_per_step(out):
    """{step: (n_nodes, n_cells)}: step 0 from the first line of log.txt,
    the others from statistics.csv (written before that step's fields)."""
    sizes = {}
    with open(os.path.join(out, "log.txt")) as f:
        m = re.search(r"(\d+) cells, (\d+) nodes", f.readline())
    if m:
        sizes[0] = (int(m.group(2)), int(m.group(1)))
    stats = np.genfromtxt(os.path.join(out, "statistics.csv"), delimiter=",", names=True)
    for row in np.atleast_1d(stats):
        sizes[int(row["step"])] = (int(row["n_nodes"]), int(row["n_cells"]))
    return sizes


def step_times(out):
    """{step: time} from statistics.csv, with step 0 at t = 0."""
    stats = np.genfromtxt(os.path.join(out, "statistics.csv"), delimiter=",", names=True)
    times = {0: 0.0}
    for row in np.atleast_1d(stats):
        times[int(row["step"])] = float(row["time"])
    return times


def step_of(filename):
    """fields-00030.vtu -> 30."""
    return int(re.search(r"-(\d{5})\.", os.path.basename(filename)).group(1))


def files_on_disk(out, pattern):
    return sorted(glob.glob(os.path.join(out, pattern)), key=step_of)


def pvd_records(out):
    """[(time, file)] of fields.pvd, in file order."""
    root = ET.parse(os.path.join(out, "fields.pvd")).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


def csv_snapshot(out, kind, step):
    """nodes-/cells-NNNNN.csv as (column names, array), or None if not written."""
    path = os.path.join(out, f"{kind}-{step:05d}.csv")
    if not os.path.exists(path):
        return None
    with open(path) as f:
        names = f.readline().strip().split(",")
    return names, np.atleast_2d(np.loadtxt(path, delimiter=",", skiprows=1))


def match_points(points, reference, tolerance):
    """Index into reference of the point nearest to each of points; raises
    Mismatch if one is farther than tolerance (the outputs store float32
    coordinates, the CSV 9 digits, so exact matching is not possible)."""
    index = np.empty(len(points), dtype=int)
    for start in range(0, len(points), 256):
        block = points[start:start + 256]
        d2 = ((block[:, None, :] - reference[None, :, :]) ** 2).sum(axis=2)
        index[start:start + 256] = d2.argmin(axis=1)
        worst = np.sqrt(d2.min(axis=1).max())
        if worst > tolerance:
            raise Mismatch(f"a point is {worst:.3g} m from every node of the CSV snapshot "
                           f"(tolerance {tolerance:.3g} m)")
    return index
