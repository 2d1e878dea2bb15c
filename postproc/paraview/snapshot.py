"""The vertical-velocity picture of a polydem run at one time (the paper's Figs. 11, 13, 15).

    xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch snapshot.py RUN_DIR [--time T] [--out PNG]

Default time: 0.5 s after the orifice is fully open (gate_open_end_time of the frames); the nearest
frame is drawn; --time last draws the last frame. Front view of the whole depth, or of a thin slab through the middle with --slab WIDTH.
Spheres as glyphs of their radius, clusters as their sub-spheres, polyhedra as their faces, walls
outlined, one fixed colour range (default -1 to 0 m/s) for every shape. Exit 2 on bad input.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import polydem_view  # noqa: E402


def parse():
    parser = argparse.ArgumentParser(prog="snapshot.py", description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", metavar="RUN_DIR")
    parser.add_argument("--time", help="s, or 'last' for the last frame (default: gate_open_end_time + 0.5)")
    parser.add_argument("--out", help="PNG (default RUN_DIR/snapshot_T.png)")
    parser.add_argument("--slab", type=float, metavar="M", help="draw only bodies with |center y| <= M/2")
    parser.add_argument("--range", type=float, nargs=2, metavar=("LOW", "HIGH"), default=polydem_view.DEFAULT_RANGE,
                        help="vertical velocity colour range, m/s (default -1 0)")
    parser.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), default=(800, 900), help="pixels")
    parser.add_argument("--title", help="text in the upper left corner (default: shape, design, time)")
    return parser.parse_args()


def render(run, time, out, args, box=None):
    view = polydem_view.white_view(args.size)
    scene = polydem_view.RunScene(run, view, value_range=args.range, slab=args.slab)
    bodies = scene.go_to(time)
    polydem_view.front_camera(view, box or run.view_box(), args.size)
    title = args.title if args.title is not None else "%s, design %s, t = %.2f s" % (run.label(), run.design or "?", time)
    polydem_view.show_text(view, title)
    polydem_view.save(view, out, args.size)
    print("%s: t = %.6g s, %d particle points" % (out, time, bodies))


def body():
    args = parse()
    run = polydem_view.Run(args.run_dir)
    if args.time is None:
        time = run.snapshot_time()
    elif args.time == "last":
        time = run.times[-1]
    else:
        try:
            time = run.frame_time(float(args.time))
        except ValueError:
            raise polydem_view.ViewError("--time %s: expected a time in s or 'last'" % args.time)
    out = args.out or os.path.join(run.dir, "snapshot_%.3f.png" % time)
    render(run, time, out, args)


if __name__ == "__main__":
    polydem_view.main("snapshot.py", body)
