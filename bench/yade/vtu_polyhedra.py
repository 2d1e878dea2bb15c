#!/usr/bin/python3
"""Turn a polydem particle frame of polyhedra (particles_NNNNNN.vtu from polydem-solve) into a bodies CSV
for polyhedron_hopper.py.

usage: vtu_polyhedra.py particles_NNNNNN.vtu bodies.csv

In the frame each polyhedron body is one VTK_POLYHEDRON cell on its own world vertices, and every point
carries its body's `id`, `template`, `mass`, `center`, `orientation` (unit quaternion w,x,y,z, body ->
world), `velocity` and `angular_velocity`. The CSV has one row per body with those values and the
body's world vertices, so Yade gets exactly polydem's geometry without rebuilding any body frame:

  # polydem frame time=<t> source=<path> bodies=<n>
  body,template,mass,cx,cy,cz,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,nv,x0,y0,z0,x1,y1,z1,...

(nv vertices follow; a frame mixing templates gives rows of different lengths.) The vertices are read
from each cell's point list. Frame 0 is the initial state; a later frame (e.g. t = 0.95 s, the settled
bed just before the gate opens) lets Yade be timed on the representative part of the run. Tangential
contact history is not in the frame, so it restarts from zero.

Needs VTK's Python module (on this machine it comes with Debian's python3-paraview, for /usr/bin/python3).
"""
import sys

import vtk
from vtk.util.numpy_support import vtk_to_numpy

VTK_POLYHEDRON = 42


def main(argv):
    if len(argv) != 3:
        sys.stderr.write(__doc__)
        return 2
    src, out = argv[1], argv[2]
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(src)
    r.Update()
    g = r.GetOutput()
    if g is None or g.GetNumberOfCells() == 0:
        raise SystemExit("vtu_polyhedra: %s: no cells (not a polydem particle frame?)" % src)
    pd = g.GetPointData()

    def arr(name):
        a = pd.GetArray(name)
        if a is None:
            raise SystemExit("vtu_polyhedra: %s: no point array '%s'" % (src, name))
        return vtk_to_numpy(a)

    pts = vtk_to_numpy(g.GetPoints().GetData())
    ids, tpl, mass = arr("id"), arr("template"), arr("mass")
    cen, ori, vel, ang = arr("center"), arr("orientation"), arr("velocity"), arr("angular_velocity")
    t = g.GetFieldData().GetArray("time")
    t = float(t.GetValue(0)) if t is not None else 0.0
    ncell = g.GetNumberOfCells()
    idl = vtk.vtkIdList()
    skipped = 0
    rows = []
    for c in range(ncell):
        if g.GetCellType(c) != VTK_POLYHEDRON:
            skipped += 1  # e.g. spheres in a mixed frame: not handled here
            continue
        g.GetCellPoints(c, idl)
        pids = [idl.GetId(k) for k in range(idl.GetNumberOfIds())]
        p0 = pids[0]
        if any(int(ids[p]) != int(ids[p0]) for p in pids):
            raise SystemExit("vtu_polyhedra: %s: cell %d spans several body ids" % (src, c))
        rows.append((int(ids[p0]), int(tpl[p0]), float(mass[p0]), cen[p0], ori[p0], vel[p0], ang[p0],
                     [pts[p] for p in pids]))
    if not rows:
        raise SystemExit("vtu_polyhedra: %s: no VTK_POLYHEDRON cells" % src)
    with open(out, "w") as f:
        f.write("# polydem frame time=%.17g source=%s bodies=%d\n" % (t, src, len(rows)))
        nv = len(rows[0][7])
        f.write("body,template,mass,cx,cy,cz,qw,qx,qy,qz,vx,vy,vz,wx,wy,wz,nv,"
                + ",".join("x%d,y%d,z%d" % (k, k, k) for k in range(nv)) + "\n")
        for (bid, tp, m, c, q, v, w, verts) in rows:
            vals = [m] + list(c) + list(q) + list(v) + list(w)
            f.write("%d,%d," % (bid, tp) + ",".join("%.17g" % x for x in vals) + ",%d," % len(verts)
                    + ",".join("%.17g,%.17g,%.17g" % (p[0], p[1], p[2]) for p in verts) + "\n")
    sys.stderr.write("vtu_polyhedra: %s: t=%g s, %d polyhedra%s -> %s\n"
                     % (src, t, len(rows), (", %d other cells skipped" % skipped) if skipped else "", out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
