#!/usr/bin/python3
"""Turn a polydem particle frame (particles_NNNNNN.vtu from polydem-solve) into a members CSV for
clump_hopper.py.

usage: vtu_state.py particles_NNNNNN.vtu members.csv

The frame has one point per sub-sphere, at its world position. Each point carries its body's `id`,
`mass`, `velocity` and `angular_velocity`, and its own `radius`. The CSV therefore gives the exact
member geometry polydem uses, with no need to rebuild the body frame (compare clu_frame.py). The
first line is a comment with the frame's time, which clump_hopper.py starts from:

  # polydem frame time=<t> source=<path> bodies=<n>
  body,x,y,z,r,mass,vx,vy,vz,wx,wy,wz,cx,cy,cz

(cx,cy,cz is the body's centre of mass, repeated on each of its rows; clump_hopper.py only uses it to
report how far Yade's own clump centre lies from it.)

Frame 0 (particles_000000.vtu) is the initial state. A later frame (e.g. t = 0.95 s, just before the
gate opens) gives a settled bed, so the Yade timing can be taken on the representative part of the
run without Yade simulating the first second itself. Tangential contact history is not in the frame,
so it restarts from zero.

Needs VTK's Python module (on this machine it comes with Debian's python3-paraview, for /usr/bin/python3).
"""
import sys

import vtk
from vtk.util.numpy_support import vtk_to_numpy


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    src, out = argv[1], argv[2]
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(src)
    r.Update()
    g = r.GetOutput()
    n = g.GetNumberOfPoints()
    if n == 0:
        raise SystemExit("vtu_state: %s: no points (not a polydem particle frame?)" % src)
    pd = g.GetPointData()

    def arr(name):
        a = pd.GetArray(name)
        if a is None:
            raise SystemExit("vtu_state: %s: no point array '%s'" % (src, name))
        return vtk_to_numpy(a)

    pts = vtk_to_numpy(g.GetPoints().GetData())
    ids, rad, mass = arr("id"), arr("radius"), arr("mass")
    vel, ang, cen = arr("velocity"), arr("angular_velocity"), arr("center")
    t = g.GetFieldData().GetArray("time")
    t = float(t.GetValue(0)) if t is not None else 0.0
    nb = len(set(int(i) for i in ids))
    with open(out, "w") as f:
        f.write("# polydem frame time=%.17g source=%s bodies=%d\n" % (t, src, nb))
        f.write("body,x,y,z,r,mass,vx,vy,vz,wx,wy,wz,cx,cy,cz\n")
        for k in range(n):
            f.write("%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n"
                    % (ids[k], pts[k, 0], pts[k, 1], pts[k, 2], rad[k], mass[k],
                       vel[k, 0], vel[k, 1], vel[k, 2], ang[k, 0], ang[k, 1], ang[k, 2],
                       cen[k, 0], cen[k, 1], cen[k, 2]))
    sys.stderr.write("vtu_state: %s: t=%g s, %d bodies, %d sub-spheres -> %s\n" % (src, t, nb, n, out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
