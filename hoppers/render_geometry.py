"""Pictures of the hopper geometry for hoppers/README.md: one PNG per hopper angle (designs 1, 3 and 5),
drawn by ParaView from the walls polydem-solve writes, so the picture shows the mesh the solver uses.

Each picture has three views of the same walls: an oblique view of the whole box (walls coloured by wall,
edges drawn, the gate below the orifice), and the bottom of the hopper cut at the mid-planes y = 0 and
x = 0, where the sloped section and the orifice are, with the heights written beside them.

usage (from the repository root, needs an X server or Xvfb):
  xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch hoppers/render_geometry.py [build/solver/polydem-solve]
"""
import math
import os
import subprocess
import sys
import tempfile

from paraview.simple import (AssignViewToLayout, ColorBy, CreateLayout, CreateView, GetColorTransferFunction,
                             Render, SaveScreenshot, Show, Slice, Text, XMLUnstructuredGridReader)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DESIGNS = {1: 0.0, 3: 30.0, 5: 60.0}
ORIFICE = 0.15  # m, 6 d in designs 1, 3, 5
W, D, H = 0.4, 0.2, 1.0


def walls_of(solver, design, work):
    out = os.path.join(work, "d%d" % design)
    subprocess.run([solver, os.path.join(HERE, "design%d.cfg" % design), "--quiet", "--out", out,
                    "--set", "fill.mass=0.01", "--end-time", "1e-4"], check=True)
    return os.path.join(out, "walls_000000.vtu")


def new_view(layout, cell):
    view = CreateView("RenderView")
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 1
    AssignViewToLayout(view=view, layout=layout, hint=cell)
    return view


def profile(reader, layout, cell, normal, center_z, scale, label):
    """A cut through the walls at the mid-plane with this normal: the hopper's profile, in parallel
    projection, looking along the normal."""
    view = new_view(layout, cell)
    cut = Slice(Input=reader)
    cut.SliceType = "Plane"
    cut.SliceType.Origin = [0.0, 0.0, 0.0]
    cut.SliceType.Normal = normal
    display = Show(cut, view)
    display.LineWidth = 3.0
    display.ColorArrayName = ["POINTS", ""]
    display.AmbientColor = [0.0, 0.0, 0.0]
    display.DiffuseColor = [0.0, 0.0, 0.0]
    view.CameraPosition = [-2.0 * normal[0], -2.0 * normal[1], center_z]
    view.CameraFocalPoint = [0.0, 0.0, center_z]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = scale
    text = Text(Text=label)
    text_display = Show(text, view)
    text_display.FontSize = 11
    text_display.Color = [0.0, 0.0, 0.0]
    text_display.WindowLocation = "Upper Center"
    return view


def render(walls_file, design, angle, png):
    reader = XMLUnstructuredGridReader(FileName=[walls_file])
    reader.UpdatePipeline()
    if reader.GetDataInformation().GetNumberOfCells() == 0:
        raise SystemExit("%s: no wall cells" % walls_file)
    tan = math.tan(math.radians(angle))
    x_rise, y_rise = (W - ORIFICE) / 2.0 * tan, (D - ORIFICE) / 2.0 * tan
    layout = CreateLayout("design %d" % design)
    layout.SplitHorizontal(0, 0.36)  # cells 1 (left) and 2
    layout.SplitHorizontal(2, 0.62)  # cells 5 and 6
    oblique = new_view(layout, 1)
    display = Show(reader, oblique)
    display.SetRepresentationType("Surface With Edges")
    display.EdgeColor = [0.15, 0.15, 0.15]
    display.Opacity = 0.45
    ColorBy(display, ("CELLS", "wall_id"))
    GetColorTransferFunction("wall_id").ApplyPreset("Blue Orange (divergent)", True)
    oblique.CameraPosition = [1.7, -2.3, 1.3]
    oblique.CameraFocalPoint = [0.0, 0.0, 0.5 + x_rise / 2.0]
    oblique.CameraViewUp = [0.0, 0.0, 1.0]
    oblique.ResetCamera()
    oblique.CameraParallelProjection = 1
    oblique.CameraParallelScale = 0.72
    title = Text(Text="design %d: alpha = %g deg\nbox %g x %g m, H = %g m" % (design, angle, W, D, H))
    title_display = Show(title, oblique)
    title_display.FontSize = 13
    title_display.Color = [0.0, 0.0, 0.0]
    title_display.WindowLocation = "Upper Center"
    if angle > 0:
        xz = "x-z cut at y = 0: x walls rise %.3f m\nfrom the orifice (%.3g m) to the box" % (x_rise, ORIFICE)
        yz = "y-z cut at x = 0:\ny walls rise %.3f m;\nbox walls from z = %.3f m" % (y_rise, x_rise)
    else:
        xz = "x-z cut at y = 0: flat floor,\norifice %.3g m, gate 0.5 mm below" % ORIFICE
        yz = "y-z cut at x = 0:\norifice %.3g m\nof the 0.2 m depth" % ORIFICE
    views = [oblique,
             profile(reader, layout, 5, [0.0, 1.0, 0.0], 0.2, 0.31, xz),
             profile(reader, layout, 6, [1.0, 0.0, 0.0], 0.2, 0.31, yz)]
    for view in views:
        Render(view)
    SaveScreenshot(png, layout, ImageResolution=[1080, 600], TransparentBackground=0)
    print(png)


def main():
    solver = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build/solver/polydem-solve")
    with tempfile.TemporaryDirectory(prefix="polydem-geometry-") as work:
        for design, angle in DESIGNS.items():
            render(walls_of(solver, design, work), design, angle,
                   os.path.join(HERE, "geometry_%ddeg.png" % int(angle)))


main()
