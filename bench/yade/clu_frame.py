#!/usr/bin/python3
"""Read a polydem cluster template (.clu) and put its sub-spheres in a body frame like polydem's.

polydem's loader (ClusterShape) moves a template to its body frame: the origin goes to the centre of mass
of the UNION of the sub-spheres, and the axes go along the principal axes, with the moments ascending.
Each eigenvector is given the sign that makes its largest component positive, the third axis is the
cross product of the first two, and the file axes are kept if all three moments agree within the
integration bound. The initial-state CSV of bench-sphere-hopper gives each body's centre of mass and a
quaternion (body -> world) in that frame. Placing a clump's members at
position + R(q) * offset therefore needs those body-frame offsets.

polydem does not export them, so this module recomputes them. The union's volume, centre of mass and
second moments come from cell-centre sampling on a regular grid; numpy does the work. The same
convention is then applied. There are three frames:

  principal  (default) union COM and principal axes, with polydem's sign rule. Where two moments are
             (nearly) equal, the axes in that plane are not determined by the shape; numpy's choice
             need not be polydem's. The result is then exact up to a rotation about the distinct axis.
             That is the case for all three committed templates; see README.md.
  file       union COM, with the file's axes.
  mean       mean of the raw sub-sphere centres, file axes: the simple approximation.

Usable on its own: `clu_frame.py meshes/cls1.clu [--frame F] [--cell M]` prints the mass properties and
the body-frame sub-spheres. It needs numpy (Debian python3-numpy, which yade already pulls in).
"""
import argparse
import sys

import numpy as np


def read_clu(path):
    """Sub-spheres of a .clu file as an (N, 4) array of x y z r in metres, and the optional bounding radius."""
    rows, bounding = [], None
    with open(path) as f:
        for lineno, raw in enumerate(f, 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            tok = line.split()
            if tok[0] == "bounding_radius":
                if len(tok) != 2 or bounding is not None or rows:
                    raise SystemExit("%s:%d: bad or late bounding_radius line" % (path, lineno))
                bounding = float(tok[1])
                continue
            if len(tok) != 4:
                raise SystemExit("%s:%d: expected 'x y z r', got %d fields" % (path, lineno, len(tok)))
            x, y, z, r = (float(t) for t in tok)
            if not r > 0.0:
                raise SystemExit("%s:%d: radius must be > 0" % (path, lineno))
            rows.append((x, y, z, r))
    if not rows:
        raise SystemExit("%s: no sub-spheres" % path)
    return np.array(rows, dtype=float), bounding


def union_mass_properties(spheres, cell=None, chunk=200000):
    """Volume, centroid and second-moment tensor J = int (|x|^2 I - x x^T) dV about the centroid, all
    per unit density, of the union of the spheres. Cell-centre sampling on a grid of cubes of side
    `cell`, by default 1/200 of the largest extent of the bounding box. Each cube carries its own
    moment (side^2/6 per axis), as a cube should."""
    c, r = spheres[:, :3], spheres[:, 3]
    lo, hi = (c - r[:, None]).min(axis=0), (c + r[:, None]).max(axis=0)
    if cell is None:
        cell = (hi - lo).max() / 200.0
    n = np.maximum(1, np.ceil((hi - lo) / cell).astype(int))
    axes = [lo[k] + (np.arange(n[k]) + 0.5) * cell for k in range(3)]
    dv = cell ** 3
    vol, s1, s2 = 0.0, np.zeros(3), np.zeros((3, 3))
    # x-slabs keep memory bounded: each slab is ny*nz points.
    ny, nz = len(axes[1]), len(axes[2])
    gy, gz = np.meshgrid(axes[1], axes[2], indexing="ij")
    gy, gz = gy.ravel(), gz.ravel()
    r2 = r * r
    for x in axes[0]:
        # spheres whose x-extent reaches this slab
        near = np.abs(c[:, 0] - x) < r
        if not near.any():
            continue
        cn, rn2 = c[near], r2[near]
        inside = np.zeros(ny * nz, dtype=bool)
        dx2 = (x - cn[:, 0]) ** 2
        for k in range(len(cn)):
            inside |= (gy - cn[k, 1]) ** 2 + (gz - cn[k, 2]) ** 2 < rn2[k] - dx2[k]
        if not inside.any():
            continue
        py, pz = gy[inside], gz[inside]
        m = len(py)
        p = np.column_stack((np.full(m, x), py, pz))
        vol += m * dv
        s1 += p.sum(axis=0) * dv
        s2 += p.T @ p * dv
    com = s1 / vol
    cov = s2 - vol * np.outer(com, com)  # int (x-com)(x-com)^T dV
    j = np.trace(cov) * np.eye(3) - cov + np.eye(3) * (vol * cell * cell / 6.0)
    return vol, com, j, cell


def polydem_axes(j, rel_tol):
    """Principal axes as polydem chooses them: columns = eigenvectors with the moments ascending, each of
    the first two with its largest-magnitude component positive, the third their cross product. The
    identity when all three moments agree within rel_tol (relative to the largest)."""
    w, v = np.linalg.eigh(j)
    if w.max() - w.min() <= rel_tol * w.max():
        return np.eye(3), np.diag(j).copy(), True
    v = v.copy()
    for k in range(2):
        at = int(np.argmax(np.abs(v[:, k])))
        if v[at, k] < 0.0:
            v[:, k] = -v[:, k]
    v[:, 2] = np.cross(v[:, 0], v[:, 1])
    return v, w, False


def body_frame(path, frame="principal", cell=None, density=950.0, degenerate_tol=1e-3):
    """Body-frame sub-spheres of the template and a dict describing the frame (mass properties etc.).

    Returns (offsets (N,3), radii (N,), info). Members go to world as pos + R(q) @ offset."""
    spheres, bounding = read_clu(path)
    vol, com, j, used_cell = union_mass_properties(spheres, cell)
    w_all = np.linalg.eigvalsh(j)
    # relative gaps between consecutive ascending moments: which pair (if any) is degenerate
    gaps = [(w_all[1] - w_all[0]) / w_all[2], (w_all[2] - w_all[1]) / w_all[2]]
    if frame == "principal":
        axes, moments, kept = polydem_axes(j, degenerate_tol)
        origin = com
    elif frame == "file":
        axes, moments, kept, origin = np.eye(3), np.diag(j).copy(), True, com
    elif frame == "mean":
        axes, moments, kept, origin = np.eye(3), np.diag(j).copy(), True, spheres[:, :3].mean(axis=0)
    else:
        raise ValueError("frame must be principal, file or mean")
    offsets = (spheres[:, :3] - origin) @ axes  # = axes^T (c - origin), row-wise
    radii = spheres[:, 3]
    info = {
        "template": path,
        "frame": frame,
        "sub_spheres": len(radii),
        "cell_m": used_cell,
        "union_volume_m3": vol,
        "mass_kg": density * vol,
        "density": density,
        "com_file_frame_m": com.tolist(),
        "mean_of_centres_m": spheres[:, :3].mean(axis=0).tolist(),
        "origin_file_frame_m": np.asarray(origin).tolist(),
        "principal_inertia_kg_m2": (density * w_all).tolist(),
        "frame_axis_moments_kg_m2": (density * np.asarray(moments)).tolist(),
        "moment_gaps_rel": gaps,
        "axes_kept": kept,
        "axes": axes.tolist(),
        "bounding_radius_about_origin_m": float((np.linalg.norm(offsets, axis=1) + radii).max()),
        "file_bounding_radius_m": bounding,
    }
    return offsets, radii, info


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("clu")
    p.add_argument("--frame", default="principal", choices=("principal", "file", "mean"))
    p.add_argument("--cell", type=float, default=None, help="sampling cell side, m (default: extent / 200)")
    p.add_argument("--density", type=float, default=950.0)
    a = p.parse_args(argv)
    off, rad, info = body_frame(a.clu, a.frame, a.cell, a.density)
    for k, v in info.items():
        print("# %s: %s" % (k, v))
    print("# body-frame sub-spheres: x y z r (m)")
    for o, r in zip(off, rad):
        print("%.9e %.9e %.9e %.9e" % (o[0], o[1], o[2], r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
