# Yade script (run it with yade, not python): the design-1 cluster fill (settle, gate, discharge) with Yade clumps.
#
#   yade -n -jTHREADS -x clump_hopper.py STATE [CLU] --steps S --dt DT [options]
#
# STATE is one of two CSV layouts (SI units):
#   members  from vtu_state.py, one row per sub-sphere in world coordinates, taken from a polydem frame
#            (particles_NNNNNN.vtu): body,x,y,z,r,mass,vx,vy,vz,wx,wy,wz. This is the exact polydem
#            geometry, and the run starts at the frame's time. CLU is not needed.
#   bodies   from bench-sphere-hopper --initial-csv: x,y,z,radius,qw,qx,qy,qz, i.e. the centre of mass and a
#            unit quaternion (body -> world) in polydem's principal frame. The members are then
#            pos + R(q) * offset_i, with the offsets from the CLU template through clu_frame.py (union COM
#            and principal axes, which is exact only up to polydem's choice of axes for (nearly) equal
#            moments; see README.md).
#
# Each body becomes O.bodies.appendClumped() of its sub-spheres in world coordinates. Yade computes the
# clump's own mass, centre and inertia by grid integration over the overlapping members
# (--discretization > 0). Walls, floor and gate are facets. The contact law is ViscElMat with kn, ks, cn and cs
# given explicitly, so k_n, k_t and the damping come out exactly per contact (see README.md). The run is
# split into segments at the gate times, and the gate facets get state.vel = travel / (end - start) in +x
# during the middle segment. A PyRunner deletes the clumps whose centre is below the sink every --sink-every
# steps. It also counts the clumps present, for the particle-steps.
#
# Prints one line (the first six fields are the contract, as for bench/liggghts):
#   yade threads=N steps=S particles_initial=P loop_seconds=X particle_steps_per_s=Y peak_rss_mb=Z ...
# loop_seconds is the wall time of the timed O.run() calls only. Scene building is in setup_seconds, and the
# --warmup step(s) (the collider's first full sort) are in warmup_seconds.
import argparse
import math
import os
import resource
import sys
import time

here = os.path.dirname(os.path.abspath(sys.argv[0]))
sys.path.insert(0, here)
import clu_frame  # noqa: E402  (next to this script)

from yade import O, utils  # noqa: E402  (yade's globals are also there; import them explicitly)
from yade.wrapper import (  # noqa: E402
    Bo1_Facet_Aabb, Bo1_Sphere_Aabb, ForceResetter, Ig2_Facet_Sphere_ScGeom, Ig2_Sphere_Sphere_ScGeom,
    InsertionSortCollider, InteractionLoop, Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_ViscElPhys_Basic,
    NewtonIntegrator, PyRunner, ViscElMat)
from yade.minieigenHP import Quaternion, Vector3  # noqa: E402


def parse(argv):
    p = argparse.ArgumentParser(prog="clump_hopper.py", description="Yade clump hopper benchmark (run under yade)")
    p.add_argument("state", help="members CSV (vtu_state.py) or bodies CSV (bench-sphere-hopper --initial-csv)")
    p.add_argument("clu", nargs="?", default="", help="cluster template; needed for a bodies CSV only")
    p.add_argument("--steps", type=int, required=True, help="time steps to run")
    p.add_argument("--dt", type=float, required=True, help="time step, s (use polydem's for the shape)")
    p.add_argument("--frame", default="principal", choices=("principal", "file", "mean"),
                   help="body frame of the template offsets (clu_frame.py; default principal)")
    p.add_argument("--discretization", type=int, default=30,
                   help="Yade clump mass/inertia integration: cells across the clump's smallest AABB side (default 30)")
    p.add_argument("--density", type=float, default=950.0)
    p.add_argument("--kn", type=float, default=1e5, help="normal stiffness per contact, N/m (pp and pw)")
    p.add_argument("--kt-ratio", type=float, default=2.0 / 7.0)
    p.add_argument("--e-pp", type=float, default=0.7)
    p.add_argument("--e-pw", type=float, default=0.7)
    p.add_argument("--mu-pp", type=float, default=0.3)
    p.add_argument("--mu-pw", type=float, default=0.3)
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
    p.add_argument("--verlet", type=float, default=5e-4,
                   help="InsertionSortCollider.verletDist, m (default 5e-4, the fastest of those tried, see "
                        "README.md); negative = that fraction of the smallest sphere radius (Yade's own default is -0.5)")
    p.add_argument("--warmup", type=int, default=1,
                   help="steps run before the timed steps and not counted (default 1: the collider's first, full "
                        "sort and the creation of every potential interaction, which LIGGGHTS' Loop time also leaves out)")
    p.add_argument("--report-every", type=float, default=0.0,
                   help="VERIFICATION ONLY: split the run every T s of simulated time and print count, z range, "
                        "gate x and contacts between segments (default 0 = off)")
    p.add_argument("--check-overlaps", action="store_true",
                   help="VERIFICATION ONLY: run one step, print the contacts present at t = 0 and exit")
    p.add_argument("--timing", action="store_true",
                   help="DIAGNOSTIC: O.timingEnabled during the run and print yade.timing.stats() after it (costs time)")
    p.add_argument("--limit", type=int, default=0, help="TESTING ONLY: use the first N bodies of the CSV")
    return p.parse_args(argv)


def read_state(path, limit):
    """Bodies of the initial state. Two CSV layouts (see README.md):
    members  (vtu_state.py) body,x,y,z,r,mass,vx,vy,vz,wx,wy,wz: one row per sub-sphere in world
             coordinates; a leading '# polydem frame time=T ...' line gives the start time.
    bodies   (bench-sphere-hopper --initial-csv) x,y,z,radius,qw,qx,qy,qz: centre of mass and orientation;
             the members come from the .clu template through clu_frame.py.
    Returns (t0, kind, rows): for members, rows = [(body_id, [(x,y,z,r)...], mass, (vx,vy,vz), (wx,wy,wz))];
    for bodies, rows = [(x,y,z,qw,qx,qy,qz)]."""
    t0 = 0.0
    with open(path) as f:
        line = f.readline()
        while line.startswith("#"):
            for tok in line[1:].split():
                if tok.startswith("time="):
                    t0 = float(tok[5:])
            line = f.readline()
        head = [h.strip().lower() for h in line.split(",")]
        if "body" in head:
            need = ("body", "x", "y", "z", "r", "mass", "vx", "vy", "vz", "wx", "wy", "wz")
            kind = "members"
        else:
            need = ("x", "y", "z", "qw", "qx", "qy", "qz")
            kind = "bodies"
        if not all(k in head for k in need):
            raise SystemExit("clump_hopper: %s: header must have %s (got %s)" % (path, ",".join(need), ",".join(head)))
        idx = [head.index(k) for k in need]
        # optional body centre (vtu_state.py writes it): diagnostics only
        cidx = [head.index(k) for k in ("cx", "cy", "cz")] if kind == "members" and "cx" in head else None
        rows = []
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            t = line.split(",")
            v = [float(t[i]) for i in idx]
            if kind == "bodies":
                if limit and len(rows) >= limit:
                    break
                rows.append(tuple(v))
                continue
            bid = int(v[0])
            if not rows or rows[-1][0] != bid:
                if limit and len(rows) >= limit:
                    break
                centre = tuple(float(t[i]) for i in cidx) if cidx else None
                rows.append((bid, [], v[5], tuple(v[6:9]), tuple(v[9:12]), centre))
            rows[-1][1].append(tuple(v[1:5]))
    if not rows:
        raise SystemExit("clump_hopper: %s: no bodies" % path)
    return t0, kind, rows


def damping_ratio(e):
    le = math.log(e)
    return -le / math.sqrt(math.pi ** 2 + le * le)


def series_partner(target, own):
    """Yade combines the two materials' values in series, 1/(1/a + 1/b). Return b so that the pair gives
    `target` with one side `own`; b = inf is not allowed (Yade would treat it as unset), so target < own."""
    if target <= 0.0:
        return 0.0
    if not target < own:
        raise SystemExit("clump_hopper: wall parameter %g cannot be reached in series with particle %g" % (target, own))
    return 1.0 / (1.0 / target - 1.0 / own)


def rect(x0, x1, y0, y1, z):
    return [((x0, y0, z), (x1, y0, z), (x1, y1, z)), ((x0, y0, z), (x1, y1, z), (x0, y1, z))]


def wall_triangles(a, gate_shift=0.0):
    hw, hd, ho = 0.5 * a.width, 0.5 * a.depth, 0.5 * a.orifice
    h = a.height
    sides = [
        ((-hw, -hd, 0), (-hw, hd, 0), (-hw, hd, h)), ((-hw, -hd, 0), (-hw, hd, h), (-hw, -hd, h)),
        ((hw, -hd, 0), (hw, hd, 0), (hw, hd, h)), ((hw, -hd, 0), (hw, hd, h), (hw, -hd, h)),
        ((-hw, -hd, 0), (hw, -hd, 0), (hw, -hd, h)), ((-hw, -hd, 0), (hw, -hd, h), (-hw, -hd, h)),
        ((-hw, hd, 0), (hw, hd, 0), (hw, hd, h)), ((-hw, hd, 0), (hw, hd, h), (-hw, hd, h)),
    ]
    # floor: 4 x 4 vertex grid, 3 x 3 cells, the centre cell (the orifice) left out: no T-junctions
    xs, ys = (-hw, -ho, ho, hw), (-hd, -ho, ho, hd)
    floor = []
    for i in range(3):
        for j in range(3):
            if (i, j) != (1, 1):
                floor += rect(xs[i], xs[i + 1], ys[j], ys[j + 1], 0.0)
    g = a.gate_half
    gate = rect(-g + gate_shift, g + gate_shift, -g, g, a.gate_z)
    return sides, floor, gate


def main(argv):
    a = parse(argv)
    t_setup = time.perf_counter()
    load_before = open("/proc/loadavg").read().split()[0]
    t_start, kind, bodies = read_state(a.state, a.limit)
    if kind == "members":
        # exact polydem geometry; mass of the body as polydem computed it (union of the sub-spheres)
        mass = bodies[0][2]
        rads = [m[3] for m in bodies[0][1]]
        frame = "vtu_members"
        centre0 = None
    else:
        if not a.clu:
            raise SystemExit("clump_hopper: %s has one row per body: give the .clu template too" % a.state)
        offsets, radii, finfo = clu_frame.body_frame(a.clu, a.frame, density=a.density)
        mass = finfo["mass_kg"]  # union mass, as polydem has it (clu_frame.py)
        rads = [float(r) for r in radii]
        offs = [Vector3(*o) for o in offsets]
        frame = a.frame
        centre0 = Vector3(*bodies[0][:3])
    shape = os.path.basename(a.clu) if a.clu else "members"

    # ---- contact parameters: Yade's Ip2_ViscElMat_ViscElMat_ViscElPhys puts the two materials' kn, ks, cn,
    # cs in series. Both sides equal (pp): material value = 2 x per-contact value.
    kn_pp, kt_pp = a.kn, a.kn * a.kt_ratio
    cn_pp = 2.0 * damping_ratio(a.e_pp) * math.sqrt(kn_pp * 0.5 * mass)  # m_eff = m/2 for two equal bodies
    cn_pw = 2.0 * damping_ratio(a.e_pw) * math.sqrt(a.kn * mass)  # wall: m_eff = m
    pmat_kn, pmat_ks, pmat_cn = 2.0 * kn_pp, 2.0 * kt_pp, 2.0 * cn_pp
    wmat_kn = series_partner(a.kn, pmat_kn)
    wmat_ks = series_partner(a.kn * a.kt_ratio, pmat_ks)
    wmat_cn = series_partner(cn_pw, pmat_cn)
    if a.mu_pw > a.mu_pp + 1e-15:
        raise SystemExit("clump_hopper: Yade takes the smaller friction angle of the pair; mu_pw > mu_pp is not mapped")
    pmat = O.materials.append(ViscElMat(kn=pmat_kn, ks=pmat_ks, cn=pmat_cn, cs=0.0, density=a.density,
                                        frictionAngle=math.atan(a.mu_pp), label="particles"))
    wmat = O.materials.append(ViscElMat(kn=wmat_kn, ks=wmat_ks, cn=wmat_cn, cs=0.0, density=a.density,
                                        frictionAngle=math.atan(a.mu_pw), label="walls"))

    print("yade_params mass_g=%.6g zeta=%.6g kn=%.6g kt=%.6g c_pp=%.6g c_pw=%.6g mu_pp=%g mu_pw=%g "
          "particle_mat(kn,ks,cn,cs)=%.6g,%.6g,%.6g,0 wall_mat(kn,ks,cn,cs)=%.6g,%.6g,%.6g,0"
          % (1e3 * mass, damping_ratio(a.e_pp), kn_pp, kt_pp, cn_pp, cn_pw, a.mu_pp, a.mu_pw,
             pmat_kn, pmat_ks, pmat_cn, wmat_kn, wmat_ks, wmat_cn))

    # ---- walls; a start state after the gate began to move puts the gate where it is at t_start
    v_gate = a.gate_travel / (a.gate_end - a.gate_start)
    gate_shift = v_gate * (min(max(t_start, a.gate_start), a.gate_end) - a.gate_start)
    sides, floor, gate = wall_triangles(a, gate_shift)
    wall_ids = O.bodies.append([utils.facet(t, material=wmat, fixed=True) for t in sides + floor])
    gate_ids = O.bodies.append([utils.facet(t, material=wmat, fixed=True) for t in gate])
    gate_x0 = sum(O.bodies[g].state.pos[0] for g in gate_ids) / len(gate_ids)

    # ---- clumps: members in world coordinates; Yade integrates the clump's mass, centre and inertia
    clump_ids = []
    member_count = 0
    t_clumps = time.perf_counter()
    if kind == "members":
        for (_, mem, _, v, w, _) in bodies:
            members = [utils.sphere((x, y, z), r, material=pmat) for (x, y, z, r) in mem]
            cid, mids = O.bodies.appendClumped(members, discretization=a.discretization)
            st = O.bodies[cid].state
            st.vel, st.angVel = Vector3(*v), Vector3(*w)  # appendClumped zeroes them
            clump_ids.append(cid)
            member_count += len(mids)
        mem0 = bodies[0][1]
        # reference for the centre check: polydem's body centre if the CSV has it, else the member mean
        if bodies[0][5] is not None:
            centre0 = Vector3(*bodies[0][5])
        else:
            centre0 = Vector3(*[sum(m[k] for m in mem0) / len(mem0) for k in range(3)])
    else:
        for (x, y, z, qw, qx, qy, qz) in bodies:
            q = Quaternion(qw, qx, qy, qz)
            q.normalize()
            c = Vector3(x, y, z)
            members = [utils.sphere(c + q * o, r, material=pmat) for o, r in zip(offs, rads)]
            cid, mids = O.bodies.appendClumped(members, discretization=a.discretization)
            clump_ids.append(cid)
            member_count += len(mids)
    t_clumps = time.perf_counter() - t_clumps
    b0 = O.bodies[clump_ids[0]]
    yade_mass, yade_inertia = b0.state.mass, b0.state.inertia
    yade_com_shift = (b0.state.pos - centre0).norm()

    # ---- engines
    verlet = a.verlet if a.verlet >= 0 else -a.verlet * min(rads)
    O.engines = [
        ForceResetter(),
        InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()], verletDist=verlet),
        InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()],
                        [Ip2_ViscElMat_ViscElMat_ViscElPhys()],
                        [Law2_ScGeom_ViscElPhys_Basic()]),
        NewtonIntegrator(damping=0.0, gravity=(0.0, 0.0, -a.gravity)),
        PyRunner(iterPeriod=a.sink_every, command="_sink()", label="sinkRunner"),
    ]
    O.dt = a.dt

    live = set(clump_ids)
    acc = {"ps": 0.0, "last": 0, "sink_s": 0.0, "sunk": 0}

    def count_to_now():
        it = O.iter
        acc["ps"] += float(len(live)) * (it - acc["last"])
        acc["last"] = it

    def sink():
        t0 = time.perf_counter()
        count_to_now()
        gone = [cid for cid in live if O.bodies[cid].state.pos[2] < a.sink_z]
        for cid in gone:
            O.bodies.erase(cid, True)
            live.discard(cid)
        acc["sunk"] += len(gone)
        acc["sink_s"] += time.perf_counter() - t0

    # PyRunner commands run in yade's __main__ namespace (the script's globals)
    import __main__
    __main__._sink = sink

    if a.check_overlaps:
        O.run(1, True)
        pp = pw = 0
        fixed_ids = set(wall_ids) | set(gate_ids)
        deepest = 0.0
        for i in O.interactions:
            if not i.isReal:
                continue
            d = i.geom.penetrationDepth
            if d <= 0:
                continue
            if i.id1 in fixed_ids or i.id2 in fixed_ids:
                pw += 1
            else:
                pp += 1
            deepest = max(deepest, d)
        print("yade check_overlaps bodies=%d members=%d pp_contacts=%d pw_contacts=%d deepest_m=%.3g"
              % (len(clump_ids), member_count, pp, pw, deepest))
        return 0

    # ---- segments: boundaries at the gate times (and at --report-every for verification)
    # step numbers counted from the start state (O.iter = 0 at t_start)
    n_open = int(round((a.gate_start - t_start) / a.dt))
    n_stop = int(round((a.gate_end - t_start) / a.dt))
    total = a.warmup + a.steps
    cuts = {0, a.warmup, total}
    for n in (n_open, n_stop):
        if 0 < n < total:
            cuts.add(n)
    if a.report_every > 0:
        k = max(1, int(round(a.report_every / a.dt)))
        cuts.update(range(k, total, k))
    cuts = sorted(cuts)
    setup_s = time.perf_counter() - t_setup

    def set_gate(vx):
        for g in gate_ids:
            O.bodies[g].state.vel = Vector3(vx, 0.0, 0.0)

    def report():
        zs = [O.bodies[c].state.pos[2] for c in live]
        gx = sum(O.bodies[g].state.pos[0] for g in gate_ids) / len(gate_ids) - gate_x0 + gate_shift
        nreal = O.interactions.countReal()
        print("yade_report t=%.5f iter=%d particles=%d z_min=%.4f z_mean=%.4f z_max=%.4f gate_x=[%.4f,%.4f] contacts=%d"
              % (t_start + O.time, O.iter, len(live), min(zs) if zs else float("nan"),
                 sum(zs) / len(zs) if zs else float("nan"), max(zs) if zs else float("nan"),
                 gx - a.gate_half, gx + a.gate_half, nreal))
        sys.stdout.flush()

    if a.timing:
        O.timingEnabled = True
    loop_s = warm_s = 0.0
    seg_s = []
    for s0, s1 in zip(cuts, cuts[1:]):
        set_gate(v_gate if n_open <= s0 < n_stop else 0.0)
        t0 = time.perf_counter()
        O.run(s1 - s0, True)
        dt_wall = time.perf_counter() - t0
        if s1 <= a.warmup:
            warm_s += dt_wall
            if s1 == a.warmup:  # particle-steps count from here
                count_to_now()
                acc["ps"] = 0.0
        else:
            loop_s += dt_wall
            seg_s.append(dt_wall)
        if a.report_every > 0:
            report()
    count_to_now()
    if a.timing:
        import yade.timing
        yade.timing.stats()
        coll = O.engines[1]
        print("collider numAction=%d numReinit=%d interactions=%d real=%d"
              % (coll.numAction, coll.numReinit, len(O.interactions), O.interactions.countReal()))

    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    nreal = O.interactions.countReal()
    ps = acc["ps"]
    load_after = open("/proc/loadavg").read().split()[0]
    print("yade threads=%d steps=%d particles_initial=%d loop_seconds=%.3f particle_steps_per_s=%.4g peak_rss_mb=%.1f "
          "particles_final=%d particle_steps=%.6g counted_by=sink_runner_every_%d dt=%.6g t_start=%.6g t_end=%.6g shape=%s "
          "sub_spheres=%d members=%d frame=%s discretization=%d verlet_m=%.4g warmup_steps=%d warmup_seconds=%.2f "
          "setup_seconds=%.2f clump_build_seconds=%.2f "
          "sink_seconds=%.3f segments=%s contacts_final=%d mass_union_g=%.5g mass_yade_g=%.5g inertia_yade=%.4g,%.4g,%.4g "
          "yade_com_shift_mm=%.4f yade=%s load1_before=%s load1_after=%s"
          % (O.numThreads, O.iter - a.warmup, len(clump_ids), loop_s, ps / loop_s if loop_s > 0 else float("nan"), rss_mb,
             len(live), ps, a.sink_every, a.dt, t_start, t_start + O.time, shape, len(rads), member_count, frame,
             a.discretization, verlet, a.warmup, warm_s, setup_s, t_clumps, acc["sink_s"],
             ",".join("%.3f" % s for s in seg_s) if len(seg_s) <= 8 else "%d_parts" % len(seg_s), nreal,
             1e3 * mass, 1e3 * yade_mass, yade_inertia[0], yade_inertia[1], yade_inertia[2], 1e3 * yade_com_shift,
             version(), load_before, load_after))
    sys.stdout.flush()
    if O.iter != total:
        sys.stderr.write("clump_hopper: warning: ran %d steps, asked for %d + %d warm-up\n" % (O.iter, a.steps, a.warmup))
    return 0


def version():
    try:
        import yade.config
        return yade.config.version
    except Exception:  # pragma: no cover
        return "unknown"


rc = main(sys.argv[1:])
if rc:
    sys.exit(rc)
