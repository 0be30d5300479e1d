#!/usr/bin/python3
"""Reads a pfem_cut run's fields-NNNNN.vtu and fields.pvd with VTK's own XML
reader (vtkXMLUnstructuredGridReader) and compares them with the run's
plain-text outputs.
  usage: /usr/bin/python3 read_vtk.py OUTPUT_DIRECTORY
deal.II writes every vertex once per cell (patches), so a VTU of n_cells
simplices holds (dim+1) n_cells points; merging coincident points
(vtkMergePoints, what ParaView's "Clean to Grid" does) gives the particles.
Fields are stored in single precision: they are compared to 1e-6 relative."""
import os
import sys

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkPoints
from vtkmodules.vtkCommonDataModel import vtkMergePoints
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pfem_outputs as po  # noqa: E402

FLOAT32_REL = 1e-6  # single-precision storage (eps 6e-8) plus the nodes CSV's 9 digits
CELLS_CSV_REL = 1e-5  # the cells CSV has 6 significant digits


def read_vtu(path):
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    po.check(reader.GetErrorCode() == 0 and grid.GetNumberOfCells() > 0,
             f"{os.path.basename(path)} opens with vtkXMLUnstructuredGridReader")
    return grid


def distinct_point_ids(grid):
    """Merged id of every VTU point (vtkMergePoints: exactly coincident points)."""
    locator = vtkMergePoints()
    merged = vtkPoints()
    locator.InitPointInsertion(merged, grid.GetBounds())
    ids = np.empty(grid.GetNumberOfPoints(), dtype=int)
    for i in range(grid.GetNumberOfPoints()):
        ids[i] = locator.IsInsertedPoint(grid.GetPoint(i))
        if ids[i] < 0:
            ids[i] = locator.InsertNextPoint(grid.GetPoint(i))
    return ids, merged.GetNumberOfPoints()


def check_series(out):
    """fields.pvd, the files on disk and the steps the run should have written."""
    expected = po.expected_snapshot_steps(out)
    records = po.pvd_records(out)
    pvd_steps = [po.step_of(f) for _, f in records]
    disk_steps = [po.step_of(f) for f in po.files_on_disk(out, "fields-*.vtu")]
    po.check(pvd_steps == expected, f"fields.pvd lists steps {pvd_steps}, the run should write {expected} "
             f"(Output interval {po.parameter(out, 'Output interval')}, last step {po.summary(out)['steps']})")
    po.check(disk_steps == expected, f"fields-*.vtu on disk: steps {disk_steps}")
    times = po.step_times(out)
    for (t, f), s in zip(records, pvd_steps):
        po.check(abs(t - times[s]) <= 1e-5 * abs(times[s]),
                 f"fields.pvd time of {f} {t:.6g} s = statistics.csv time {times[s]:.10g} s (rel 1e-5, pvd has 6 digits)")
    return records


def check_mesh_sizes(out, records, dim):
    """Every snapshot: cells, points = (dim+1) cells, distinct points = nodes."""
    sizes = po.mesh_sizes_per_step(out)
    for _, f in records:
        step = po.step_of(f)
        grid = read_vtu(os.path.join(out, f))
        nodes, cells = sizes[step]
        po.check(grid.GetNumberOfCells() == cells, f"{f}: {grid.GetNumberOfCells()} cells = {cells} (log/statistics)")
        po.check(grid.GetNumberOfPoints() == (dim + 1) * cells,
                 f"{f}: {grid.GetNumberOfPoints()} points = {dim + 1} x {cells} cells (each vertex once per cell)")
        _, distinct = distinct_point_ids(grid)
        po.check(distinct == nodes, f"{f}: {distinct} distinct points after merging = {nodes} nodes (log/statistics)")
    return grid


def check_last_against_summary(out, grid):
    s = po.summary(out)
    po.check(grid.GetNumberOfCells() == s["n_cells"], f"last VTU: {grid.GetNumberOfCells()} cells = summary.json n_cells {s['n_cells']}")
    _, distinct = distinct_point_ids(grid)
    po.check(distinct == s["n_nodes"], f"last VTU: {distinct} distinct points = summary.json n_nodes {s['n_nodes']}")
    if "temperature" in [grid.GetPointData().GetArrayName(i) for i in range(grid.GetPointData().GetNumberOfArrays())]:
        t_max = float(vtk_to_numpy(grid.GetPointData().GetArray("temperature")).max())
        po.check(po.close(t_max, s["max_temperature"], FLOAT32_REL),
                 f"last VTU: max temperature {t_max:.9g} K = summary.json max_temperature {s['max_temperature']:.9g} K (rel {FLOAT32_REL})")


def check_last_against_csv(out, grid, dim, step):
    """Per node: displacement (and temperature) against nodes-NNNNN.csv; per
    cell: von_mises on each of the cell's own vertex copies against cells-NNNNN.csv."""
    nodes, cells = po.csv_snapshot(out, "nodes", step), po.csv_snapshot(out, "cells", step)
    if nodes is None or cells is None:
        print(f"skip  nodes-/cells-{step:05d}.csv not written (Write CSV snapshots = false)")
        return
    names, table = nodes
    points = vtk_to_numpy(grid.GetPoints().GetData())[:, :dim].astype(float)
    size = np.ptp(table[:, :dim], axis=0).max()
    index = po.match_points(points, table[:, :dim], 1e-6 * size)
    po.check(len(set(index)) == len(table), f"last VTU: its points cover all {len(table)} rows of nodes-{step:05d}.csv")
    u = vtk_to_numpy(grid.GetPointData().GetArray("displacement"))[:, :dim]
    u_csv = table[index, dim:2 * dim]
    err = np.abs(u - u_csv).max()
    scale = np.abs(table[:, dim:2 * dim]).max()
    po.check(err <= FLOAT32_REL * scale, f"last VTU: displacement at every point = nodes CSV, max |diff| {err:.3g} m "
             f"<= {FLOAT32_REL} x max |u| {scale:.3g} m")
    if "temperature" in names:
        t = vtk_to_numpy(grid.GetPointData().GetArray("temperature"))
        t_csv = table[index, names.index("temperature")]
        err = np.abs(t - t_csv).max()
        po.check(err <= FLOAT32_REL * np.abs(t_csv).max(), f"last VTU: temperature at every point = nodes CSV, max |diff| {err:.3g} K")
    cnames, ctable = cells
    conn = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, dim + 1)
    vm = vtk_to_numpy(grid.GetPointData().GetArray("von_mises"))[conn]
    vm_csv = ctable[:, cnames.index("von_mises")]
    err = (np.abs(vm - vm_csv[:, None]) / np.maximum(np.abs(vm_csv[:, None]), 1.0)).max()
    po.check(err <= CELLS_CSV_REL, f"last VTU: von_mises on the vertex copies of each cell = cells CSV "
             f"(same cell order), max rel diff {err:.3g} <= {CELLS_CSV_REL}")


def main():
    out = sys.argv[1]
    dim = po.dimension(out)
    records = check_series(out)
    grid = check_mesh_sizes(out, records, dim)
    check_last_against_summary(out, grid)
    check_last_against_csv(out, grid, dim, po.step_of(records[-1][1]))


if __name__ == "__main__":
    po.run_checks(main)
