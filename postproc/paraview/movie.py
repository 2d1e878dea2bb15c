"""A whole run as a PNG sequence (and a video when ffmpeg is installed).

    xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch movie.py RUN_DIR [--out DIR] [--every N] [--fps F]

Every N-th frame of run.pvd is drawn as snapshot.py draws one (front view, fixed colour range) into
DIR/frame_NNNN.png (default RUN_DIR/movie); with ffmpeg on the PATH, DIR/movie.mp4 is made from them.
"""

import argparse
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import polydem_view  # noqa: E402
from paraview import simple  # noqa: E402


def parse():
    parser = argparse.ArgumentParser(prog="movie.py", description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", metavar="RUN_DIR")
    parser.add_argument("--out", help="directory for the PNGs (default RUN_DIR/movie)")
    parser.add_argument("--every", type=int, default=1, help="draw every N-th frame")
    parser.add_argument("--fps", type=float, default=20.0, help="frames per second of the video")
    parser.add_argument("--slab", type=float, metavar="M", help="draw only bodies with |center y| <= M/2")
    parser.add_argument("--range", type=float, nargs=2, metavar=("LOW", "HIGH"), default=polydem_view.DEFAULT_RANGE)
    parser.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), default=(800, 900), help="pixels")
    return parser.parse_args()


def body():
    args = parse()
    if args.every < 1 or args.fps <= 0:
        raise polydem_view.ViewError("--every must be >= 1 and --fps > 0")
    run = polydem_view.Run(args.run_dir)
    out = args.out or os.path.join(run.dir, "movie")
    os.makedirs(out, exist_ok=True)
    view = polydem_view.white_view(args.size)
    scene = polydem_view.RunScene(run, view, value_range=args.range, slab=args.slab)
    polydem_view.front_camera(view, run.view_box(), args.size)
    title = simple.Text(Text="")
    display = simple.Show(title, view)
    display.WindowLocation = "Upper Left Corner"
    display.FontSize = 16
    display.Color = [0.0, 0.0, 0.0]
    times = run.times[::args.every]
    for number, time in enumerate(times):
        scene.go_to(time)
        title.Text = "%s, design %s, t = %.2f s" % (run.label(), run.design or "?", time)
        polydem_view.save(view, os.path.join(out, "frame_%04d.png" % number), args.size)
    print("%s: %d frames (t = %.6g to %.6g s)" % (out, len(times), times[0], times[-1]))
    ffmpeg = shutil.which("ffmpeg")
    if ffmpeg is None:
        print("ffmpeg not found: PNG sequence only")
        return
    video = os.path.join(out, "movie.mp4")
    command = [ffmpeg, "-y", "-loglevel", "error", "-framerate", str(args.fps), "-i",
               os.path.join(out, "frame_%04d.png"), "-pix_fmt", "yuv420p", "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", video]
    if subprocess.call(command) != 0:
        raise polydem_view.ViewError("ffmpeg failed to make %s" % video)
    print(video)


if __name__ == "__main__":
    polydem_view.main("movie.py", body)
