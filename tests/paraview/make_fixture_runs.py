"""Makes the small runs the ParaView render tests draw: design 1 with a sphere, a cluster (CLS1) and a
polyhedron (PS3) fill of a few dozen bodies, the gate opened early and the runs stopped soon after, so
all three take a few seconds; then `polydem-post zones` on the sphere run (thresholds lowered to its
size). The directory names follow the study convention (d<design>-<shape>), so WORK/runs is also a
results tree for grid.py.

    python3 make_fixture_runs.py --solve polydem-solve --post polydem-post --scene design1.cfg --work DIR
"""

import argparse
import os
import shutil
import subprocess
import sys
import time

FILLS = {"sphere": 0.3, "cls1": 0.06, "ps3": 0.06}  # kg: 39, 21 and 21 bodies
COMMON = ["--threads", "1", "-q", "--set", "hopper.gate_open_start=0.02", "--set", "hopper.gate_open_end=0.05",
          "--end-time", "0.3", "--frame-interval", "0.05"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--solve", required=True)
    parser.add_argument("--post", required=True)
    parser.add_argument("--scene", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    runs = os.path.join(args.work, "runs")
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(runs)
    for shape, mass in FILLS.items():
        start = time.time()
        out = os.path.join(runs, "d1-" + shape)
        subprocess.run([args.solve, args.scene, "--out", out, "--set", "particles.shape=" + shape,
                        "--set", "fill.mass=%g" % mass] + COMMON, check=True)
        print("%s: %.1f s" % (out, time.time() - start))
    subprocess.run([args.post, "zones", os.path.join(runs, "d1-sphere"), "--window-start", "0.05",
                    "--window-length", "0.25",
                    "--min-bodies", "10", "--min-occupancy", "0.1"], check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
