"""Sphere positions at one time from a polydem run directory or a LIGGGHTS deck directory (pvpython).

spheres(DIR, t) -> (ids, centres (n x 3), radii), numpy arrays, and velocities(DIR, t) -> (ids,
velocities (n x 3)), for
  - a polydem run: the particle frame of run.pvd at time t (within 1e-9 s), arrays id, center, radius;
  - a LIGGGHTS deck from bench/liggghts/make_deck.py --dump-every N: dump/atoms.<round(t / dt)>.txt
    (columns id x y z vx vy vz), the radius from deck.json (one radius only).
Raises SystemExit(2) with the file named when the frame is missing. Spheres only (one point per body).
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np


def fail(msg):
    sys.stderr.write("%s: %s\n" % (os.path.basename(sys.argv[0]), msg))
    sys.exit(2)


def polydem_frame(d, t):
    pvd = os.path.join(d, "run.pvd")
    if not os.path.isfile(pvd):
        fail("%s: no such file" % pvd)
    files = [(float(e.get("timestep")), e.get("file")) for e in ET.parse(pvd).getroot().iter("DataSet")
             if e.get("part") == "0"]
    match = [f for (ft, f) in files if abs(ft - t) <= 1e-9 * max(1.0, abs(t))]
    if not match:
        fail("%s: no particle frame at t = %g s" % (pvd, t))
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
    from vtkmodules.util.numpy_support import vtk_to_numpy
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(d, match[0]))
    r.Update()
    pd = r.GetOutput().GetPointData()
    arrays = {}
    for name in ("id", "center", "radius", "velocity"):
        if pd.GetArray(name) is None:
            fail("%s: no %s array" % (match[0], name))
        arrays[name] = vtk_to_numpy(pd.GetArray(name))
    ids = arrays["id"].astype(np.int64)
    if len(np.unique(ids)) != len(ids):
        fail("%s: several points per body (clusters); spheres only" % match[0])
    return ids, arrays["center"].astype(float), arrays["radius"].astype(float), arrays["velocity"].astype(float)


def liggghts_frame(d, t):
    info = json.load(open(os.path.join(d, "deck.json")))
    step = round(t / info["dt"])
    path = os.path.join(d, "dump", "atoms.%d.txt" % step)
    if not os.path.isfile(path):
        fail("%s: no such file (make the deck with --dump-every dividing step %d)" % (path, step))
    if len(info["radii"]) != 1:
        fail("%s: several radii" % path)
    with open(path) as f:
        lines = f.read().splitlines()
    head = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[head].split()[2:]
    data = np.array([[float(x) for x in l.split()] for l in lines[head + 1:] if l.strip()]).reshape(-1, len(cols))
    c = data[:, [cols.index("x"), cols.index("y"), cols.index("z")]]
    v = data[:, [cols.index("vx"), cols.index("vy"), cols.index("vz")]]
    return data[:, cols.index("id")].astype(np.int64), c, np.full(len(c), info["radii"][0]), v


def frame(d, t):
    """(ids, centres, radii, velocities) at time t."""
    if os.path.isfile(os.path.join(d, "deck.json")):
        return liggghts_frame(d, t)
    return polydem_frame(d, t)


def spheres(d, t):
    return frame(d, t)[:3]


def hopper_angle(d):
    """hopper.hopper_angle_deg of a polydem run (run.json) or of the polydem run a deck came from."""
    rj = os.path.join(d, "run.json")
    if not os.path.isfile(rj):
        info = json.load(open(os.path.join(d, "deck.json")))
        walls = json.load(open(os.path.join(info["mesh_dir"], "walls.json")))
        rj = os.path.join(walls["run"], "run.json")
    return float(json.load(open(rj))["scene"]["hopper.hopper_angle_deg"])
