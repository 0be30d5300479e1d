"""Opens a pfem_cut run in ParaView (pvbatch): fields.xdmf with the XDMF
reader and fields.pvd with the PVD reader; compares time steps, mesh sizes
and the temperature range with the run's own files; with --png FILE also
renders the last step (needs an X display: run under xvfb-run).
  usage: pvbatch read_paraview.py OUTPUT_DIRECTORY [--png FILE]"""
import os
import sys

from paraview import simple as pv

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import pfem_outputs as po  # noqa: E402

FLOAT32_REL = 1e-6  # fields pass through deal.II's single-precision patches


def open_last_step(reader, name, n_expected):
    times = list(reader.TimestepValues)
    po.check(len(times) == n_expected, f"{name}: {len(times)} time steps = {n_expected} written by the run")
    reader.UpdatePipeline(times[-1])
    return times[-1]


def temperature_range(source, name, s):
    if "temperature" not in source.PointData.keys():
        return None
    lo, hi = source.PointData["temperature"].GetRange()
    po.check(po.close(hi, s["max_temperature"], FLOAT32_REL),
             f"{name}: temperature range ({lo:.6g}, {hi:.9g}) K, max = summary.json max_temperature {s['max_temperature']:.9g} K")
    return lo, hi


def check_xdmf(out, s, n_steps):
    reader = pv.XDMFReader(FileNames=[os.path.join(out, "fields.xdmf")])
    open_last_step(reader, "fields.xdmf (XDMFReader)", n_steps)
    info = reader.GetDataInformation()
    po.check((info.GetNumberOfPoints(), info.GetNumberOfCells()) == (s["n_nodes"], s["n_cells"]),
             f"fields.xdmf last step: {info.GetNumberOfPoints()} points, {info.GetNumberOfCells()} cells "
             f"= summary.json n_nodes {s['n_nodes']}, n_cells {s['n_cells']} (shared vertices)")
    return reader, temperature_range(reader, "fields.xdmf last step", s)


def check_pvd(out, s, n_steps, dim):
    reader = pv.PVDReader(FileName=os.path.join(out, "fields.pvd"))
    last = open_last_step(reader, "fields.pvd (PVDReader)", n_steps)
    info = reader.GetDataInformation()
    po.check((info.GetNumberOfPoints(), info.GetNumberOfCells()) == ((dim + 1) * s["n_cells"], s["n_cells"]),
             f"fields.pvd last step: {info.GetNumberOfPoints()} points = {dim + 1} x {s['n_cells']} cells "
             "(each vertex once per cell)")
    merged = pv.CleantoGrid(Input=reader)
    merged.UpdatePipeline(last)
    n = merged.GetDataInformation().GetNumberOfPoints()
    po.check(n == s["n_nodes"], f"fields.pvd last step after Clean to Grid: {n} points = summary.json n_nodes {s['n_nodes']}")
    return temperature_range(reader, "fields.pvd last step", s)


def render(reader, png):
    view = pv.CreateRenderView()
    view.ViewTime = reader.TimestepValues[-1]
    display = pv.Show(reader, view)
    if "temperature" in reader.PointData.keys():
        pv.ColorBy(display, ("POINTS", "temperature"))
        display.RescaleTransferFunctionToDataRange(False, True)
        display.SetScalarBarVisibility(view, True)
    view.ResetCamera()
    pv.SaveScreenshot(png, view, ImageResolution=[800, 500])
    po.check(os.path.getsize(png) > 0, f"rendered the last step of fields.xdmf to {png}")


def main():
    out = sys.argv[1]
    png = sys.argv[sys.argv.index("--png") + 1] if "--png" in sys.argv else None
    s = po.summary(out)
    n_steps = len(po.expected_snapshot_steps(out))
    reader, xdmf_range = check_xdmf(out, s, n_steps)
    pvd_range = check_pvd(out, s, n_steps, po.dimension(out))
    if xdmf_range and pvd_range:
        po.check(all(po.close(a, b, FLOAT32_REL) for a, b in zip(xdmf_range, pvd_range)),
                 "temperature range of fields.xdmf = that of fields.pvd")
    if png:
        render(reader, png)


if __name__ == "__main__":
    po.run_checks(main)
