"""The tiled vertical-velocity figure of every shape of one design (the paper's Figs. 11, 13, 15).

    xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch grid.py RESULTS_DIR --design N [--out PNG]

RESULTS_DIR holds one run directory per run; each is identified by its run.json (hopper.design,
particles.shape, polyhedra.contact_points), not by its name. The layout is the paper's: spheres on top,
CLS1-3 in the middle row, PS1-3 below (approach #2, or #1 with --approach 1), each tile 0.5 s (--delay) after
its run's orifice is fully open, all with the same view box and the same colour range; the colour bar has
the top right tile. A shape without a run is an error unless --allow-missing (then its tile says so).
"""

import argparse
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import polydem_view  # noqa: E402
from paraview import simple  # noqa: E402

LAYOUT = [[None, "sphere", "bar"], ["cls1", "cls2", "cls3"], ["ps1", "ps2", "ps3"]]


def parse():
    parser = argparse.ArgumentParser(prog="grid.py", description=__doc__.splitlines()[0])
    parser.add_argument("results_dir", metavar="RESULTS_DIR")
    parser.add_argument("--design", type=int, required=True)
    parser.add_argument("--approach", type=int, choices=(1, 2), default=2, help="polyhedra contact points")
    parser.add_argument("--delay", type=float, default=polydem_view.SNAPSHOT_DELAY,
                        help="time of each tile after its run's orifice is fully open, s (default 0.5)")
    parser.add_argument("--out", help="PNG (default RESULTS_DIR/design<N>_velocity.png)")
    parser.add_argument("--slab", type=float, metavar="M", help="draw only bodies with |center y| <= M/2")
    parser.add_argument("--range", type=float, nargs=2, metavar=("LOW", "HIGH"), default=polydem_view.DEFAULT_RANGE)
    parser.add_argument("--tile", type=int, nargs=2, metavar=("W", "H"), default=(360, 480), help="pixels per tile")
    parser.add_argument("--allow-missing", action="store_true", help="draw an empty tile for a shape without a run")
    return parser.parse_args()


def find_runs(results_dir, design, approach):
    if not os.path.isdir(results_dir):
        raise polydem_view.ViewError("%s: is not a directory" % results_dir)
    found = {}
    for name in sorted(os.listdir(results_dir)):
        run_dir = os.path.join(results_dir, name)
        if not os.path.isfile(os.path.join(run_dir, "run.json")):
            continue
        run = polydem_view.read_run_json(run_dir)
        if polydem_view.scene_text(run, "hopper.design") != str(design):
            continue
        shape = polydem_view.scene_text(run, "particles.shape")
        if shape.startswith("ps") and polydem_view.scene_text(run, "polyhedra.contact_points") != str(approach):
            continue
        if shape in found:
            raise polydem_view.ViewError("%s and %s are both design %d, %s" % (found[shape], run_dir, design, shape))
        found[shape] = run_dir
    return found


def label_tile(text, size, path):
    view = polydem_view.white_view(size)
    polydem_view.show_text(view, text, location="Upper Center")
    polydem_view.save(view, path, size)
    simple.Delete(view)


def bar_tile(args, path):
    view = polydem_view.white_view(args.tile)
    lut = polydem_view.velocity_lut(args.range)
    bar = polydem_view.show_bar(lut, view, "vertical velocity", "(m/s)")
    bar.Position = [0.35, 0.2]
    bar.ScalarBarLength = 0.6
    polydem_view.save(view, path, args.tile)
    simple.Delete(view)


def body():
    args = parse()
    found = find_runs(args.results_dir, args.design, args.approach)
    wanted = [shape for row in LAYOUT for shape in row if shape not in (None, "bar")]
    missing = [shape for shape in wanted if shape not in found]
    if not found:
        raise polydem_view.ViewError("%s: no run of design %d" % (args.results_dir, args.design))
    if missing and not args.allow_missing:
        raise polydem_view.ViewError("%s: design %d has no run for %s (--allow-missing draws empty tiles)"
                                     % (args.results_dir, args.design, ", ".join(missing)))
    runs = {shape: polydem_view.Run(path) for shape, path in found.items() if shape in wanted}
    box = polydem_view.union_box([run.view_box() for run in runs.values()])
    out = args.out or os.path.join(args.results_dir, "design%d_velocity.png" % args.design)
    with tempfile.TemporaryDirectory(prefix="polydem_grid_") as scratch:
        tiles = []
        for row in LAYOUT:
            for shape in row:
                path = os.path.join(scratch, "tile_%d.png" % len(tiles))
                if shape is None:
                    tiles.append(None)
                    continue
                if shape == "bar":
                    bar_tile(args, path)
                elif shape in runs:
                    run = runs[shape]
                    view = polydem_view.white_view(args.tile)
                    scene = polydem_view.RunScene(run, view, value_range=args.range, slab=args.slab)
                    time = run.snapshot_time(args.delay)
                    scene.go_to(time)
                    polydem_view.front_camera(view, box, args.tile, bar_fraction=0.0)
                    simple.GetScalarBar(scene.lut, view).Visibility = 0
                    polydem_view.show_text(view, "%s, t = %.2f s" % (run.label(), time), location="Upper Center")
                    polydem_view.save(view, path, args.tile)
                    simple.Delete(view)
                else:
                    label_tile("%s: no run" % shape.upper(), args.tile, path)
                tiles.append(path)
        polydem_view.compose(tiles, 3, args.tile, out)
    print("%s: design %d, %d of %d shapes%s" % (out, args.design, len(runs), len(wanted),
                                                 " (missing: %s)" % ", ".join(missing) if missing else ""))


if __name__ == "__main__":
    polydem_view.main("grid.py", body)
