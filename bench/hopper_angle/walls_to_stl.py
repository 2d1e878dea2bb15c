#!/usr/bin/env pvpython
"""Write a polydem run's wall meshes as ASCII STL files, for a peer code (LIGGGHTS) in the same geometry.

usage: pvpython walls_to_stl.py RUN_DIR OUT_DIR

Reads RUN_DIR/walls_000000.vtu (the walls at t = 0) and the run's last walls frame. A wall whose
triangles moved between the two is a moving wall (the gate); every other wall is static. Writes to
OUT_DIR:
  static.stl        every static wall in one mesh (shared edges are shared: the peer sees the topology)
  wall_<id>.stl     each static wall alone (polydem's own split into walls)
  gate.stl          the moving wall at its t = 0 pose (exactly one moving wall is expected)
  walls.json        per wall: id, triangle count, bounds, moving or static; the gate's displacement

Triangles keep polydem's winding, so STL normals point into the hopper, as polydem's wall normals do.
Coordinates are written with 17 significant digits, so a shared vertex is bitwise the same in every
file. Exit code 2 with a message naming the file for a missing or unreadable frame.
"""
import json
import os
import sys

from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader


def fail(msg):
    sys.stderr.write("walls_to_stl: %s\n" % msg)
    sys.exit(2)


def read_walls(path):
    """{wall_id: [(p0, p1, p2), ...]} of the triangles in one walls_NNNNNN.vtu."""
    if not os.path.isfile(path):
        fail("%s: no such file" % path)
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    grid = r.GetOutput()
    ids = grid.GetCellData().GetArray("wall_id")
    if grid.GetNumberOfCells() == 0 or ids is None:
        fail("%s: no wall triangles with a wall_id cell array" % path)
    pts = grid.GetPoints()
    walls = {}
    for c in range(grid.GetNumberOfCells()):
        cell = grid.GetCell(c)
        if cell.GetNumberOfPoints() != 3:
            fail("%s: cell %d is not a triangle" % (path, c))
        tri = tuple(tuple(pts.GetPoint(cell.GetPointId(k))) for k in range(3))
        walls.setdefault(int(ids.GetValue(c)), []).append(tri)
    return walls


def normal(t):
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = t
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    n = (nx * nx + ny * ny + nz * nz) ** 0.5
    return (nx / n, ny / n, nz / n)


def write_stl(path, name, tris):
    with open(path, "w") as f:
        f.write("solid %s\n" % name)
        for t in tris:
            f.write("  facet normal %.17g %.17g %.17g\n    outer loop\n" % normal(t))
            for v in t:
                f.write("      vertex %.17g %.17g %.17g\n" % v)
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid %s\n" % name)


def bounds(tris):
    return [[min(v[k] for t in tris for v in t), max(v[k] for t in tris for v in t)] for k in range(3)]


def main():
    if len(sys.argv) != 3:
        fail("usage: pvpython walls_to_stl.py RUN_DIR OUT_DIR")
    run, out = sys.argv[1], sys.argv[2]
    frames = sorted(f for f in os.listdir(run) if f.startswith("walls_") and f.endswith(".vtu")) \
        if os.path.isdir(run) else []
    if len(frames) < 2:
        fail("%s: needs at least two walls_NNNNNN.vtu frames (the first and one after the gate moved)" % run)
    first = read_walls(os.path.join(run, frames[0]))
    last = read_walls(os.path.join(run, frames[-1]))
    if sorted(first) != sorted(last):
        fail("%s: %s and %s hold different walls" % (run, frames[0], frames[-1]))
    os.makedirs(out, exist_ok=True)
    info = {"run": os.path.abspath(run), "first_frame": frames[0], "last_frame": frames[-1], "walls": []}
    static, moving = [], []
    for wid in sorted(first):
        a, b = first[wid], last[wid]
        shift = [b[0][0][k] - a[0][0][k] for k in range(3)]
        moved = any(abs(s) > 0.0 for s in shift)
        info["walls"].append({"id": wid, "triangles": len(a), "bounds": bounds(a), "moving": moved,
                              "displacement_at_last_frame": shift})
        if moved:
            moving.append((wid, a, shift))
        else:
            static.extend(a)
            write_stl(os.path.join(out, "wall_%d.stl" % wid), "wall_%d" % wid, a)
    if len(moving) != 1:
        fail("%s: expected exactly one moving wall (the gate), found %d" % (run, len(moving)))
    write_stl(os.path.join(out, "static.stl"), "static", static)
    write_stl(os.path.join(out, "gate.stl"), "gate", moving[0][1])
    info["gate_id"] = moving[0][0]
    info["gate_displacement_at_last_frame"] = moving[0][2]
    info["static_bounds"] = bounds(static)
    with open(os.path.join(out, "walls.json"), "w") as f:
        json.dump(info, f, indent=1)
    sys.stderr.write("walls_to_stl: %s: %d static walls (%d triangles), gate wall %d -> %s\n"
                     % (run, len(first) - 1, len(static), moving[0][0], out))


if __name__ == "__main__":
    main()
