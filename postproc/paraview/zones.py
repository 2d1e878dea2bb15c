"""The zone map of `polydem-post zones` over the particles of a run.

    xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch zones.py RUN_DIR [--zones DIR] [--time T] [--out PNG]

Reads what `polydem-post zones RUN_DIR` wrote (default RUN_DIR/zones: zone_grid.vti, zones.pvd,
zones.json) and draws two panels side by side: the depth-averaged grid coloured by zone (outside,
empty, stagnant, flowing) with the core height marked, and the particles of one frame of the window
(default: its first, 0.5 s after the orifice is fully open by default) coloured by the zone of their
cell. The verdict, index and stagnant share from zones.json head the picture.
"""

import argparse
import json
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import polydem_view  # noqa: E402
from paraview import simple  # noqa: E402


def parse():
    parser = argparse.ArgumentParser(prog="zones.py", description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", metavar="RUN_DIR")
    parser.add_argument("--zones", metavar="DIR", help="output of polydem-post zones (default RUN_DIR/zones)")
    parser.add_argument("--time", type=float, help="frame of the window to draw, s (default: its first)")
    parser.add_argument("--out", help="PNG (default ZONES_DIR/zones.png)")
    parser.add_argument("--slab", type=float, metavar="M", help="draw only bodies with |center y| <= M/2")
    parser.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), default=(600, 800), help="pixels per panel")
    return parser.parse_args()


def read_summary(zones_dir):
    path = os.path.join(zones_dir, "zones.json")
    if not os.path.isfile(path):
        raise polydem_view.ViewError("%s: missing; run `polydem-post zones RUN_DIR` first" % path)
    with open(path) as stream:
        try:
            return json.load(stream)
        except ValueError as error:
            raise polydem_view.ViewError("%s: not JSON (%s)" % (path, error))


def headline(summary):
    """Verdict, index, stagnant share and heights from zones.json, one item a line."""
    lines = [summary["verdict"]]
    if summary.get("index") is not None:
        lines.append("index %.2f (mass flow >= %.2f)" % (summary["index"], summary["thresholds"]["mass_flow_index"]))
    if summary.get("stagnant_fraction") is not None:
        lines.append("%.0f %% of the bed stagnant" % (100.0 * summary["stagnant_fraction"]))
    if summary.get("core_height_m") is not None:
        lines.append("core height %.3f m of a %.3f m bed" % (summary["core_height_m"], summary["bed_height_m"]))
    return "\n".join(lines)


def grid_panel(run, zones_dir, summary, box, size, path):
    grid_file = os.path.join(zones_dir, "zone_grid.vti")
    if not os.path.isfile(grid_file):
        raise polydem_view.ViewError("%s: missing" % grid_file)
    view = polydem_view.white_view(size)
    grid = simple.XMLImageDataReader(FileName=[grid_file])
    grid.UpdatePipeline()
    if grid.GetDataInformation().GetNumberOfCells() == 0:
        raise polydem_view.ViewError("%s: no cells" % grid_file)
    # Empty cells (zone 0) are left out, so the grid shows the bed and the hopper's outline only.
    bed = simple.Threshold(Input=grid, Scalars=["CELLS", "zone"], ThresholdMethod="Between", LowerThreshold=-0.5,
                           UpperThreshold=0.5, Invert=1)
    # The grid is a slab through the whole depth; moved just behind the back wall, it no longer hides the
    # wall outline in the front view.
    behind = simple.Transform(Input=bed)
    behind.Transform = "Transform"
    behind.Transform.Translate = [0.0, grid.GetDataInformation().GetBounds()[3] - grid.GetDataInformation().GetBounds()[2] + 1e-3, 0.0]
    display = simple.Show(behind, view)
    display.Representation = "Surface"
    display.Ambient, display.Diffuse = 1.0, 0.0  # flat category colours, no shading
    simple.ColorBy(display, ("CELLS", "zone"))
    lut = polydem_view.zone_lut()
    display.LookupTable = lut
    polydem_view.show_bar(lut, view, "zone", "")
    walls = simple.XMLUnstructuredGridReader(FileName=[run.file_at(polydem_view.WALLS_PART, run.times[0])])
    outline = simple.Show(simple.FeatureEdges(Input=simple.ExtractSurface(Input=walls)), view)
    outline.ColorArrayName = [None, ""]
    outline.AmbientColor = outline.DiffuseColor = [0.0, 0.0, 0.0]
    outline.LineWidth = 2.0
    core = summary.get("core_height_m")
    if core:
        line = simple.Line(Point1=[box[0], -1.0, run.floor_z + core], Point2=[box[1], -1.0, run.floor_z + core])
        line_display = simple.Show(line, view)
        line_display.ColorArrayName = [None, ""]
        line_display.AmbientColor = line_display.DiffuseColor = [0.8, 0.0, 0.0]
        line_display.LineWidth = 3.0
    polydem_view.front_camera(view, box, size)
    polydem_view.show_text(view, headline(summary), size=12)
    polydem_view.save(view, path, size)
    simple.Delete(view)


def body():
    args = parse()
    run_dir = os.path.abspath(args.run_dir)
    zones_dir = os.path.abspath(args.zones or os.path.join(run_dir, "zones"))
    summary = read_summary(zones_dir)
    if not os.path.isdir(run_dir):
        raise polydem_view.ViewError("%s: is not a directory" % run_dir)
    run = polydem_view.Run(run_dir)
    zone_run = polydem_view.Run(zones_dir, pvd_name="zones.pvd")
    zone_run.json, zone_run.shape, zone_run.design = run.json, run.shape, run.design
    time = zone_run.times[0] if args.time is None else zone_run.frame_time(args.time)
    box = run.view_box()
    out = args.out or os.path.join(zones_dir, "zones.png")
    with tempfile.TemporaryDirectory(prefix="polydem_zones_") as scratch:
        left, right = os.path.join(scratch, "grid.png"), os.path.join(scratch, "particles.png")
        grid_panel(run, zones_dir, summary, box, args.size, left)
        view = polydem_view.white_view(args.size)
        scene = polydem_view.RunScene(zone_run, view, colour="zone", slab=args.slab)
        bodies = scene.go_to(time)
        polydem_view.front_camera(view, box, args.size)
        polydem_view.show_text(view, "%s, design %s, t = %.2f s" % (run.label(), run.design or "?", time), size=12)
        polydem_view.save(view, right, args.size)
        polydem_view.compose([left, right], 2, args.size, out)
    print("%s: %s; particles at t = %.6g s (%d points)" % (out, headline(summary).replace("\n", "; "), time, bodies))


if __name__ == "__main__":
    polydem_view.main("zones.py", body)
