#!/usr/bin/python3
"""Write a seeded, jittered lattice of equal spheres as a CSV (x,y,z,radius; SI units).

This is a stand-in for the design-1 sphere fill when polydem's own initial state is not at hand:
~1930 spheres of radius 0.0125 m on a 0.0275 m lattice inside the 0.4 m x 0.2 m box, bottom layer
at z = 0.02 m. Each centre is jittered by at most --jitter in x, y and z, so with the default
spacing and jitter no two spheres overlap (gap 0.0025 m > 2 * 0.001 m) and none touches a wall.

Standard library only; runs with Debian's /usr/bin/python3.
"""
import argparse
import math
import random
import sys


def lattice(n, radius, spacing, jitter, z0, half_w, half_d, seed):
    """Return n (x, y, z) centres, filled layer by layer from z0 upwards, row by row in y, then x."""
    nx = int(math.floor((2.0 * (half_w - radius - jitter)) / spacing + 1e-9)) + 1
    ny = int(math.floor((2.0 * (half_d - radius - jitter)) / spacing + 1e-9)) + 1
    if nx < 1 or ny < 1:
        raise ValueError("box too small for one sphere")
    # centre the rows in the box
    x0 = -0.5 * (nx - 1) * spacing
    y0 = -0.5 * (ny - 1) * spacing
    rng = random.Random(seed)
    out = []
    k = 0
    while len(out) < n:
        for j in range(ny):
            for i in range(nx):
                if len(out) == n:
                    break
                x = x0 + i * spacing + rng.uniform(-jitter, jitter)
                y = y0 + j * spacing + rng.uniform(-jitter, jitter)
                z = z0 + k * spacing + rng.uniform(-jitter, jitter)
                out.append((x, y, z))
        k += 1
    return out, nx, ny, k


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out", help="output CSV path ('-' for stdout)")
    p.add_argument("--n", type=int, default=1930, help="number of spheres (default 1930)")
    p.add_argument("--radius", type=float, default=0.0125, help="sphere radius, m (default 0.0125)")
    p.add_argument("--spacing", type=float, default=0.0275, help="lattice spacing, m (default 0.0275)")
    p.add_argument("--jitter", type=float, default=0.001, help="max jitter per axis, m (default 0.001)")
    p.add_argument("--z0", type=float, default=0.02, help="z of the bottom layer, m (default 0.02)")
    p.add_argument("--width", type=float, default=0.4, help="box width in x, m (default 0.4)")
    p.add_argument("--depth", type=float, default=0.2, help="box depth in y, m (default 0.2)")
    p.add_argument("--seed", type=int, default=1, help="RNG seed (default 1)")
    a = p.parse_args(argv)
    if 2.0 * a.jitter >= a.spacing - 2.0 * a.radius:
        p.error("jitter too large: spheres could overlap")
    if a.z0 - a.jitter <= a.radius:
        p.error("z0 too low: spheres could touch the floor")
    pts, nx, ny, nz = lattice(a.n, a.radius, a.spacing, a.jitter, a.z0, 0.5 * a.width, 0.5 * a.depth, a.seed)
    f = sys.stdout if a.out == "-" else open(a.out, "w")
    try:
        f.write("x,y,z,radius\n")
        for x, y, z in pts:
            f.write("%.9g,%.9g,%.9g,%.9g\n" % (x, y, z, a.radius))
    finally:
        if f is not sys.stdout:
            f.close()
    top = max(z for _, _, z in pts)
    sys.stderr.write("lattice_csv: %d spheres, %d x %d per layer, %d layers, top centre z = %.4f m\n"
                     % (len(pts), nx, ny, nz, top))
    return 0


if __name__ == "__main__":
    sys.exit(main())
