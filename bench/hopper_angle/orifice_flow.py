#!/usr/bin/env pvpython
"""How the spheres cross the orifice: solid fraction, vertical speed and direction in the orifice layer.

usage: pvpython orifice_flow.py DIR --t1 S --t2 S [--every S] [--orifice A] [--layer H]

DIR is a polydem run or a LIGGGHTS deck run with --dump-every (see frames.py). In every frame from t1
to t2 (step --every, default 0.05 s) it takes the spheres whose centre is in the orifice layer: inside
the square |x|, |y| < A/2 (default A = 0.15 m) with z in [-H, H] (default H = d, one diameter either
side of the orifice plane). A rate through the plane is W = rho_p phi <-v_z> A^2, with phi the solid
fraction of the layer (sphere volume / layer volume, centres counted) and <-v_z> the mean downward
speed there. Printed per frame-averaged layer, as one JSON line:

  phi            solid fraction of the layer
  vz             mean downward speed, m/s
  w_layer        rho_p phi vz A^2, kg/s: the rate the layer carries (compare with the fitted rate)
  edge / centre  the same split into the outer ring (|x| or |y| beyond A/2 - d) and the inner square
  inflow_deg     mean angle of the velocity from the vertical of the spheres in the layer, degrees
                 (0: straight down), for the outer ring and the inner square

--density (default 950 kg/m^3) is the solid density rho_p.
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
    p.add_argument("dir")
    p.add_argument("--t1", type=float, required=True)
    p.add_argument("--t2", type=float, required=True)
    p.add_argument("--every", type=float, default=0.05)
    p.add_argument("--orifice", type=float, default=0.15)
    p.add_argument("--layer", type=float, help="half thickness H, m (default: one diameter)")
    p.add_argument("--density", type=float, default=950.0)
    a = p.parse_args()
    half = 0.5 * a.orifice
    n_frames = int(round((a.t2 - a.t1) / a.every)) + 1
    acc = {k: [] for k in ("all", "edge", "centre")}
    for k in range(n_frames):
        t = a.t1 + k * a.every
        _, c, rad, v = frames.frame(a.dir, t)
        d = 2.0 * float(rad.max())
        h = a.layer if a.layer else d
        inside = (np.abs(c[:, 0]) < half) & (np.abs(c[:, 1]) < half) & (np.abs(c[:, 2]) <= h)
        edge = inside & ((np.abs(c[:, 0]) > half - d) | (np.abs(c[:, 1]) > half - d))
        centre = inside & ~edge
        vol = 4.0 / 3.0 * math.pi * rad ** 3
        inner = max(a.orifice - 2 * d, 0.0)
        for key, sel, area in (("all", inside, a.orifice ** 2), ("edge", edge, a.orifice ** 2 - inner ** 2),
                               ("centre", centre, inner ** 2)):
            phi = float(vol[sel].sum()) / (area * 2 * h)
            vz = float(-v[sel, 2].mean()) if sel.any() else 0.0
            horiz = np.hypot(v[sel, 0], v[sel, 1])
            angle = float(np.degrees(np.arctan2(horiz, -v[sel, 2])).mean()) if sel.any() else 0.0
            acc[key].append((phi, vz, angle, area))
    out = {"dir": a.dir, "t1": a.t1, "t2": a.t2, "frames": n_frames}
    for key, vals in acc.items():
        phi = float(np.mean([x[0] for x in vals]))
        vz = float(np.mean([x[1] for x in vals]))
        out[key] = {"phi": phi, "vz": vz, "w_layer": a.density * phi * vz * vals[0][3],
                    "inflow_deg": float(np.mean([x[2] for x in vals]))}
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
