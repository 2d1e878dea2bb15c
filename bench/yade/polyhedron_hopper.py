# Yade script (run it with yade, not python): the design-1 polyhedron fill (settle, gate, discharge) with
# Yade's polyhedra (CGAL), from a polydem frame.
#
#   yade -n -jTHREADS -x polyhedron_hopper.py BODIES_CSV --steps S --dt DT [options]
#
# BODIES_CSV comes from vtu_polyhedra.py: one row per body with its world vertices, mass, velocity and
# angular velocity, taken from a polydem frame (particles_NNNNNN.vtu); the run starts at the frame's time.
# Each body becomes polyhedra_utils.polyhedra(material, v=world vertices): Yade takes the convex hull,
# puts the body at its centroid in its principal frame and computes mass and inertia from the volume.
# Walls, floor and gate are facets (Ig2_Facet_Polyhedra_PolyhedraGeom extrudes each facet into a prism).
#
# Contact law: Law2_PolyhedraGeom_PolyhedraPhys_Volumetric, F_n = k_V * V_overlap (volumePower = 1), with
# k_V = E1 E2 / (E1 + E2) in N/m^3, and a linear tangential spring k_t = (E1 nu1)(E2 nu2) / (E1 nu1 + E2 nu2)
# in N/m, Coulomb cap mu |F_n|. It has NO normal damping (e = 1 apart from friction). The stiffness is
# mapped from polydem's linear k_n (N/m) at a flat face-face contact of area A: V = A * depth, so
# k_V = k_n / A; both materials equal, so E = 2 k_V, and nu = k_t / k_V (see README.md). A defaults to
# V_body^(2/3), the face area of a cube.
#
# The run is split into segments of --sample-every steps (and at the gate times). Between segments, outside
# the timing, the script counts the interactions: potential (AABB overlap), real (Ig2 evaluated), and
# touching (overlap volume > 0: the ones that get a force), pairs and facets apart. The cost per contact
# per step is the loop time over the touching contacts summed over the steps (sampled counts x steps).
#
# Prints one line (the first six fields are the contract, as for bench/liggghts and clump_hopper.py):
#   yade threads=N steps=S particles_initial=P loop_seconds=X particle_steps_per_s=Y peak_rss_mb=Z ...
import argparse
import math
import resource
import sys
import time

from yade import O, log, polyhedra_utils, utils  # noqa: E402
from yade.wrapper import (  # noqa: E402
    Bo1_Facet_Aabb, Bo1_Polyhedra_Aabb, ForceResetter, Ig2_Facet_Polyhedra_PolyhedraGeom,
    Ig2_Polyhedra_Polyhedra_PolyhedraGeom, InsertionSortCollider, InteractionLoop,
    Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys, Law2_PolyhedraGeom_PolyhedraPhys_Volumetric, NewtonIntegrator,
    PolyhedraMat, PyRunner)
from yade.minieigenHP import Quaternion, Vector3  # noqa: E402

# Polyhedra_support.cpp's do_intersect() logs "Unhandled switch case:0" (WARN) for every contacting pair
# and every step; that would flood the output and cost time. Raise the level of that logger (and of the
# polyhedra classes) to ERROR. The names are those of yade.log.getAllLevels() in 2023.02a.
QUIET_LOGGERS = ("Polyhedra_support.cpp", "Ig2_Polyhedra_Polyhedra_PolyhedraGeom", "Ig2_Facet_Polyhedra_PolyhedraGeom",
                 "Law2_PolyhedraGeom_PolyhedraPhys_Volumetric", "Polyhedra", "InsertionSortCollider")


def parse(argv):
    p = argparse.ArgumentParser(prog="polyhedron_hopper.py", description="Yade polyhedron hopper benchmark (run under yade)")
    p.add_argument("state", help="bodies CSV from vtu_polyhedra.py")
    p.add_argument("--steps", type=int, required=True, help="time steps to run (timed)")
    p.add_argument("--dt", type=float, required=True, help="time step, s (use polydem's: time.dt = auto prints it)")
    p.add_argument("--density", type=float, default=950.0)
    p.add_argument("--kn", type=float, default=1e5, help="polydem's linear normal stiffness, N/m (pp and pw)")
    p.add_argument("--kt-ratio", type=float, default=2.0 / 7.0)
    p.add_argument("--contact-area", type=float, default=0.0,
                   help="area A, m^2, of the face contact used to map k_n to Yade's volumetric k_V = k_n / A "
                        "(default 0 = V_body^(2/3) of the first body: the face area of a cube)")
    p.add_argument("--mu", type=float, default=0.3, help="friction coefficient, pp and pw")
    p.add_argument("--damping", type=float, default=0.0,
                   help="NewtonIntegrator (non-viscous, Cundall) damping; default 0. The volumetric law itself has none")
    p.add_argument("--gravity", type=float, default=9.81)
    p.add_argument("--width", type=float, default=0.4)
    p.add_argument("--depth", type=float, default=0.2)
    p.add_argument("--height", type=float, default=1.0)
    p.add_argument("--orifice", type=float, default=0.15)
    p.add_argument("--gate-half", type=float, default=0.085)
    p.add_argument("--gate-z", type=float, default=-0.0005)
    p.add_argument("--gate-start", type=float, default=1.0)
    p.add_argument("--gate-end", type=float, default=1.2)
    p.add_argument("--gate-travel", type=float, default=0.17)
    p.add_argument("--sink-z", type=float, default=-0.1)
    p.add_argument("--sink-every", type=int, default=100, help="sink check / particle count every N steps (default 100)")
    p.add_argument("--verlet", type=float, default=0.0,
                   help="InsertionSortCollider.verletDist, m (default 0: exact AABBs, a collider run every step; the "
                        "fastest measured, see README.md). Yade's own default (negative, a fraction of the smallest "
                        "sphere radius) also becomes 0 without spheres")
    p.add_argument("--warmup", type=int, default=1,
                   help="steps run before the timed steps and not counted (default 1: the collider's first full sort "
                        "and the creation of every potential interaction)")
    p.add_argument("--sample-every", type=int, default=100,
                   help="count interactions every N steps, outside the timing (default 100)")
    p.add_argument("--report-every", type=float, default=0.0,
                   help="VERIFICATION ONLY: print count, z range, gate x and contacts every T s of simulated time")
    p.add_argument("--check-overlaps", action="store_true",
                   help="VERIFICATION ONLY: run one step, print the contacts present at the start and exit")
    p.add_argument("--check-contact", action="store_true",
                   help="VERIFICATION ONLY: with the first body of the CSV as a template, two head-on face impacts at "
                        "1 m/s (body on a floor facet, body on body; no gravity): print contact time, rebound "
                        "speed and deepest face-equivalent overlap against the linear k_n model, and exit")
    p.add_argument("--timing", action="store_true",
                   help="DIAGNOSTIC: print yade.timing.stats() after the run (engine times are always recorded)")
    p.add_argument("--no-engine-times", action="store_true",
                   help="do not set O.timingEnabled (the per-engine wall times, and the InteractionLoop cost per "
                        "contact, are then not reported)")
    p.add_argument("--limit", type=int, default=0, help="TESTING ONLY: use the first N bodies of the CSV")
    p.add_argument("--log-level", default="ERROR", choices=("TRACE", "DEBUG", "INFO", "WARN", "ERROR", "FATAL"),
                   help="level of the polyhedra loggers (default ERROR: silences the per-contact warning)")
    return p.parse_args(argv)


def read_state(path, limit):
    """Returns (t0, rows): rows = [(body_id, template, mass, centre, q(wxyz), v, w, [vertices])]."""
    t0 = 0.0
    rows = []
    with open(path) as f:
        line = f.readline()
        while line.startswith("#"):
            for tok in line[1:].split():
                if tok.startswith("time="):
                    t0 = float(tok[5:])
            line = f.readline()
        head = [h.strip().lower() for h in line.split(",")]
        if head[:17] != ["body", "template", "mass", "cx", "cy", "cz", "qw", "qx", "qy", "qz", "vx", "vy", "vz",
                         "wx", "wy", "wz", "nv"]:
            raise SystemExit("polyhedron_hopper: %s: not a vtu_polyhedra.py CSV (header %s...)" % (path, ",".join(head[:6])))
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            if limit and len(rows) >= limit:
                break
            t = line.split(",")
            v = [float(x) for x in t[2:16]]
            nv = int(t[16])
            xyz = [float(x) for x in t[17:17 + 3 * nv]]
            verts = [(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]) for k in range(nv)]
            rows.append((int(t[0]), int(t[1]), v[0], tuple(v[1:4]), tuple(v[4:8]), tuple(v[8:11]), tuple(v[11:14]), verts))
    if not rows:
        raise SystemExit("polyhedron_hopper: %s: no bodies" % path)
    return t0, rows


def rect(x0, x1, y0, y1, z):
    return [((x0, y0, z), (x1, y0, z), (x1, y1, z)), ((x0, y0, z), (x1, y1, z), (x0, y1, z))]


def wall_triangles(a, gate_shift=0.0):
    """The same 8 + 16 + 2 triangles as clump_hopper.py: box sides, floor with the orifice, gate."""
    hw, hd, ho = 0.5 * a.width, 0.5 * a.depth, 0.5 * a.orifice
    h = a.height
    sides = [
        ((-hw, -hd, 0), (-hw, hd, 0), (-hw, hd, h)), ((-hw, -hd, 0), (-hw, hd, h), (-hw, -hd, h)),
        ((hw, -hd, 0), (hw, hd, 0), (hw, hd, h)), ((hw, -hd, 0), (hw, hd, h), (hw, -hd, h)),
        ((-hw, -hd, 0), (hw, -hd, 0), (hw, -hd, h)), ((-hw, -hd, 0), (hw, -hd, h), (-hw, -hd, h)),
        ((-hw, hd, 0), (hw, hd, 0), (hw, hd, h)), ((-hw, hd, 0), (hw, hd, h), (-hw, hd, h)),
    ]
    xs, ys = (-hw, -ho, ho, hw), (-hd, -ho, ho, hd)
    floor = []
    for i in range(3):
        for j in range(3):
            if (i, j) != (1, 1):
                floor += rect(xs[i], xs[i + 1], ys[j], ys[j + 1], 0.0)
    g = a.gate_half
    gate = rect(-g + gate_shift, g + gate_shift, -g, g, a.gate_z)
    return sides, floor, gate


def version():
    try:
        import yade.config
        return yade.config.version
    except Exception:  # pragma: no cover
        return "unknown"


def check_contact(a, mat, body, area):
    """Impacts at 1 m/s, no gravity, with the body in polydem's body frame (the frame's orientation undone;
    for the cube that is the mesh frame, so the impact is face on): t_c and e against the linear model
    (undamped here: the volumetric law has no dashpot), deepest overlap as V / A against v sqrt(m_eff / k_n)."""
    c, q, verts = body[3], body[4], body[7]
    qi = Quaternion(q[0], q[1], q[2], q[3]).conjugate()
    local = [tuple(qi * (Vector3(*v) - Vector3(*c))) for v in verts]
    low = -min(v[2] for v in local)  # the body's extent below its centroid (a face, for an axis-aligned cube)
    for pair in (False, True):
        O.reset()
        O.materials.append(mat)
        b = polyhedra_utils.polyhedra(mat, v=[(x, y, z + low + 1e-5) for (x, y, z) in local])
        b.state.vel = Vector3(0, 0, -1)
        if pair:  # a copy mirrored below z = 0, moving up: 2 m/s closing speed
            o = polyhedra_utils.polyhedra(mat, v=[(x, y, -z - low - 1e-5) for (x, y, z) in local])
            o.state.vel = Vector3(0, 0, 1)
            O.bodies.append([b, o])
        else:
            O.bodies.append(b)
            O.bodies.append(utils.facet(((-0.1, -0.1, 0), (0.1, -0.1, 0), (0, 0.1, 0)), material=mat, fixed=True))
        O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Polyhedra_Aabb(), Bo1_Facet_Aabb()], verletDist=0),
                     InteractionLoop([Ig2_Polyhedra_Polyhedra_PolyhedraGeom(), Ig2_Facet_Polyhedra_PolyhedraGeom()],
                                     [Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys()],
                                     [Law2_PolyhedraGeom_PolyhedraPhys_Volumetric()]),
                     NewtonIntegrator(damping=0.0, gravity=(0, 0, 0))]
        O.dt = a.dt
        t_in = t_out = None
        deepest = 0.0
        for _ in range(200000):
            O.run(1, True)
            vols = [i.geom.penetrationVolume for i in O.interactions.all(True)
                    if i.geom.equivalentPenetrationDepth > 1e-18 and i.geom.penetrationVolume > 0]
            if vols and t_in is None:
                t_in = O.time
            if vols:
                deepest = max(deepest, max(vols) / area)
            if t_in is not None and not vols:
                t_out = O.time
                break
        m_eff = b.state.mass / 2 if pair else b.state.mass
        v_rel = 2.0 if pair else 1.0
        print("yade check_contact %s t_c_ms=%.4g target_undamped_ms=%.4g e=%.4f deepest_face_equiv_um=%.4g "
              "target_um=%.4g mass_g=%.6g body_frame_z_extent_mm=%.4g"
              % ("body-body" if pair else "body-facet", 1e3 * (t_out - t_in) if t_out else float("nan"),
                 1e3 * math.pi * math.sqrt(m_eff / a.kn), abs(b.state.vel[2]) / 1.0, 1e6 * deepest,
                 1e6 * v_rel * math.sqrt(m_eff / a.kn), 1e3 * b.state.mass, 2e3 * low))
    return 0


def main(argv):
    a = parse(argv)
    for name in QUIET_LOGGERS:
        log.setLevel(name, getattr(log, a.log_level))
    t_setup = time.perf_counter()
    load_before = open("/proc/loadavg").read().split()[0]
    t_start, bodies = read_state(a.state, a.limit)

    # ---- material: one PolyhedraMat for particles and walls (Ip2 puts the two in series: E/2, E nu / 2)
    vol0 = polyhedra_utils.polyhedra(PolyhedraMat(density=a.density), v=bodies[0][7]).shape.GetVolume()
    area = a.contact_area if a.contact_area > 0 else vol0 ** (2.0 / 3.0)
    k_vol = a.kn / area  # N/m^3 per contact
    k_t = a.kn * a.kt_ratio  # N/m per contact
    young = 2.0 * k_vol
    poisson = k_t / k_vol
    mat = PolyhedraMat(young=young, poisson=poisson, density=a.density, frictionAngle=math.atan(a.mu),
                       label="cubes_and_walls")
    O.materials.append(mat)
    print("yade_params contact_area_m2=%.6g k_V_N_per_m3=%.6g k_t_N_per_m=%.6g young=%.6g poisson=%.6g mu=%g "
          "volumePower=1 normal_damping=none newton_damping=%g" % (area, k_vol, k_t, young, poisson, a.mu, a.damping))

    if a.check_contact:
        return check_contact(a, mat, bodies[0], area)

    # ---- walls; a start state after the gate began to move puts the gate where it is at t_start
    v_gate = a.gate_travel / (a.gate_end - a.gate_start)
    gate_shift = v_gate * (min(max(t_start, a.gate_start), a.gate_end) - a.gate_start)
    sides, floor, gate = wall_triangles(a, gate_shift)
    wall_ids = O.bodies.append([utils.facet(t, material=mat, fixed=True) for t in sides + floor])
    gate_ids = O.bodies.append([utils.facet(t, material=mat, fixed=True) for t in gate])
    gate_x0 = sum(O.bodies[g].state.pos[0] for g in gate_ids) / len(gate_ids)
    fixed_ids = set(wall_ids) | set(gate_ids)

    # ---- polyhedra on polydem's world vertices
    t_build = time.perf_counter()
    poly_ids = []
    vert_err = 0.0
    for k, (_, _, _, c, _, v, w, verts) in enumerate(bodies):
        b = polyhedra_utils.polyhedra(mat, v=verts)
        b.state.vel, b.state.angVel = Vector3(*v), Vector3(*w)
        poly_ids.append(O.bodies.append(b))
        if k == 0:  # check: Yade's body rebuilt in world coordinates gives polydem's vertices back
            st = O.bodies[poly_ids[0]].state
            world = [st.pos + st.ori * x for x in O.bodies[poly_ids[0]].shape.v]
            vert_err = max(min((p - Vector3(*q)).norm() for p in world) for q in verts)
    t_build = time.perf_counter() - t_build
    b0 = O.bodies[poly_ids[0]]
    mass_polydem, mass_yade = bodies[0][2], b0.state.mass
    com_shift = (b0.state.pos - Vector3(*bodies[0][3])).norm()

    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Polyhedra_Aabb(), Bo1_Facet_Aabb()], verletDist=a.verlet),
        InteractionLoop([Ig2_Polyhedra_Polyhedra_PolyhedraGeom(), Ig2_Facet_Polyhedra_PolyhedraGeom()],
                        [Ip2_PolyhedraMat_PolyhedraMat_PolyhedraPhys()],
                        [Law2_PolyhedraGeom_PolyhedraPhys_Volumetric()]),
        NewtonIntegrator(damping=a.damping, gravity=(0.0, 0.0, -a.gravity)),
        PyRunner(iterPeriod=a.sink_every, command="_sink()", label="sinkRunner"),
    ]
    O.dt = a.dt

    live = set(poly_ids)
    acc = {"ps": 0.0, "last": 0, "sink_s": 0.0, "sunk": 0}

    def count_to_now():
        it = O.iter
        acc["ps"] += float(len(live)) * (it - acc["last"])
        acc["last"] = it

    def sink():
        t0 = time.perf_counter()
        count_to_now()
        gone = [i for i in live if O.bodies[i].state.pos[2] < a.sink_z]
        for i in gone:
            O.bodies.erase(i)
            live.discard(i)
        acc["sunk"] += len(gone)
        acc["sink_s"] += time.perf_counter() - t0

    import __main__
    __main__._sink = sink

    def count_interactions():
        """(potential, real pp, real pw, touching pp, touching pw, max equivalent depth of pp, m)."""
        pot = rpp = rpw = tpp = tpw = 0
        deepest = 0.0
        for i in O.interactions.all(False):  # every interaction, potential ones included
            pot += 1
            if not i.isReal:
                continue
            wall = i.id1 in fixed_ids or i.id2 in fixed_ids
            g = i.geom
            touching = g.equivalentPenetrationDepth > 1e-18 and g.penetrationVolume > 0
            if wall:
                rpw += 1
                tpw += touching
            else:
                rpp += 1
                tpp += touching
                if touching:
                    deepest = max(deepest, g.penetrationVolume / area)  # face-contact equivalent depth
        return pot, rpp, rpw, tpp, tpw, deepest

    if a.check_overlaps:
        O.run(1, True)
        pot, rpp, rpw, tpp, tpw, deepest = count_interactions()
        print("yade check_overlaps bodies=%d potential=%d real_pp=%d real_pw=%d touching_pp=%d touching_pw=%d "
              "deepest_face_equiv_m=%.3g mass_polydem_g=%.6g mass_yade_g=%.6g com_shift_um=%.3g vertex_err_um=%.3g"
              % (len(poly_ids), pot, rpp, rpw, tpp, tpw, deepest, 1e3 * mass_polydem, 1e3 * mass_yade,
                 1e6 * com_shift, 1e6 * vert_err))
        return 0

    # ---- segments: the warm-up, then pieces of --sample-every steps, cut at the gate times
    n_open = int(round((a.gate_start - t_start) / a.dt))
    n_stop = int(round((a.gate_end - t_start) / a.dt))
    total = a.warmup + a.steps
    cuts = {0, a.warmup, total}
    for n in (n_open, n_stop):
        if 0 < n < total:
            cuts.add(n)
    cuts.update(range(a.warmup, total, max(1, a.sample_every)))
    report_k = max(1, int(round(a.report_every / a.dt))) if a.report_every > 0 else 0
    if report_k:
        cuts.update(range(report_k, total, report_k))
    cuts = sorted(cuts)
    setup_s = time.perf_counter() - t_setup

    def set_gate(vx):
        for g in gate_ids:
            O.bodies[g].state.vel = Vector3(vx, 0.0, 0.0)

    def report(c):
        zs = [O.bodies[i].state.pos[2] for i in live]
        gx = sum(O.bodies[g].state.pos[0] for g in gate_ids) / len(gate_ids) - gate_x0 + gate_shift
        print("yade_report t=%.5f iter=%d particles=%d z_min=%.4f z_mean=%.4f z_max=%.4f gate_x=[%.4f,%.4f] "
              "potential=%d real_pp=%d real_pw=%d touching_pp=%d touching_pw=%d deepest_face_equiv_mm=%.4f"
              % (t_start + O.time, O.iter, len(live), min(zs) if zs else float("nan"),
                 sum(zs) / len(zs) if zs else float("nan"), max(zs) if zs else float("nan"),
                 gx - a.gate_half, gx + a.gate_half, c[0], c[1], c[2], c[3], c[4], 1e3 * c[5]))
        sys.stdout.flush()

    if not a.no_engine_times:
        O.timingEnabled = True
    loop_s = warm_s = 0.0
    # contact-steps: each segment's steps times the mean of the counts at its two ends (trapezoid)
    sums = {"pot": 0.0, "rpp": 0.0, "rpw": 0.0, "tpp": 0.0, "tpw": 0.0}
    prev = None
    samples = []
    engine_base = None
    loop_cpu = 0.0

    def cpu_now():
        r = resource.getrusage(resource.RUSAGE_SELF)
        return r.ru_utime + r.ru_stime

    for s0, s1 in zip(cuts, cuts[1:]):
        set_gate(v_gate if n_open <= s0 < n_stop else 0.0)
        c0 = cpu_now()
        t0 = time.perf_counter()
        O.run(s1 - s0, True)
        dt_wall = time.perf_counter() - t0
        if s1 > a.warmup:
            loop_cpu += cpu_now() - c0
        if s1 <= a.warmup:
            warm_s += dt_wall
            if s1 == a.warmup:
                count_to_now()
                acc["ps"] = 0.0
                prev = count_interactions()
                samples.append(prev)
                engine_base = [e.execTime for e in O.engines]
            continue
        loop_s += dt_wall
        c = count_interactions()
        samples.append(c)
        n = s1 - s0
        for k, key in enumerate(("pot", "rpp", "rpw", "tpp", "tpw")):
            sums[key] += 0.5 * (prev[k] + c[k]) * n
        prev = c
        if report_k and s1 % report_k == 0:
            report(c)
    count_to_now()
    steps = O.iter - a.warmup
    eng = {}
    if not a.no_engine_times and engine_base is not None:
        for e, base in zip(O.engines, engine_base):
            eng[type(e).__name__] = (e.execTime - base) * 1e-9  # execTime is in ns
    if a.timing:
        import yade.timing
        yade.timing.stats()

    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    ps = acc["ps"]
    touching = sums["tpp"] + sums["tpw"]
    real = sums["rpp"] + sums["rpw"]
    il = eng.get("InteractionLoop", float("nan"))
    load_after = open("/proc/loadavg").read().split()[0]
    print("yade threads=%d steps=%d particles_initial=%d loop_seconds=%.3f particle_steps_per_s=%.4g peak_rss_mb=%.1f "
          "particles_final=%d particle_steps=%.6g loop_cpu_seconds=%.3f dt=%.6g t_start=%.6g t_end=%.6g shape=polyhedra vertices=%d "
          "touching_pp_per_step=%.1f touching_pw_per_step=%.1f real_pp_per_step=%.1f real_pw_per_step=%.1f "
          "potential_per_step=%.1f ns_per_touching_contact_step=%.1f ns_per_real_interaction_step=%.1f "
          "interaction_loop_s=%.3f il_ns_per_touching_contact_step=%.1f collider_s=%.3f newton_s=%.3f "
          "collider_runs=%d verlet_m=%.4g sample_every=%d warmup_steps=%d warmup_seconds=%.2f setup_seconds=%.2f "
          "build_seconds=%.2f sink_seconds=%.3f mass_polydem_g=%.6g mass_yade_g=%.6g com_shift_um=%.3g "
          "vertex_err_um=%.3g contact_area_m2=%.5g young=%.5g poisson=%.5g yade=%s load1_before=%s load1_after=%s"
          % (O.numThreads, steps, len(poly_ids), loop_s, ps / loop_s if loop_s > 0 else float("nan"), rss_mb,
             len(live), ps, loop_cpu, a.dt, t_start, t_start + O.time, len(bodies[0][7]),
             sums["tpp"] / steps, sums["tpw"] / steps, sums["rpp"] / steps, sums["rpw"] / steps, sums["pot"] / steps,
             1e9 * loop_s / touching if touching > 0 else float("nan"),
             1e9 * loop_s / real if real > 0 else float("nan"),
             il, 1e9 * il / touching if touching > 0 else float("nan"),
             eng.get("InsertionSortCollider", float("nan")), eng.get("NewtonIntegrator", float("nan")),
             O.engines[1].numAction, a.verlet, a.sample_every, a.warmup, warm_s, setup_s, t_build, acc["sink_s"],
             1e3 * mass_polydem, 1e3 * mass_yade, 1e6 * com_shift, 1e6 * vert_err, area, young, poisson, version(),
             load_before, load_after))
    sys.stdout.flush()
    if O.iter != total:
        sys.stderr.write("polyhedron_hopper: warning: ran %d steps, asked for %d + %d warm-up\n" % (O.iter, a.steps, a.warmup))
    return 0


rc = main(sys.argv[1:])
if rc:
    sys.exit(rc)
