"""Renders the workpiece of a 3D run with ParaView: its surface at one
snapshot of fields.pvd (default: the last), coloured by a field, seen
obliquely from the free side face z = 0 and the top, so that the chip and
its side burrs show. Run with pvbatch under X (Debian's pvbatch needs a
display):

  xvfb-run -a -s "-screen 0 1280x800x24" pvbatch contrib/render/render_cut3d.py \\
      output/cut3d_wide equivalent_plastic_strain doc/figures/cut3d_wide_strain.png [SNAPSHOT]

SNAPSHOT is the index in fields.pvd (0 = t = 0, -1 = the last).
"""
import os
import sys

import paraview.simple as pv

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from field_view import coloured_view  # noqa: E402

run, field, png = sys.argv[1], sys.argv[2], sys.argv[3]
index = int(sys.argv[4]) if len(sys.argv) > 4 else -1
reader = pv.PVDReader(FileName=run + "/fields.pvd")
reader.UpdatePipelineInformation()
times = reader.TimestepValues
time = times[index] if times else 0.0
surface = pv.ExtractSurface(Input=pv.CleantoGrid(Input=reader))
view = coloured_view(surface, field, time)
view.OrientationAxesVisibility = 1
# From the front-top, on the side of the free face z = 0 and of the tool
# (which moves in -x from the block's far end, x = max).
bounds = reader.GetDataInformation().GetBounds()
centre = [(bounds[0] + bounds[1]) / 2, (bounds[2] + bounds[3]) / 2, (bounds[4] + bounds[5]) / 2]
size = max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4])
view.CameraFocalPoint = centre
view.CameraPosition = [centre[0] + 1.2 * size, centre[1] + 1.0 * size, centre[2] - 1.6 * size]
view.CameraViewUp = [0, 1, 0]
pv.ResetCamera(view)
pv.SaveScreenshot(png, view, ImageResolution=[1280, 800])
print("wrote", png, "at t =", time)
