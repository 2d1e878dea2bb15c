#!/usr/bin/env python3
"""Same-law comparison of polydem's Hertz-Mindlin with LIGGGHTS' `model hertz tangential history`.

One normal impact per row, a sphere pair head-on or a sphere on a flat wall, frictionless, no gravity, the
same sphere (25 mm, 950 kg/m^3), material (E, nu, e) and time step in both codes. Prints the restitution
(rebound over impact speed) and the contact duration (between the interpolated zero crossings of the
gap) of each code, with Hertz's undamped duration 2.9432 delta_max / v for scale.

  python3 bench/liggghts_hertz/compare.py [--build build] [--liggghts liggghts]

polydem's side is bench-hertz-impact (built from bench/liggghts_hertz/hertz_impact.cpp). LIGGGHTS runs
from a temporary directory that is removed afterwards.
"""
import argparse
import math
import os
import shutil
import subprocess
import sys
import tempfile

DIAMETER, DENSITY = 0.025, 950.0


def deck(kind, youngs, poisson, e, speed, dt, steps):
    r = DIAMETER / 2.0
    gap0 = 1e-5
    L = ["units si", "atom_style granular", "atom_modify map array", "boundary f f f", "newton off",
         "communicate single vel yes",
         "region box block -0.1 0.1 -0.1 0.1 -0.1 0.1 units box", "create_box 2 box",
         "neighbor 0.002 bin", "neigh_modify delay 0",
         "fix m1 all property/global youngsModulus peratomtype %.17g %.17g" % (youngs, youngs),
         "fix m2 all property/global poissonsRatio peratomtype %.17g %.17g" % (poisson, poisson),
         "fix m3 all property/global coefficientRestitution peratomtypepair 2 %.17g %.17g %.17g %.17g"
         % (e, e, e, e),
         "fix m4 all property/global coefficientFriction peratomtypepair 2 0 0 0 0",
         "pair_style gran model hertz tangential history", "pair_coeff * *",
         "timestep %.17g" % dt]
    if kind == "pair":
        L += ["create_atoms 1 single %.17g 0 0 units box" % (-r - gap0 / 2.0),
              "create_atoms 1 single %.17g 0 0 units box" % (r + gap0 / 2.0)]
    else:
        L += ["create_atoms 1 single 0.03 -0.01 %.17g units box" % (-0.05 + r + gap0),
              "fix floor all wall/gran model hertz tangential history primitive type 2 zplane -0.05"]
    L += ["set group all diameter %.17g density %.17g" % (DIAMETER, DENSITY),
          "group a1 id 1"]
    if kind == "pair":
        L += ["group a2 id 2", "velocity a1 set %.17g 0 0 units box" % (speed / 2.0),
              "velocity a2 set %.17g 0 0 units box" % (-speed / 2.0)]
        L += ["variable gap equal x[2]-x[1]-%.17g" % DIAMETER, "variable vrel equal vx[1]-vx[2]"]
    else:
        L += ["velocity a1 set 0 0 %.17g units box" % (-speed),
              "variable gap equal z[1]-%.17g" % (-0.05 + r), "variable vrel equal -vz[1]"]
    L += ["fix integr all nve/sphere",
          "thermo_style custom step v_gap v_vrel", "thermo_modify format float %.17g norm no", "thermo 1",
          "run %d" % steps]
    return "\n".join(L) + "\n"


def measure(rows, dt, speed):
    """rows: (step, gap, vrel) after each step; the interpolated crossings and the final speed ratio."""
    t_start = t_end = None
    prev = rows[0]
    for row in rows[1:]:
        (s0, g0, _), (s1, g1, _) = prev, row
        if g0 > 0.0 >= g1 and t_start is None:
            t_start = s1 * dt - dt * g1 / (g1 - g0)
        if g0 <= 0.0 < g1 and t_start is not None:
            t_end = s1 * dt - dt * g1 / (g1 - g0)
            return -row[2] / speed, t_end - t_start
        prev = row
    raise RuntimeError("the LIGGGHTS bodies did not separate")


def run_liggghts(exe, text, dt, speed):
    work = tempfile.mkdtemp(prefix="polydem_liggghts_hertz_")
    try:
        with open(os.path.join(work, "in.impact"), "w") as f:
            f.write(text)
        out = subprocess.run([exe, "-in", "in.impact", "-log", "none"], cwd=work, capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError("liggghts failed:\n" + out.stdout[-2000:] + out.stderr[-2000:])
        rows = []
        for line in out.stdout.splitlines():
            parts = line.split()
            if len(parts) == 3:
                try:
                    rows.append((int(parts[0]), float(parts[1]), float(parts[2])))
                except ValueError:
                    pass
        return measure(rows, dt, speed)
    finally:
        shutil.rmtree(work, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default="build")
    ap.add_argument("--liggghts", default="liggghts")
    ap.add_argument("--youngs", type=float, default=1e7)
    ap.add_argument("--poisson", type=float, default=0.3)
    a = ap.parse_args()
    bench = os.path.join(a.build, "bench", "bench-hertz-impact")
    if not os.access(bench, os.X_OK):
        sys.stderr.write("compare.py: %s not found; build it with cmake --build %s --target bench-hertz-impact\n"
                         % (bench, a.build))
        return 2
    if shutil.which(a.liggghts) is None:
        sys.stderr.write("compare.py: %s not found (Debian package liggghts)\n" % a.liggghts)
        return 2
    r = DIAMETER / 2.0
    m = DENSITY * 4.0 / 3.0 * math.pi * r ** 3
    e_star = a.youngs / (2.0 * (1.0 - a.poisson ** 2))
    print("%-5s %5s %6s %10s | %12s %12s | %12s %12s %12s | %8s %8s" % (
        "kind", "e", "v m/s", "dt s", "e polydem", "e LIGGGHTS", "t_c polydem", "t_c LIGGGHTS", "Hertz e=1",
        "de", "dt_c"))
    for kind in ("pair", "wall"):
        m_eff, r_eff = (m / 2.0, r / 2.0) if kind == "pair" else (m, r)
        for e in (0.5, 0.7, 0.9):
            for v in (0.5, 2.0):
                d_max = (15.0 * m_eff * v * v / (16.0 * e_star * math.sqrt(r_eff))) ** 0.4
                t_hertz = 2.9432 * d_max / v
                dt = t_hertz / 200.0
                steps = int(3.0 * t_hertz / dt) + 10
                p = subprocess.run([bench, "--kind", kind, "--youngs", repr(a.youngs), "--poisson", repr(a.poisson),
                                    "--restitution", repr(e), "--speed", repr(v), "--dt", repr(dt)],
                                   capture_output=True, text=True)
                if p.returncode != 0:
                    sys.stderr.write(p.stderr)
                    return 3
                f = p.stdout.split()
                e_p, t_p = float(f[1]), float(f[3])
                e_l, t_l = run_liggghts(a.liggghts, deck(kind, a.youngs, a.poisson, e, v, dt, steps), dt, v)
                print("%-5s %5.2f %6.2f %10.3e | %12.6f %12.6f | %12.6e %12.6e %12.6e | %8.1e %8.1e" % (
                    kind, e, v, dt, e_p, e_l, t_p, t_l, t_hertz, (e_p - e_l) / e_l, (t_p - t_l) / t_l))
    return 0


if __name__ == "__main__":
    sys.exit(main())
