#!/usr/bin/env python3
"""Measures polydem's speed per shape in a settled bed, for the study's time estimate.

For each shape, a small design-1 fill (--fill-kg) settles with the gate shut for --settle seconds; the
speed is the body-steps done over the next --window seconds of simulated time divided by the processor
time they took, read from run.json's frame timeline (one row per frame; the frame interval is the
window). Processor time, because on a shared machine the wall clock also counts other processes' turns;
the wall-clock figure is recorded beside it.
Per-body cost in a settled bed barely depends on its size, so the small fill stands in for 15 kg; the
flowing bed after the gate opens costs somewhat more per body-step (more collisions), which the
estimate does not model. Prints one line per shape and writes the figures as JSON (--out), with the
machine's load average at the start of each measurement: on a shared machine speeds move with it.

usage: study/measure_speeds.py [--solver build/solver/polydem-solve] [--out study/speeds.json]
                               [--shapes sphere,cls1,...] [--fill-kg 1.0] [--settle 0.4] [--window 0.05]
                               [--threads 1]
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

SHAPES = ["sphere", "cls1", "cls2", "cls3", "ps1", "ps2", "ps3"]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(here)
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--solver", default=os.path.join(root, "build/solver/polydem-solve"))
    parser.add_argument("--scene", default=os.path.join(root, "hoppers/design1.cfg"))
    parser.add_argument("--out", default=os.path.join(here, "speeds.json"))
    parser.add_argument("--shapes", default=",".join(SHAPES))
    parser.add_argument("--fill-kg", type=float, default=1.0)
    parser.add_argument("--settle", type=float, default=0.4, help="s of settling before the window")
    parser.add_argument("--window", type=float, default=0.05, help="s of simulated time measured")
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()

    results = {}
    if os.path.exists(args.out):
        with open(args.out) as f:
            results = json.load(f).get("shapes", {})
    work = tempfile.mkdtemp(prefix="polydem-speeds-")
    try:
        for shape in args.shapes.split(","):
            load = os.getloadavg()[0]
            out = os.path.join(work, shape)
            command = [args.solver, args.scene, "--quiet", "--threads", str(args.threads), "--out", out,
                       "--set", "particles.shape=" + shape, "--set", "fill.mass=%g" % args.fill_kg,
                       "--set", "stop.enabled=false", "--set", "hopper.gate_open_start=1000",
                       "--set", "hopper.gate_open_end=1001",
                       "--set", "output.frame_interval=%r" % args.window,
                       "--set", "time.end_time=%r" % (args.settle + args.window)]
            started = time.time()
            subprocess.run(command, check=True)
            with open(os.path.join(out, "run.json")) as f:
                run = json.load(f)
            rows = run["frame_timeline"]["rows"]  # time_s, wall_s, cpu_s, steps, body_steps, bodies
            before = min(rows, key=lambda r: abs(r[0] - args.settle))
            after = rows[-1]
            # Processor time, not wall time: on a shared machine (or under nice) the wall clock also
            # counts the time other processes held the cores.
            speed = (after[4] - before[4]) / (after[2] - before[2])
            wall_speed = (after[4] - before[4]) / (after[1] - before[1])
            results[shape] = {
                "body_steps_per_second": speed,
                "body_steps_per_wall_second": wall_speed,
                "bodies": after[5],
                "time_step_s": run["time_step_s"],
                "threads": run["threads"],
                "fill_kg": args.fill_kg,
                "window_s": [before[0], after[0]],
                "load_average_1min": load,
                "measured_at_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(started)),
            }
            print("%-7s %9.0f body-steps per CPU second (%.0f per wall second; %d bodies, dt %.3g s, "
                  "%d thread(s), load %.1f)" % (shape, speed, wall_speed, after[5], run["time_step_s"],
                                                run["threads"], load), flush=True)
            shutil.rmtree(out)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    with open(args.out, "w") as f:
        # Shapes measured by earlier calls are kept, so the bed, window and threads belong to each entry.
        json.dump({"what": "polydem body-steps per processor second in a settled design-1 bed, per shape "
                           "(study/measure_speeds.py); each entry says its bed, window, threads and load",
                   "shapes": results}, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    sys.exit(main())
