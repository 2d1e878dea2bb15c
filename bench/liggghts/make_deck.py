#!/usr/bin/python3
"""Write a LIGGGHTS 3.8 input deck for a polydem sphere fill (settle + gate + discharge).

Input: a CSV of initial spheres with a header line `x,y,z,radius` (SI units, one sphere per row).
Output directory gets:
  in.liggghts      the input deck (run it from inside the directory)
  particles.data   read_data file (atom_style granular: id type diameter density x y z)
  walls.stl        the four box sides, z = 0 .. height
  floor.stl        the floor with the square orifice (conforming triangulation, no T-junctions)
  gate.stl         the gate plate under the orifice
  deck.json        every parameter used, for the run script and for the record

With --mesh-dir DIR the walls come from polydem's own wall mesh instead (written by
bench/hopper_angle/walls_to_stl.py from a run's walls frames): DIR/static.stl (every static wall in
one mesh; with --split-walls one mesh per polydem wall, DIR/wall_<id>.stl) and DIR/gate.stl, and the
gate travel from DIR/walls.json. That is how a sloped hopper is run in the same geometry.

The thermo output carries `v_inhop`, the number of spheres whose centre is at or above --probe-z
(default: minus the largest radius, polydem's "in the hopper" probe), every --thermo steps; see
mass_curve.py.

Contact law: `model hooke/stiffness tangential history` with k_n, k_t given directly and the normal
dashpot derived from e for each type pair's reduced mass (see README.md). Spheres of different
radius get different atom types so that e is exact for every pair; the wall material is the last
type.

Standard library only; runs with Debian's /usr/bin/python3.
"""
import argparse
import csv
import json
import math
import os
import shutil
import sys


# ----------------------------------------------------------------------------- geometry

def rect_tris(p00, p10, p11, p01):
    """Two triangles of the quad p00-p10-p11-p01 (counter-clockwise seen from the normal side)."""
    return [(p00, p10, p11), (p00, p11, p01)]


def box_sides(half_w, half_d, z0, z1):
    """Four vertical side walls, normals pointing into the box."""
    a, b = half_w, half_d
    tris = []
    # x = -a (normal +x), x = +a (normal -x), y = -b (normal +y), y = +b (normal -y)
    tris += rect_tris((-a, -b, z0), (-a, b, z0), (-a, b, z1), (-a, -b, z1))
    tris += rect_tris((a, b, z0), (a, -b, z0), (a, -b, z1), (a, b, z1))
    tris += rect_tris((a, -b, z0), (-a, -b, z0), (-a, -b, z1), (a, -b, z1))
    tris += rect_tris((-a, b, z0), (a, b, z0), (a, b, z1), (-a, b, z1))
    return tris


def floor_with_hole(half_w, half_d, half_o, z):
    """Floor plate [-half_w,half_w]x[-half_d,half_d] minus the square hole [-half_o,half_o]^2.

    A 4x4 vertex grid, 3x3 cells minus the centre cell, so every interior edge is shared by exactly
    two triangles (LIGGGHTS builds edge/corner contacts from the mesh topology; T-junctions would
    leave spurious open edges on a flat floor). Normals point up (+z).
    """
    xs = [-half_w, -half_o, half_o, half_w]
    ys = [-half_d, -half_o, half_o, half_d]
    tris = []
    for i in range(3):
        for j in range(3):
            if i == 1 and j == 1:
                continue  # the orifice
            tris += rect_tris((xs[i], ys[j], z), (xs[i + 1], ys[j], z),
                              (xs[i + 1], ys[j + 1], z), (xs[i], ys[j + 1], z))
    return tris


def plate(x0, x1, y0, y1, z):
    return rect_tris((x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z))


def normal(t):
    (ax, ay, az), (bx, by, bz), (cx, cy, cz) = t
    ux, uy, uz = bx - ax, by - ay, bz - az
    vx, vy, vz = cx - ax, cy - ay, cz - az
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    n = math.sqrt(nx * nx + ny * ny + nz * nz)
    return (nx / n, ny / n, nz / n)


def write_stl(path, name, tris):
    with open(path, "w") as f:
        f.write("solid %s\n" % name)
        for t in tris:
            f.write("  facet normal %.9g %.9g %.9g\n    outer loop\n" % normal(t))
            for v in t:
                f.write("      vertex %.9g %.9g %.9g\n" % v)
            f.write("    endloop\n  endfacet\n")
        f.write("endsolid %s\n" % name)


# ----------------------------------------------------------------------------- contact parameters

def damping_ratio(e):
    """zeta = -ln e / sqrt(pi^2 + ln^2 e) (the damping ratio that gives restitution e for a linear spring-dashpot)."""
    le = math.log(e)
    return -le / math.sqrt(math.pi ** 2 + le * le)


def gamman_per_mass(kn, e, meff):
    """LIGGGHTS hooke/stiffness 'gamman' (absolute_damping off): the dashpot is meff * gamman, so
    gamman = c_n / meff = 2 zeta sqrt(kn / meff), with c_n = 2 zeta sqrt(meff kn) (eq. E2)."""
    return 2.0 * damping_ratio(e) * math.sqrt(kn / meff)


def matrix_line(fix_id, name, mat):
    n = len(mat)
    vals = " ".join("%.10g" % v for row in mat for v in row)
    return "fix %s all property/global %s peratomtypepair %d %s" % (fix_id, name, n, vals)


# ----------------------------------------------------------------------------- input

def read_csv(path):
    spheres = []
    with open(path, newline="") as f:
        r = csv.reader(f)
        header = [h.strip().lower() for h in next(r)]
        try:
            ix, iy, iz, ir = (header.index(k) for k in ("x", "y", "z", "radius"))
        except ValueError:
            raise SystemExit("make_deck: %s: header must have x,y,z,radius (got %s)" % (path, ",".join(header)))
        for row in r:
            if not row or not "".join(row).strip():
                continue
            spheres.append((float(row[ix]), float(row[iy]), float(row[iz]), float(row[ir])))
    if not spheres:
        raise SystemExit("make_deck: %s: no spheres" % path)
    return spheres


def parse_grid(grid, ranks):
    if grid == "x" or ranks == 1:
        return (ranks, 1, 1)
    if grid == "auto":
        return None  # no processors command: LIGGGHTS picks the grid
    parts = grid.lower().split("x")
    if len(parts) != 3:
        raise SystemExit("make_deck: --grid must be x, auto or PxQxR (e.g. 2x1x1)")
    g = tuple(int(p) for p in parts)
    if g[0] * g[1] * g[2] != ranks:
        raise SystemExit("make_deck: --grid %s does not multiply to --ranks %d" % (grid, ranks))
    return g


# ----------------------------------------------------------------------------- main

def read_mesh_dir(mesh_dir, split):
    """Static wall meshes, the gate mesh and walls.json of a walls_to_stl.py output directory."""
    jpath = os.path.join(mesh_dir, "walls.json")
    try:
        info = json.load(open(jpath))
    except (OSError, ValueError) as e:
        raise SystemExit("make_deck: %s: cannot read (%s); write it with bench/hopper_angle/walls_to_stl.py" % (jpath, e))
    if split:
        static = [os.path.join(mesh_dir, "wall_%d.stl" % w["id"]) for w in info["walls"] if not w["moving"]]
    else:
        static = [os.path.join(mesh_dir, "static.stl")]
    gate = os.path.join(mesh_dir, "gate.stl")
    for f in static + [gate]:
        if not os.path.isfile(f):
            raise SystemExit("make_deck: %s: missing (walls_to_stl.py writes it)" % f)
    shift = info["gate_displacement_at_last_frame"]
    if shift[0] <= 0.0 or shift[1] != 0.0 or shift[2] != 0.0:
        raise SystemExit("make_deck: %s: gate displacement %s is not a travel in +x" % (jpath, shift))
    return static, gate, info


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="initial spheres: header x,y,z,radius, SI units")
    p.add_argument("outdir", help="directory to write the deck into (created)")
    p.add_argument("--steps", type=int, default=150000, help="total time steps (default 150000 = 1.5 s)")
    p.add_argument("--ranks", type=int, default=1, help="MPI ranks the deck is meant for (default 1)")
    p.add_argument("--grid", default="x",
                   help="processor grid: 'x' = RANKS x 1 x 1 (default; split along x), 'auto' = LIGGGHTS' "
                        "own choice (splits the long z axis), or PxQxR")
    p.add_argument("--dt", type=float, default=1e-5, help="time step, s (default 1e-5)")
    p.add_argument("--density", type=float, default=950.0, help="particle density, kg/m^3 (default 950)")
    p.add_argument("--kn", type=float, default=1e5, help="normal stiffness, N/m (default 1e5)")
    p.add_argument("--kt-ratio", type=float, default=2.0 / 7.0, help="k_t / k_n (default 2/7)")
    p.add_argument("--e-pp", type=float, default=0.7, help="restitution particle-particle (default 0.7)")
    p.add_argument("--e-pw", type=float, default=0.7, help="restitution particle-wall (default 0.7)")
    p.add_argument("--mu-pp", type=float, default=0.3, help="friction particle-particle (default 0.3)")
    p.add_argument("--mu-pw", type=float, default=0.3, help="friction particle-wall (default 0.3)")
    p.add_argument("--gravity", type=float, default=9.81, help="gravity, m/s^2, along -z (default 9.81)")
    p.add_argument("--skin", type=float, default=2.5e-3, help="neighbour skin, m (default 2.5e-3)")
    p.add_argument("--width", type=float, default=0.4, help="box width W in x, m (default 0.4)")
    p.add_argument("--depth", type=float, default=0.2, help="box depth D in y, m (default 0.2)")
    p.add_argument("--height", type=float, default=1.0, help="wall height, m (default 1.0)")
    p.add_argument("--orifice", type=float, default=0.15, help="square orifice side, m (default 0.15)")
    p.add_argument("--gate-half", type=float, default=0.085, help="gate plate half side, m (default 0.085)")
    p.add_argument("--gate-z", type=float, default=-0.0005, help="gate plate z, m (default -0.0005)")
    p.add_argument("--gate-start", type=float, default=1.0, help="gate starts to slide at, s (default 1.0)")
    p.add_argument("--gate-end", type=float, default=1.2, help="gate stops at, s (default 1.2)")
    p.add_argument("--gate-travel", type=float, default=0.17, help="gate travel in +x, m (default 0.17)")
    p.add_argument("--sink-z", type=float, default=-0.1, help="particles below this z are deleted (default -0.1)")
    p.add_argument("--thermo", type=int, default=10000, help="thermo output every N steps (default 10000)")
    p.add_argument("--mesh-dir", help="walls from polydem's wall mesh: DIR/static.stl and DIR/gate.stl from "
                                      "bench/hopper_angle/walls_to_stl.py (the gate travel comes from DIR/walls.json)")
    p.add_argument("--split-walls", action="store_true",
                   help="with --mesh-dir: one LIGGGHTS mesh per polydem wall (DIR/wall_<id>.stl) instead of one "
                        "static mesh, so LIGGGHTS does not see the edges shared between walls")
    p.add_argument("--probe-z", type=float,
                   help="thermo column v_inhop counts spheres with centre z >= this, m (default: -largest radius)")
    p.add_argument("--limit-force", action="store_true",
                   help="add limitForce on (no attractive normal force at the end of a contact); off by default")
    p.add_argument("--dump-every", type=int, default=0,
                   help="VERIFICATION ONLY: dump atoms and the gate mesh every N steps into dump/ (default 0 = none)")
    a = p.parse_args(argv)

    spheres = read_csv(a.csv)
    grid = parse_grid(a.grid, a.ranks)
    half_w, half_d, half_o = 0.5 * a.width, 0.5 * a.depth, 0.5 * a.orifice
    if a.split_walls and not a.mesh_dir:
        raise SystemExit("make_deck: --split-walls needs --mesh-dir")
    mesh_info = None
    if a.mesh_dir:
        static_files, gate_file, mesh_info = read_mesh_dir(a.mesh_dir, a.split_walls)
        (sx0, sx1), (sy0, sy1), (sz0, sz1) = mesh_info["static_bounds"]
        gate_bounds = next(w["bounds"] for w in mesh_info["walls"] if w["moving"])
        a.gate_travel = mesh_info["gate_displacement_at_last_frame"][0]
        a.gate_half = gate_bounds[0][1]
        a.gate_z = gate_bounds[2][0]
        half_w, half_d = max(-sx0, sx1), max(-sy0, sy1)
        a.height = sz1
    probe_z = a.probe_z if a.probe_z is not None else -max(s[3] for s in spheres)

    # --- atom types: one per distinct radius (exact reduced masses per pair); wall is the last type
    radii = sorted(set(round(s[3], 12) for s in spheres))
    if len(radii) > 16:
        raise SystemExit("make_deck: %d distinct radii; this deck maps one atom type per radius (max 16)" % len(radii))
    type_of = {r: i + 1 for i, r in enumerate(radii)}
    ntypes = len(radii) + 1
    wall_type = ntypes
    mass = [a.density * 4.0 / 3.0 * math.pi * r ** 3 for r in radii]

    kn = [[a.kn] * ntypes for _ in range(ntypes)]
    kt = [[a.kn * a.kt_ratio] * ntypes for _ in range(ntypes)]
    gt = [[0.0] * ntypes for _ in range(ntypes)]
    gn = [[0.0] * ntypes for _ in range(ntypes)]
    mu = [[a.mu_pw] * ntypes for _ in range(ntypes)]
    meff_table = {}
    for i in range(ntypes):
        for j in range(ntypes):
            wi, wj = i == wall_type - 1, j == wall_type - 1
            if wi and wj:
                continue  # wall-wall: never used
            if wi or wj:
                m = mass[j] if wi else mass[i]  # LIGGGHTS wall contact: meff = particle mass
                gn[i][j] = gamman_per_mass(a.kn, a.e_pw, m)
                mu[i][j] = a.mu_pw
            else:
                m = mass[i] * mass[j] / (mass[i] + mass[j])
                gn[i][j] = gamman_per_mass(a.kn, a.e_pp, m)
                mu[i][j] = a.mu_pp
            meff_table["%d-%d" % (i + 1, j + 1)] = m

    # --- simulation box: symmetric in x so a 2 x 1 x 1 split cuts at x = 0 through the middle of
    #     the particles; wide enough to hold the gate at the end of its travel; z from the sink up.
    margin = 0.01
    gate_x_end = a.gate_half + a.gate_travel
    xb = max(half_w, gate_x_end) + margin
    yb = max(half_d, a.gate_half) + margin
    zlo, zhi = a.sink_z, a.height + margin
    for (x, y, z, r) in spheres:
        # With a polydem mesh the fill came from polydem inside its own walls; check the bounding box only.
        if not (-half_w + r <= x <= half_w - r and -half_d + r <= y <= half_d - r and z - r >= 0.0 and z < zhi):
            raise SystemExit("make_deck: sphere at (%g,%g,%g) r=%g is not inside the box" % (x, y, z, r))

    os.makedirs(a.outdir, exist_ok=True)
    od = a.outdir

    # --- meshes: (LIGGGHTS mesh id, file name in the deck directory)
    if mesh_info:
        meshes = []
        for k, f in enumerate(static_files):
            name = "static%d" % k if a.split_walls else "static"
            shutil.copyfile(f, os.path.join(od, name + ".stl"))
            meshes.append(name)
        shutil.copyfile(gate_file, os.path.join(od, "gate.stl"))
        meshes.append("gate")
    else:
        write_stl(os.path.join(od, "walls.stl"), "walls", box_sides(half_w, half_d, 0.0, a.height))
        write_stl(os.path.join(od, "floor.stl"), "floor", floor_with_hole(half_w, half_d, half_o, 0.0))
        g = a.gate_half
        write_stl(os.path.join(od, "gate.stl"), "gate", plate(-g, g, -g, g, a.gate_z))
        meshes = ["walls", "floor", "gate"]

    # --- data file
    with open(os.path.join(od, "particles.data"), "w") as f:
        f.write("LIGGGHTS data file, design-1 sphere fill, from %s\n\n" % os.path.basename(a.csv))
        f.write("%d atoms\n%d atom types\n\n" % (len(spheres), ntypes))
        f.write("%.9g %.9g xlo xhi\n%.9g %.9g ylo yhi\n%.9g %.9g zlo zhi\n\n" % (-xb, xb, -yb, yb, zlo, zhi))
        f.write("Atoms\n\n")
        for k, (x, y, z, r) in enumerate(spheres, 1):
            f.write("%d %d %.9g %.9g %.9g %.9g %.9g\n" % (k, type_of[round(r, 12)], 2.0 * r, a.density, x, y, z))

    # --- run segments: settle | gate sliding | discharge
    n_open = int(round(a.gate_start / a.dt))
    n_stop = int(round(a.gate_end / a.dt))
    v_gate = a.gate_travel / (a.gate_end - a.gate_start)
    segments = []  # (name, steps, command before it)
    s0 = min(a.steps, n_open)
    if s0 > 0:
        segments.append(("settle", s0, None))
    s1 = min(a.steps, n_stop) - n_open
    if s1 > 0:
        segments.append(("gate", s1, "fix gatemove all move/mesh mesh gate linear %.10g 0.0 0.0" % v_gate))
    s2 = a.steps - n_stop
    if s2 > 0:
        segments.append(("discharge", s2, "unfix gatemove"))

    model_kw = "tangential_damping off" + (" limitForce on" if a.limit_force else "")
    L = []
    w = L.append
    w("# LIGGGHTS-PUBLIC 3.8 deck written by bench/liggghts/make_deck.py -- design-1 sphere fill")
    w("# %d spheres, %d steps of %g s, %d rank(s), processors %s"
      % (len(spheres), a.steps, a.dt, a.ranks, "%d %d %d" % grid if grid else "(LIGGGHTS default)"))
    w("# k_n=%g N/m  k_t=%g N/m  e_pp=%g e_pw=%g  mu_pp=%g mu_pw=%g  no tangential damping, no rolling friction"
      % (a.kn, a.kn * a.kt_ratio, a.e_pp, a.e_pw, a.mu_pp, a.mu_pw))
    w("")
    w("units           si")
    w("atom_style      granular")
    w("atom_modify     map array")
    w("boundary        f f f")
    w("newton          off")
    w("communicate     single vel yes")
    if grid and a.ranks > 1:
        w("processors      %d %d %d" % grid)
    w("")
    w("read_data       particles.data")
    w("")
    w("neighbor        %.10g bin" % a.skin)
    w("neigh_modify    delay 0")
    w("")
    w("# type %d = wall material; types 1..%d = sphere radii %s" % (wall_type, len(radii), " ".join("%g" % r for r in radii)))
    w("# gamman = c_n / m_eff = 2 zeta sqrt(k_n / m_eff), zeta = -ln e / sqrt(pi^2 + ln^2 e); "
      "m_eff = m_i m_j/(m_i+m_j) for spheres, m_i for walls")
    w(matrix_line("m1", "kn", kn))
    w(matrix_line("m2", "kt", kt))
    w(matrix_line("m3", "gamman", gn))
    w(matrix_line("m4", "gammat", gt))
    w(matrix_line("m5", "coefficientFriction", mu))
    w("")
    w("pair_style      gran model hooke/stiffness tangential history %s" % model_kw)
    w("pair_coeff      * *")
    w("")
    w("timestep        %.17g" % a.dt)
    w("fix             grav all gravity %.10g vector 0.0 0.0 -1.0" % a.gravity)
    w("")
    for m in meshes:
        w("fix             %s all mesh/surface file %s.stl type %d" % (m, m, wall_type))
    w("fix             meshwall all wall/gran model hooke/stiffness tangential history "
      "mesh n_meshes %d meshes %s %s" % (len(meshes), " ".join(meshes), model_kw))
    w("")
    w("fix             integr all nve/sphere")
    w("")
    w("# sink: boundary f -- an atom whose centre leaves the box (z < %g) is dropped at the next "
      "re-neighbouring; 'lost ignore' keeps the run going" % zlo)
    w("# hopper probe: spheres whose centre is at or above z = %.10g (polydem: not yet discharged)" % probe_z)
    w("region          inhop block INF INF INF INF %.10g INF units box" % probe_z)
    w("variable        inhop equal count(all,inhop)")
    w("thermo_style    custom step atoms ke v_inhop")
    w("thermo          %d" % a.thermo)
    w("thermo_modify   lost ignore norm no")
    if a.dump_every > 0:
        w("")
        w("# VERIFICATION ONLY (not for timing)")
        w("shell           mkdir dump")
        w("dump            datoms all custom %d dump/atoms.*.txt id x y z vx vy vz" % a.dump_every)
        w("dump            dgate all mesh/stl %d dump/gate*.stl gate" % a.dump_every)
    for name, n, cmd in segments:
        w("")
        w("# --- segment: %s" % name)
        if cmd:
            w(cmd)
        w("run             %d" % n)
    w("")
    with open(os.path.join(od, "in.liggghts"), "w") as f:
        f.write("\n".join(L))

    info = {
        "particles_initial": len(spheres),
        "steps": a.steps,
        "ranks": a.ranks,
        "processors": list(grid) if grid else "default",
        "dt": a.dt,
        "segments": [[n, s] for n, s, _ in segments],
        "kn": a.kn, "kt": a.kn * a.kt_ratio, "e_pp": a.e_pp, "e_pw": a.e_pw, "mu_pp": a.mu_pp, "mu_pw": a.mu_pw,
        "density": a.density, "radii": radii, "masses": mass, "gravity": a.gravity, "skin": a.skin,
        "gamman": gn, "meff": meff_table, "damping_ratio_pp": damping_ratio(a.e_pp),
        "limit_force": a.limit_force, "box": [[-xb, xb], [-yb, yb], [zlo, zhi]],
        "gate": {"half": a.gate_half, "z": a.gate_z, "start": a.gate_start, "end": a.gate_end,
                 "travel": a.gate_travel, "speed": v_gate},
        "orifice": a.orifice, "sink_z": a.sink_z, "dump_every": a.dump_every,
        "meshes": meshes, "mesh_dir": os.path.abspath(a.mesh_dir) if a.mesh_dir else None,
        "split_walls": a.split_walls, "probe_z": probe_z, "thermo": a.thermo,
    }
    with open(os.path.join(od, "deck.json"), "w") as f:
        json.dump(info, f, indent=1)
    sys.stderr.write("make_deck: %s: %d spheres, %d types, %d steps in %s, processors %s\n"
                     % (od, len(spheres), ntypes, a.steps, "+".join("%s:%d" % (n, s) for n, s, _ in segments),
                        "%dx%dx%d" % grid if grid else "default"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
