#!/usr/bin/env pvpython
"""Where the flow comes from in one polydem sphere run: the stagnant zone beside the orifice and its angle.

usage: pvpython flow_zones.py DIR --t1 S --t2 S [--still M]

DIR is a polydem run or a LIGGGHTS deck run with --dump-every (see frames.py). Matches bodies by id between the frames at t1 and t2 (both during steady discharge). A body still in
the hopper at t2 that moved less than --still (default 5 mm = d / 5) is stagnant; over half a second of
discharge the free surface drops by several centimetres, so what stays put is the dead zone. In bins of
one diameter along |x| beyond the orifice edge (x = +-a, both sides folded together, all y), the top
of the dead zone is the height of the highest stagnant body centre in the bin, measured from the
hopper wall beneath it (z = 0 for the flat floor, (|x| - a) tan(alpha) on a slope) plus its radius.
The dead-zone boundary angle phi_d is the least-squares slope through the orifice edge of
(top height above z = 0) against (|x| - a), as an angle from the horizontal: the Rose-Tanaka phi_d.

Prints one JSON line: t1, t2, bodies, stagnant (count, fraction), bins [[|x| - a, top z, wall z,
stagnant count]], phi_d_deg, and the stagnant layer thickness over the wall per bin.
"""
import argparse
import json
import math
import os
import sys

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import frames  # noqa: E402


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run")
    p.add_argument("--t1", type=float, required=True)
    p.add_argument("--t2", type=float, required=True)
    p.add_argument("--still", type=float, default=5e-3, help="m (default 5e-3)")
    p.add_argument("--orifice", type=float, default=0.15, help="orifice side in x, m (default 0.15)")
    p.add_argument("--width", type=float, default=0.4, help="box width W in x, m (default 0.4)")
    a = p.parse_args()
    alpha = frames.hopper_angle(a.run)
    half_o, half_w = 0.5 * a.orifice, 0.5 * a.width

    def by_id(t):
        ids, c, rad = frames.spheres(a.run, t)
        return {int(i): (p, r) for i, p, r in zip(ids, c, rad)}

    f1, f2 = by_id(a.t1), by_id(a.t2)
    common = [i for i in f2 if i in f1 and f2[i][0][2] >= -f2[i][1]]
    if not common:
        frames.fail("%s: no body in the hopper at both times" % a.run)
    pos = np.array([f2[i][0] for i in common])
    rad = np.array([f2[i][1] for i in common])
    moved = np.array([np.linalg.norm(f2[i][0] - f1[i][0]) for i in common])
    still = moved < a.still
    d = 2.0 * float(rad.max())
    tan_a = math.tan(math.radians(alpha))
    bins = []
    u = np.abs(pos[:, 0]) - half_o  # distance beyond the orifice edge, m
    for k in range(int(math.floor((half_w - half_o) / d))):
        lo, hi = k * d, (k + 1) * d
        sel = still & (u >= lo) & (u < hi)
        mid = 0.5 * (lo + hi)
        wall_z = mid * tan_a
        if sel.sum() == 0:
            bins.append([mid, None, wall_z, 0])
            continue
        top = float((pos[sel, 2] + rad[sel]).max())
        bins.append([mid, top, wall_z, int(sel.sum())])
    pts = [(b[0], b[1]) for b in bins if b[1] is not None]
    phi = None
    if len(pts) >= 2:
        x = np.array([q[0] for q in pts])
        z = np.array([q[1] for q in pts])
        phi = math.degrees(math.atan(float((x * z).sum() / (x * x).sum())))
    print(json.dumps({"run": a.run, "angle_deg": alpha, "t1": a.t1, "t2": a.t2, "bodies": len(common),
                      "stagnant": int(still.sum()), "stagnant_fraction": float(still.mean()),
                      "bins": bins, "phi_d_deg": phi,
                      "layer_over_wall": [[b[0], (b[1] - b[2]) if b[1] is not None else 0.0] for b in bins]}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
