#!/usr/bin/python3
"""Reads a pfem_cut run's HDF5 outputs with h5py: forces.h5 against
forces.csv, and fields-NNNNN.h5 (deal.II's write_hdf5_parallel through a
DataOutFilter that merges duplicate vertices: datasets nodes, cells and one
per field, all per node) against fields.xdmf, statistics.csv, summary.json
and the nodes CSV snapshot.
  usage: /usr/bin/python3 read_h5.py OUTPUT_DIRECTORY"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pfem_outputs as po  # noqa: E402

FORCES_REL = 1e-9   # forces.csv has 11 significant digits, forces.h5 doubles
FLOAT32_REL = 1e-6  # field values pass through deal.II's single-precision patches
FORCE_COLUMNS = ("tool_displacement", "cutting_force", "feed_force")


def check_forces(out):
    path = os.path.join(out, "forces.h5")
    if not os.path.exists(path):
        print("skip  no forces.h5 (a run without a tool or without Write HDF5)")
        return
    csv = np.genfromtxt(os.path.join(out, "forces.csv"), delimiter=",", names=True)
    with h5py.File(path, "r") as h5:
        po.check(sorted(h5.keys()) == sorted(FORCE_COLUMNS), f"forces.h5 datasets {sorted(h5.keys())}")
        for name in FORCE_COLUMNS:
            values = h5[name][()]
            po.check(values.shape == (len(csv),), f"forces.h5 {name}: {values.shape[0]} values = {len(csv)} rows of forces.csv")
            err = np.abs(values - csv[name]).max(initial=0) / max(np.abs(csv[name]).max(initial=0), 1e-300)
            po.check(err <= FORCES_REL, f"forces.h5 {name} = forces.csv, max |diff| / max |value| {err:.3g} <= {FORCES_REL}")


def xdmf_grids(out):
    """[(time, h5 file, n_nodes, n_cells)] of fields.xdmf's temporal collection."""
    root = ET.parse(os.path.join(out, "fields.xdmf")).getroot()
    po.check(root.get("Version") == "2.0", f"fields.xdmf is XDMF version {root.get('Version')}")
    grids = []
    for grid in root.iter("Grid"):
        if grid.get("GridType") != "Uniform":
            continue
        geometry = grid.find("Geometry/DataItem")
        topology = grid.find("Topology")
        h5_file = geometry.text.strip().split(":")[0]
        grids.append((float(grid.find("Time").get("Value")), h5_file,
                      int(geometry.get("Dimensions").split()[0]), int(topology.get("NumberOfElements"))))
    return grids


def check_series(out):
    expected = po.expected_snapshot_steps(out)
    grids = xdmf_grids(out)
    steps = [po.step_of(g[1]) for g in grids]
    disk = [po.step_of(f) for f in po.files_on_disk(out, "fields-*.h5")]
    po.check(steps == expected, f"fields.xdmf lists steps {steps}, the run should write {expected}")
    po.check(disk == expected, f"fields-*.h5 on disk: steps {disk}")
    times = po.step_times(out)
    for t, f, _, _ in grids:
        s = po.step_of(f)
        po.check(abs(t - times[s]) <= 1e-5 * abs(times[s]), f"fields.xdmf time of {f} {t:.6g} s = statistics.csv {times[s]:.10g} s")
    return grids


def check_snapshot(out, grid, dim, sizes):
    """One fields-NNNNN.h5: shapes against fields.xdmf and the run's mesh size,
    and that its vertices are shared (every node distinct and used)."""
    _, f, xdmf_nodes, xdmf_cells = grid
    nodes, cells = sizes[po.step_of(f)]
    with h5py.File(os.path.join(out, f), "r") as h5:
        x, c = h5["nodes"][()], h5["cells"][()]
        po.check(x.shape == (nodes, dim) and x.shape[0] == xdmf_nodes,
                 f"{f}: nodes {x.shape} = ({nodes}, {dim}) (log/statistics), {xdmf_nodes} in fields.xdmf")
        po.check(c.shape == (cells, dim + 1) and c.shape[0] == xdmf_cells,
                 f"{f}: cells {c.shape} = ({cells}, {dim + 1}) (log/statistics), {xdmf_cells} in fields.xdmf")
        distinct = len(np.unique(x, axis=0))
        used = len(np.unique(c))
        po.check(distinct == nodes and used == nodes,
                 f"{f}: {distinct} distinct coordinates, {used} nodes used by cells = {nodes}: vertices are shared")
        fields = [n for n in h5.keys() if n not in ("nodes", "cells")]
        po.check(all(h5[n].shape[0] == nodes for n in fields), f"{f}: every field is per node: {', '.join(fields)}")


def check_last_fields(out, grid, dim):
    _, f, _, _ = grid
    s = po.summary(out)
    with h5py.File(os.path.join(out, f), "r") as h5:
        po.check((len(h5["nodes"]), len(h5["cells"])) == (s["n_nodes"], s["n_cells"]),
                 f"last {f}: {len(h5['nodes'])} nodes, {len(h5['cells'])} cells = summary.json {s['n_nodes']}, {s['n_cells']}")
        if "temperature" in h5:
            t_max = float(h5["temperature"][()].max())
            po.check(po.close(t_max, s["max_temperature"], FLOAT32_REL),
                     f"last {f}: max temperature {t_max:.9g} K = summary.json max_temperature {s['max_temperature']:.9g} K")
        snapshot = po.csv_snapshot(out, "nodes", po.step_of(f))
        if snapshot is None:
            print(f"skip  nodes-{po.step_of(f):05d}.csv not written")
            return
        names, table = snapshot
        size = np.ptp(table[:, :dim], axis=0).max()
        index = po.match_points(h5["nodes"][()], table[:, :dim], 1e-6 * size)
        po.check(len(set(index)) == len(table), f"last {f}: its nodes are the {len(table)} nodes of the CSV snapshot")
        u = h5["displacement"][()][:, :dim]
        err = np.abs(u - table[index, dim:2 * dim]).max()
        scale = np.abs(table[:, dim:2 * dim]).max()
        po.check(err <= FLOAT32_REL * scale, f"last {f}: displacement = nodes CSV, max |diff| {err:.3g} m <= {FLOAT32_REL} x {scale:.3g} m")
        check_cell_field_per_node(out, h5, index)


def check_cell_field_per_node(out, h5, index):
    """The filter keeps one value per merged vertex: a cell field (von_mises)
    holds, at each node, the value of one of the node's cells, not a mean."""
    step = po.step_of(h5.filename)
    names, cells = po.csv_snapshot(out, "cells", step)
    dim1 = len(names) - 3
    conn = cells[:, :dim1].astype(int)
    vm_cells = cells[:, names.index("von_mises")]
    vm = h5["von_mises"][()][:, 0]
    node_of_csv = np.empty(len(index), dtype=int)
    node_of_csv[index] = np.arange(len(index))
    ok = np.zeros(len(vm), dtype=bool)
    for k in range(dim1):
        v = node_of_csv[conn[:, k]]
        ok[v] |= np.abs(vm[v] - vm_cells) <= 1e-5 * np.maximum(np.abs(vm_cells), 1.0)
    po.check(ok.all(), f"last {os.path.basename(h5.filename)}: von_mises at {ok.sum()} of {len(vm)} nodes "
             "= the value of one of the node's cells (cells CSV, rel 1e-5)")


def main():
    out = sys.argv[1]
    dim = po.dimension(out)
    check_forces(out)
    grids = check_series(out)
    sizes = po.mesh_sizes_per_step(out)
    for grid in grids:
        check_snapshot(out, grid, dim, sizes)
    check_last_fields(out, grids[-1], dim)


if __name__ == "__main__":
    po.run_checks(main)
