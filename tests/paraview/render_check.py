"""The ParaView render test: runs every script of postproc/paraview headless (pvbatch on a private
Xvfb display, all cases in one process: render_cases.py) on the runs make_fixture_runs.py made, then checks the PNGs they wrote.

    python3 render_check.py --pvbatch P --scripts DIR --work DIR

A picture is "not blank" when the region where the hopper is drawn holds pixels of the particles'
colours: chromatic pixels, which the white background, the black wall outline and the black text are
not. The colour bar is chromatic too, so its strip (the right quarter of a picture) is left out.
The empty-slab case is the negative control: the same picture with no body in the slab must have no
such pixel, so the check can tell a blank picture from a drawn one.
"""

import argparse
import contextlib
import functools
import json
import os
import random
import shutil
import struct
import subprocess
import sys
import time
import zlib

CHROMA = 40  # max(r, g, b) - min(r, g, b) above which a pixel counts as coloured (of 255)
MIN_PARTICLE_PIXELS = 30


def read_png(path):
    """(width, height, rows of (r, g, b) tuples, top row first) of an 8-bit RGB or RGBA PNG."""
    with open(path, "rb") as stream:
        data = stream.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise AssertionError("%s: not a PNG" % path)
    position, idat, header = 8, b"", None
    while position < len(data):
        length, kind = struct.unpack(">I4s", data[position:position + 8])
        chunk = data[position + 8:position + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", chunk)
        elif kind == b"IDAT":
            idat += chunk
        position += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace != 0:
        raise AssertionError("%s: expected 8-bit RGB(A), not interlaced" % path)
    channels = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, previous = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            left = line[x - channels] if x >= channels else 0
            up = previous[x]
            corner = previous[x - channels] if x >= channels else 0
            if kind == 1:
                line[x] = (line[x] + left) & 255
            elif kind == 2:
                line[x] = (line[x] + up) & 255
            elif kind == 3:
                line[x] = (line[x] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                predictor = left if pa <= pb and pa <= pc else (up if pb <= pc else corner)
                line[x] = (line[x] + predictor) & 255
        rows.append([tuple(line[x:x + 3]) for x in range(0, stride, channels)])
        previous = line
    return width, height, rows


def coloured_pixels(rows, x0, x1, y0, y1):
    count = 0
    for row in rows[y0:y1]:
        for r, g, b in row[x0:x1]:
            if max(r, g, b) - min(r, g, b) > CHROMA:
                count += 1
    return count


@functools.lru_cache(maxsize=None)
def decoded(path):
    return read_png(path)


def hopper_region_pixels(path, column=0, row=0, columns=1, rows_count=1):
    """Coloured pixels in the left three quarters of one tile of the picture."""
    width, height, rows = decoded(path)
    tile_w, tile_h = width // columns, height // rows_count
    x0, y0 = column * tile_w, row * tile_h
    return coloured_pixels(rows, x0, x0 + (3 * tile_w) // 4, y0, y0 + tile_h)


@contextlib.contextmanager
def virtual_display():
    """A private Xvfb for this test's pvbatch runs. xvfb-run -a works for one command, but under load two
    of them can start at once and one pvbatch then aborts with "bad X server connection"; starting the
    server here and waiting for its socket avoids that."""
    for attempt in range(5):
        number = random.randint(100, 30000)
        if os.path.exists("/tmp/.X%d-lock" % number):
            continue
        server = subprocess.Popen([shutil.which("Xvfb") or "Xvfb", ":%d" % number, "-screen", "0", "1280x1024x24",
                                   "-nolisten", "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        socket = "/tmp/.X11-unix/X%d" % number
        deadline = time.time() + 20.0
        while time.time() < deadline and server.poll() is None and not os.path.exists(socket):
            time.sleep(0.1)
        if server.poll() is None and os.path.exists(socket):
            try:
                yield ":%d" % number
            finally:
                server.terminate()
                server.wait()
            return
        server.kill()
        server.wait()
    raise AssertionError("could not start Xvfb")


def pvbatch(args, display, script, arguments):
    environment = dict(os.environ, DISPLAY=display)
    result = subprocess.run([args.pvbatch, script] + arguments, capture_output=True, text=True, env=environment)
    sys.stdout.write(result.stdout)
    sys.stderr.write(result.stderr)
    return result


def main():
    parser = argparse.ArgumentParser()
    for option in ("--pvbatch", "--scripts", "--work"):
        parser.add_argument(option, required=True)
    args = parser.parse_args()
    runs = os.path.join(args.work, "runs")
    png = os.path.join(args.work, "png")
    movie = os.path.join(args.work, "movie")
    os.makedirs(png, exist_ok=True)
    out = {name: os.path.join(png, name + ".png") for name in
           ("snapshot_sphere", "snapshot_cls1", "snapshot_ps3", "snapshot_empty_slab", "grid", "zones", "macro")}
    for path in list(out.values()) + [os.path.join(movie, name) for name in
                                      (os.listdir(movie) if os.path.isdir(movie) else [])]:
        if os.path.exists(path):
            os.remove(path)
    run = lambda shape: os.path.join(runs, "d1-" + shape)
    cases = [
        ["snapshot_sphere", "snapshot.py", run("sphere"), "--time", "0.1", "--size", "400", "450", "--out", out["snapshot_sphere"]],
        ["snapshot_cls1", "snapshot.py", run("cls1"), "--time", "0.1", "--size", "400", "450", "--out", out["snapshot_cls1"]],
        ["snapshot_ps3", "snapshot.py", run("ps3"), "--time", "0.1", "--size", "400", "450", "--out", out["snapshot_ps3"]],
        ["snapshot_empty_slab", "snapshot.py", run("sphere"), "--time", "0.1", "--slab", "1e-9", "--size", "400", "450", "--out",
         out["snapshot_empty_slab"]],
        ["grid", "grid.py", runs, "--design", "1", "--delay", "0.05", "--allow-missing", "--tile", "200", "260",
         "--out", out["grid"]],
        ["zones", "zones.py", run("sphere"), "--size", "300", "400", "--out", out["zones"]],
        ["movie", "movie.py", run("ps3"), "--out", movie, "--every", "2", "--size", "400", "450"],
        ["macro", "macro", run("cls1"), out["macro"]],
    ]
    results_file = os.path.join(args.work, "render_results.json")
    words = []
    for case in cases:
        words += case + ["--"]
    here = os.path.dirname(os.path.abspath(__file__))
    missing = os.path.join(runs, "no-such-run")
    missing_png = os.path.join(png, "missing.png")
    # On a shared machine the X server can vanish under a running pvbatch (another user's cleanup of
    # Xvfb processes); that is the environment failing, not the pictures, so the batch is redone.
    for attempt in range(3):
        if os.path.exists(results_file):
            os.remove(results_file)
        with virtual_display() as display:
            batch = pvbatch(args, display, os.path.join(here, "render_cases.py"), [args.scripts, results_file] + words)
            # A missing run: exit 2, a message naming it, and no picture (pvbatch alone exits 0, blank PNG).
            missing_result = pvbatch(args, display, os.path.join(args.scripts, "snapshot.py"),
                                     [missing, "--out", missing_png])
        if "bad X server connection" not in batch.stderr + missing_result.stderr:
            break
        print("the X server went away (attempt %d); running the batch again" % (attempt + 1))
    if not os.path.exists(results_file):
        print("FAILED: render_cases.py wrote no results", file=sys.stderr)
        return 1
    with open(results_file) as stream:
        exits = json.load(stream)

    failures = []

    def check(name, condition, message):
        print("%-22s %s" % (name, "ok" if condition else "FAILED: " + message))
        if not condition:
            failures.append(name)

    def drawn(name, path, *tile):
        count = hopper_region_pixels(path, *tile)
        check(name, count >= MIN_PARTICLE_PIXELS, "%s is blank (%d coloured pixels, expected >= %d)"
              % (path, count, MIN_PARTICLE_PIXELS))
        return count

    for name, *_ in cases:
        check(name + " exit", exits.get(name) == 0, "exit %s" % exits.get(name))
    for shape in ("sphere", "cls1", "ps3"):
        drawn("snapshot_" + shape, out["snapshot_" + shape])
    count = hopper_region_pixels(out["snapshot_empty_slab"])
    check("snapshot_empty_slab", count == 0, "%d coloured pixels with no body in the slab" % count)
    # Layout: [blank, sphere, bar], [cls1, cls2, cls3], [ps1, ps2, ps3]; only sphere, cls1, ps3 have runs.
    for name, column, row in (("sphere", 1, 0), ("cls1", 0, 1), ("ps3", 2, 2)):
        drawn("grid " + name, out["grid"], column, row, 3, 3)
    for name, column, row in (("blank", 0, 0), ("cls2", 1, 1), ("ps1", 0, 2)):
        count = hopper_region_pixels(out["grid"], column, row, 3, 3)
        check("grid " + name, count == 0, "the tile without a run has %d coloured pixels" % count)
    drawn("zones grid panel", out["zones"], 0, 0, 2, 1)
    drawn("zones particle panel", out["zones"], 1, 0, 2, 1)
    frames = sorted(name for name in os.listdir(movie) if name.startswith("frame_")) if os.path.isdir(movie) else []
    # The ps3 run has 7 frames (t = 0 to 0.3 s every 0.05 s); every second one is drawn.
    check("movie frames", frames == ["frame_%04d.png" % n for n in range(4)], "frames %s" % frames)
    if frames:
        drawn("movie first frame", os.path.join(movie, frames[0]))
    drawn("macro", out["macro"])

    check("missing run exit", missing_result.returncode == 2, "exit %d" % missing_result.returncode)
    check("missing run message", missing in missing_result.stderr, "the message does not name %s" % missing)
    check("missing run picture", not os.path.exists(missing_png), "%s written" % missing_png)

    if failures:
        print("FAILED: %s" % ", ".join(failures), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
