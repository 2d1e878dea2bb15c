#!/usr/bin/python3
"""Hopper-angle sweep of issue 13: design 1 with spheres at several hopper angles, polydem and LIGGGHTS.

usage: bench/hopper_angle/sweep.py RESULTS_DIR [options]      (from anywhere, after scripts/build.sh;
                                                              see README.md here)

For every angle A (degrees from the horizontal) and fill seed S it runs
  polydem-solve hoppers/design1.cfg --set hopper.hopper_angle_deg=A --set fill.seed=S
               --set time.end_time=... --threads 1              -> RESULTS_DIR/a<A>-s<S>/
and takes the discharge rate from `polydem-post discharge` over the fit window. For the LIGGGHTS
angles it writes that run's walls as STL (walls_to_stl.py, pvpython), the same initial bodies
(bench-sphere-hopper --initial-csv with the same overrides) and a deck with the same law, time step
and gate (bench/liggghts/make_deck.py --mesh-dir) into RESULTS_DIR/lg<A>-s<S>/, runs `liggghts`, and
fits the same window on its in-hopper count (bench/liggghts/mass_curve.py). For every run it also
takes the settled bed just before the gate opens (bed_state.py) and the dead zone during discharge
(flow_zones.py).

Runs that finished before (run.json status "finished"; LIGGGHTS: a log with three Loop lines) are
reused, so a killed sweep resumes and a second call only redoes the analysis. At most --jobs
simulations run at once, each under `nice -n 10` with one thread. Prints the tables (Markdown) and
writes them to RESULTS_DIR/table.md, every per-run figure to RESULTS_DIR/rates.csv.

The correlation columns are Beverloo for a square orifice of side a (Nedderman's square form):
  W_B = C' rho_b sqrt(g) (a - k d)^(5/2),  C' = 4 C / pi,  C = 0.58, k = 1.4,
with the bulk density rho_b = phi rho_p, phi the solid fraction of the settled flat bed (polydem,
seeds averaged), times the Rose-Tanaka hopper factor
  F = (tan theta tan phi_d)^-0.35  for theta < 90 deg - phi_d, else 1,
where theta = 90 deg - A is the wall half-angle from the vertical and phi_d the angle of the dead-zone
boundary from the horizontal: once the assumed --phi-d (default 45 deg), once the one measured in the
flat polydem runs.
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LIGGGHTS_DIR = os.path.join(ROOT, "bench", "liggghts")
RATE = re.compile(r"discharge rate ([0-9.eE+-]+) kg/s .*mass.csv ([0-9.eE+-]+) kg/s")


def run(cmd, log=None, cwd=None):
    """Runs cmd; raises with the tail of its output on failure."""
    out = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if log:
        with open(log, "w") as f:
            f.write(out.stdout)
    if out.returncode != 0:
        raise RuntimeError("%s failed (exit %d):\n%s" % (" ".join(cmd), out.returncode, out.stdout[-2000:]))
    return out.stdout


def overrides(a, angle, seed):
    return ["hopper.hopper_angle_deg=%g" % angle, "fill.seed=%d" % seed, "time.end_time=%.17g" % a.end_time,
            "hopper.gate_open_start=%.17g" % a.gate_open_start,
            "hopper.gate_open_end=%.17g" % (a.gate_open_start + 0.2)] + a.set


def polydem_run(a, angle, seed):
    d = os.path.join(a.results, "a%g-s%d" % (angle, seed))
    rj = os.path.join(d, "run.json")
    if os.path.isfile(rj) and json.load(open(rj)).get("status") == "finished":
        return d
    if os.path.isdir(d):
        shutil.rmtree(d)
    cmd = ["nice", "-n", "10", a.solve, os.path.join(ROOT, "hoppers", "design1.cfg"), "--out", d, "--threads", "1"]
    for o in overrides(a, angle, seed):
        cmd += ["--set", o]
    run(cmd, log=d + ".log")
    return d


def liggghts_run(a, angle, seed, polydem_dir):
    d = os.path.join(a.results, "lg%g-s%d" % (angle, seed))
    log = os.path.join(d, "log.liggghts")
    steps = round(a.end_time / a.dt)
    if os.path.isfile(log) and sum(l.startswith("Loop time") for l in open(log)) == 3:
        return d
    if os.path.isdir(d):
        shutil.rmtree(d)
    os.makedirs(d)
    stl = os.path.join(d, "polydem_walls")
    run(["pvpython", os.path.join(HERE, "walls_to_stl.py"), polydem_dir, stl])
    init = os.path.join(d, "initial.csv")
    cmd = [a.bench, "--end-time", "1e-5", "--initial-csv", init]
    for o in overrides(a, angle, seed):
        if not o.startswith("time.end_time"):
            cmd += ["--set", o]
    run(cmd)
    deck = [os.path.join(LIGGGHTS_DIR, "make_deck.py"), init, d, "--mesh-dir", stl, "--dt", repr(a.dt),
            "--gate-start", repr(a.gate_open_start), "--gate-end", repr(a.gate_open_start + 0.2),
            "--steps", str(steps), "--thermo", str(round(a.frame_interval / a.dt)),
            "--dump-every", str(round(0.1 / a.dt))]
    if a.split_walls:
        deck.append("--split-walls")
    run(deck)
    run(["nice", "-n", "10", "liggghts", "-in", "in.liggghts", "-log", "log.liggghts"], cwd=d,
        log=os.path.join(d, "screen.txt"))
    return d


def polydem_rate(a, d):
    out = run([a.post, "discharge", d, "--window-start", repr(a.window_start), "--window-length",
               repr(a.window_length), "--csv", d + ".mass.csv"])
    m = RATE.search(out)
    if not m:
        raise RuntimeError("%s: no rate in polydem-post output:\n%s" % (d, out))
    return float(m.group(1)), float(m.group(2))


def liggghts_rate(a, d):
    out = run([os.path.join(LIGGGHTS_DIR, "mass_curve.py"), d, "--csv", d + ".mass.csv", "--window-start",
               repr(a.window_start), "--window-length", repr(a.window_length)])
    return float(re.search(r"rate_kg_s=([0-9.eE+-]+)", out).group(1))


def bed_state(d, t):
    out = run(["pvpython", os.path.join(HERE, "bed_state.py"), d, "--time", repr(t)])
    return json.loads(out.strip().splitlines()[-1])


def flow_zones(d, t1, t2):
    out = run(["pvpython", os.path.join(HERE, "flow_zones.py"), d, "--t1", repr(t1), "--t2", repr(t2)])
    return json.loads(out.strip().splitlines()[-1])


def orifice_flow(d, t1, t2):
    out = run(["pvpython", os.path.join(HERE, "orifice_flow.py"), d, "--t1", repr(t1), "--t2", repr(t2),
               "--every", "0.1"])
    return json.loads(out.strip().splitlines()[-1])


def beverloo(phi, a):
    rho_b = phi * a.density
    c_square = 4.0 * a.beverloo_c / math.pi
    return c_square * rho_b * math.sqrt(a.gravity) * (a.orifice - a.beverloo_k * a.diameter) ** 2.5


def hopper_factor(angle, phi_d):
    theta = 90.0 - angle  # wall half-angle from the vertical
    if angle <= 0.0 or theta >= 90.0 - phi_d:
        return 1.0
    return (math.tan(math.radians(theta)) * math.tan(math.radians(phi_d))) ** -0.35


def spread(xs):
    m = statistics.mean(xs)
    s = statistics.stdev(xs) if len(xs) > 1 else float("nan")
    return m, s


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("results", help="directory for the runs (frames: ~17 MB per polydem run)")
    p.add_argument("--angles", default="0,15,30,45,60,75", help="polydem angles, degrees (default 0,15,30,45,60,75)")
    p.add_argument("--liggghts-angles", default="0,15,30,60",
                   help="LIGGGHTS angles (default 0,15,30,60; an empty string for none)")
    p.add_argument("--seeds", default="1,2,3", help="fill seeds (default 1,2,3)")
    p.add_argument("--gate-open-start", type=float, default=1.0,
                   help="time the gate starts to open, s (default 1.0, the design's); it is fully open 0.2 s later. "
                        "Every other time follows: the settled bed is taken at this time, the fit window starts "
                        "0.3 s after it, the flow zones span the window's last 0.5 s, the run ends 1.5 s after it")
    p.add_argument("--window-length", type=float, default=0.7, help="fit window length, s (default 0.7)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="extra polydem scene override for the fill (fill.* keys only: LIGGGHTS copies the initial "
                        "bodies, nothing else), e.g. --set fill.spacing_factor=1.4")
    p.add_argument("--jobs", type=int, default=2, help="simulations at once (default 2)")
    p.add_argument("--phi-d", type=float, default=45.0,
                   help="stagnant-zone angle phi_d from the horizontal, degrees, for Rose-Tanaka (default 45)")
    p.add_argument("--split-walls", action="store_true", help="LIGGGHTS: one mesh per polydem wall")
    a = p.parse_args()
    for o in a.set:
        if not o.startswith("fill.") or "=" not in o:
            raise SystemExit("sweep: --set %s: only fill.KEY=VALUE overrides are allowed" % o)
    a.end_time = a.gate_open_start + 1.5
    a.window_start = a.gate_open_start + 0.3
    a.bed_time = a.gate_open_start
    a.zones_t2 = a.window_start + a.window_length
    a.zones_t1 = a.zones_t2 - 0.5
    a.angles = [float(x) for x in a.angles.split(",") if x]
    a.lg_angles = [float(x) for x in a.liggghts_angles.split(",") if x]
    a.seeds = [int(x) for x in a.seeds.split(",") if x]
    if 0.0 not in a.angles:
        raise SystemExit("sweep: --angles must include 0 (the flat reference)")
    if not set(a.lg_angles) <= set(a.angles):
        raise SystemExit("sweep: every LIGGGHTS angle needs its polydem run (add it to --angles)")
    a.solve = os.path.join(ROOT, "build", "solver", "polydem-solve")
    a.post = os.path.join(ROOT, "build", "postproc", "polydem-post")
    a.bench = os.path.join(ROOT, "build", "bench", "bench-sphere-hopper")
    for exe in (a.solve, a.post, a.bench):
        if not os.access(exe, os.X_OK):
            raise SystemExit("sweep: %s not built (bash scripts/build.sh)" % exe)
    if a.lg_angles and not shutil.which("liggghts"):
        raise SystemExit("sweep: liggghts not found (apt-get install liggghts)")
    # The design-1 values the correlation and the LIGGGHTS deck need (hoppers/design1.cfg).
    a.dt = 1e-3 / 81  # time.dt = auto for these spheres: the mass interval 1e-3 s / 81
    a.frame_interval = 0.05
    a.density, a.diameter, a.orifice, a.gravity = 950.0, 0.025, 0.15, 9.81
    a.beverloo_c, a.beverloo_k = 0.58, 1.4
    os.makedirs(a.results, exist_ok=True)
    a.results = os.path.abspath(a.results)

    jobs = [(angle, seed) for angle in a.angles for seed in a.seeds]
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        pd_dirs = dict(zip(jobs, pool.map(lambda j: polydem_run(a, *j), jobs)))
        lg_jobs = [(angle, seed) for angle in a.lg_angles for seed in a.seeds]
        lg_dirs = dict(zip(lg_jobs, pool.map(lambda j: liggghts_run(a, j[0], j[1], pd_dirs[j]), lg_jobs)))

    rows = []
    for code, dirs in (("polydem", pd_dirs), ("liggghts", lg_dirs)):
        for (angle, seed), d in sorted(dirs.items()):
            if code == "polydem":
                r, r_csv = polydem_rate(a, d)
            else:
                r, r_csv = liggghts_rate(a, d), ""
            bed = bed_state(d, a.bed_time)
            zones = flow_zones(d, a.zones_t1, a.zones_t2)
            layer = orifice_flow(d, a.zones_t1, a.zones_t2)
            rows.append({"code": code, "angle_deg": angle, "seed": seed, "rate_kg_s": r, "rate_mass_csv_kg_s": r_csv,
                         "bed_zcm_m": bed["zcm"], "bed_top_m": bed["z_top"],
                         "packing_fraction": bed["packing_fraction"], "coordination": bed["coordination"],
                         "stagnant_fraction": zones["stagnant_fraction"],
                         "phi_d_deg": zones["phi_d_deg"] if zones["phi_d_deg"] is not None else "",
                         "orifice_phi": layer["all"]["phi"], "orifice_vz_m_s": layer["all"]["vz"],
                         "orifice_w_kg_s": layer["all"]["w_layer"], "edge_inflow_deg": layer["edge"]["inflow_deg"],
                         "centre_inflow_deg": layer["centre"]["inflow_deg"]})
    with open(os.path.join(a.results, "rates.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)

    def col(code, angle, key):
        return [r[key] for r in rows if r["code"] == code and r["angle_deg"] == angle and r[key] != ""]

    phi_flat = statistics.mean(col("polydem", 0.0, "packing_fraction"))
    phi_d_flat = statistics.mean(col("polydem", 0.0, "phi_d_deg"))
    w_b = beverloo(phi_flat, a)
    pd_flat = statistics.mean(col("polydem", 0.0, "rate_kg_s"))
    lg_flat = statistics.mean(col("liggghts", 0.0, "rate_kg_s")) if 0.0 in a.lg_angles else None
    L = []
    L.append("Design 1 (W 0.4 x D 0.2 m, square orifice 0.15 m = 6 d), 15 kg of d = 25 mm spheres, fill seeds %s, "
             "hopper angle A from the horizontal; LIGGGHTS from the same initial bodies in polydem's "
             "wall mesh, dt = 1/81000 s%s." % (",".join(map(str, a.seeds)),
                                  "; fill overrides " + " ".join(a.set) if a.set else ""))
    L.append("Rate: minus the least-squares slope of the mass in the hopper over %g-%g s (gate opening %g-%g s), "
             "samples every %g s; polydem from `polydem-post discharge`, LIGGGHTS from its in-hopper "
             "count at the same times. +- is the sample standard deviation over the seeds."
             % (a.window_start, a.window_start + a.window_length, a.gate_open_start, a.gate_open_start + 0.2,
                a.frame_interval))
    L.append("Beverloo (square orifice): W = (4C/pi) rho_b sqrt(g) (a - k d)^2.5, C = %g, k = %g, rho_b = phi rho_p, "
             "phi = %.3f (settled flat bed, polydem) -> %.2f kg/s. Rose-Tanaka F = (tan theta tan phi_d)^-0.35 "
             "for theta = 90 - A < 90 - phi_d: F45 with phi_d = %g deg, Fm with phi_d = %.0f deg (the dead-zone "
             "boundary measured in the flat polydem runs)." % (a.beverloo_c, a.beverloo_k, phi_flat, w_b, a.phi_d,
                                                             phi_d_flat))
    L.append("")
    L.append("| A, deg | polydem, kg/s | mean +- sd | /flat | LIGGGHTS, kg/s | mean +- sd | /flat "
             "| polydem / LIGGGHTS | Beverloo x F45 | Beverloo x Fm |")
    L.append("|---|---|---|---|---|---|---|---|---|---|")
    for angle in a.angles:
        pr = col("polydem", angle, "rate_kg_s")
        pm, ps = spread(pr)
        cells = ["%g" % angle, ", ".join("%.2f" % x for x in pr), "%.2f +- %.2f" % (pm, ps), "%.3f" % (pm / pd_flat)]
        if angle in a.lg_angles:
            lr = col("liggghts", angle, "rate_kg_s")
            lm, ls = spread(lr)
            cells += [", ".join("%.2f" % x for x in lr), "%.2f +- %.2f" % (lm, ls),
                      "%.3f" % (lm / lg_flat) if lg_flat else "-", "%.3f" % (pm / lm)]
        else:
            cells += ["-", "-", "-", "-"]
        cells += ["%.2f" % (w_b * hopper_factor(angle, a.phi_d)), "%.2f" % (w_b * hopper_factor(angle, phi_d_flat))]
        L.append("| " + " | ".join(cells) + " |")
    L.append("")
    L.append("Settled bed at t = %g s (seed means): z_cm the mean centre height, z_top the mean centre height of the "
             "top 5 %%, phi the solid fraction and Z the contacts per sphere (neighbours closer than 1.01 d) in the box "
             "|x|, |y| < 0.07 m, 0.03 < z < 0.2 m above the orifice. Flow %g-%g s: the fraction of the spheres left "
             "in the hopper that moved less than 5 mm (the dead zone) and the angle of its boundary from the "
             "orifice edge (phi_d, from the horizontal). Orifice layer (centres within one d of the orifice plane, "
             "inside the orifice, frames every 0.1 s over the same interval): solid fraction phi_o, mean downward "
             "speed v_o, the rate they carry rho_p phi_o v_o a^2, and the mean angle of the sphere velocities from "
             "the vertical in the outer ring one d wide (edge) and inside it (centre)."
             % (a.bed_time, a.zones_t1, a.zones_t2))
    L.append("")
    L.append("| A, deg | code | z_cm, m | z_top, m | phi | Z | stagnant | phi_d, deg | phi_o | v_o, m/s "
             "| rho phi_o v_o a^2, kg/s | edge, deg | centre, deg |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for angle in a.angles:
        for code in ("polydem", "liggghts"):
            if not col(code, angle, "rate_kg_s"):
                continue
            m = {k: statistics.mean(col(code, angle, k)) for k in
                 ("bed_zcm_m", "bed_top_m", "packing_fraction", "coordination", "stagnant_fraction", "orifice_phi",
                  "orifice_vz_m_s", "orifice_w_kg_s", "edge_inflow_deg", "centre_inflow_deg")}
            phis = col(code, angle, "phi_d_deg")
            L.append("| %g | %s | %.3f | %.3f | %.3f | %.2f | %.3f | %s | %.3f | %.3f | %.2f | %.1f | %.1f |"
                     % (angle, code, m["bed_zcm_m"], m["bed_top_m"], m["packing_fraction"], m["coordination"],
                        m["stagnant_fraction"], "%.0f" % statistics.mean(phis) if len(phis) == len(a.seeds) else "-",
                        m["orifice_phi"], m["orifice_vz_m_s"], m["orifice_w_kg_s"], m["edge_inflow_deg"],
                        m["centre_inflow_deg"]))
    text = "\n".join(L) + "\n"
    with open(os.path.join(a.results, "table.md"), "w") as f:
        f.write(text)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
