"""Renders the chip of a 2D run with ParaView: the last step of fields.pvd,
coloured by a field, with the tool outline, merged points (Clean to Grid) and
a colour bar. Run with pvbatch under X (Debian's pvbatch needs a display):

  xvfb-run -a -s "-screen 0 1280x800x24" pvbatch contrib/render/render_chip.py \\
      output/cut2d equivalent_plastic_strain doc/figures/cut2d_chip_paraview.png
"""
import os
import sys

import paraview.simple as pv

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from field_view import coloured_view  # noqa: E402

run, field, png = sys.argv[1], sys.argv[2], sys.argv[3]
reader = pv.PVDReader(FileName=run + "/fields.pvd")
reader.UpdatePipelineInformation()
times = reader.TimestepValues
last = times[-1] if times else 0.0
merged = pv.CleantoGrid(Input=reader)
view = coloured_view(merged, field, last)
view.OrientationAxesVisibility = 0
try:
    tool = pv.PVDReader(FileName=run + "/tool.pvd")
    tool_display = pv.Show(tool, view)
    tool_display.DiffuseColor = tool_display.AmbientColor = [0.8, 0.1, 0.1]
    tool_display.LineWidth = 2
    tool_display.ColorArrayName = ["POINTS", ""]
except Exception as e:  # a run without a tool
    print("no tool:", e)
view.InteractionMode = "2D"
pv.ResetCamera(view)
pv.SaveScreenshot(png, view, ImageResolution=[1280, 800])
print("wrote", png, "at t =", last)
