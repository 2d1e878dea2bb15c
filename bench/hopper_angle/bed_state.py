#!/usr/bin/env pvpython
"""Settled-bed figures of one frame: how high the bed sits and how densely it packs above the orifice.

usage: pvpython bed_state.py DIR --time T [--box X0 X1 Y0 Y1 Z0 Z1] [--grid H]

DIR is a polydem run directory (run.pvd and its particle frames; the frame at time T within 1e-9 s)
or a LIGGGHTS deck directory from bench/liggghts/make_deck.py run with --dump-every (deck.json and
dump/atoms.<step>.txt; the dump at step round(T / dt)). Spheres only. Prints one JSON line:

  time           s
  bodies         spheres in the hopper (centre at or above z = -r, the probe)
  zcm            m, mean centre height of those spheres
  z_top          m, mean centre height of the highest 5 % of them (the free surface)
  packing_fraction  solid fraction inside the box, from a regular grid of sample points (spacing H,
                 default 1 mm): the fraction of points inside some sphere. Exact to the grid, with no
                 counting noise from spheres cut by the box faces.
  coordination   mean number of neighbours closer than 1.01 d (touching, to the overlaps of a
                 settled bed) of the spheres whose centre is in the box
  box            the box, m (default: x, y in [-0.07, 0.07], z in [0.03, 0.2], above the orifice
                 inside every hopper of the sweep)

Exit code 2 with the file named for a missing frame or file.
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


def packing(c, rad, box, h):
    x0, x1, y0, y1, z0, z1 = box
    xs = np.arange(x0 + h / 2, x1, h)
    ys = np.arange(y0 + h / 2, y1, h)
    zs = np.arange(z0 + h / 2, z1, h)
    inside = np.zeros((len(xs), len(ys), len(zs)), dtype=bool)
    for (px, py, pz), r in zip(c, rad):
        if px + r < x0 or px - r > x1 or py + r < y0 or py - r > y1 or pz + r < z0 or pz - r > z1:
            continue
        ix = np.nonzero(np.abs(xs - px) < r)[0]
        iy = np.nonzero(np.abs(ys - py) < r)[0]
        iz = np.nonzero(np.abs(zs - pz) < r)[0]
        if not len(ix) or not len(iy) or not len(iz):
            continue
        dx = (xs[ix] - px)[:, None, None]
        dy = (ys[iy] - py)[None, :, None]
        dz = (zs[iz] - pz)[None, None, :]
        sub = dx * dx + dy * dy + dz * dz < r * r
        inside[ix[0]:ix[-1] + 1, iy[0]:iy[-1] + 1, iz[0]:iz[-1] + 1] |= sub
    return float(inside.mean())


def coordination(c, rad, box):
    x0, x1, y0, y1, z0, z1 = box
    sel = (c[:, 0] >= x0) & (c[:, 0] <= x1) & (c[:, 1] >= y0) & (c[:, 1] <= y1) & (c[:, 2] >= z0) & (c[:, 2] <= z1)
    if not sel.any():
        return float("nan")
    d = 2.0 * float(rad.max())
    dist = np.linalg.norm(c[sel][:, None, :] - c[None, :, :], axis=2)
    return float(((dist < 1.01 * d).sum(axis=1) - 1).mean())


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir")
    p.add_argument("--time", type=float, required=True)
    p.add_argument("--box", type=float, nargs=6, default=[-0.07, 0.07, -0.07, 0.07, 0.03, 0.2])
    p.add_argument("--grid", type=float, default=1e-3)
    a = p.parse_args()
    _, c, rad = frames.spheres(a.dir, a.time)
    keep = c[:, 2] >= -rad
    c, rad = c[keep], rad[keep]
    z = np.sort(c[:, 2])
    top = z[-max(1, int(math.ceil(0.05 * len(z)))):]
    print(json.dumps({"time": a.time, "bodies": int(len(c)), "zcm": float(c[:, 2].mean()),
                      "z_top": float(top.mean()), "packing_fraction": packing(c, rad, a.box, a.grid),
                      "coordination": coordination(c, rad, a.box),
                      "box": a.box}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
