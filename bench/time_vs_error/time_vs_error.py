#!/usr/bin/python3
"""Run time against error (issue 10): what each speed-up of a hopper run costs in accuracy.

usage: bench/time_vs_error/time_vs_error.py [--quick] [--runs DIR] [--results DIR] [options]
       (from anywhere, after scripts/build.sh; see README.md here)

For every shape family it runs a reference -- the reduced design-1 hopper below with conservative
settings: time.dt = auto, the Fast Common Plane, contact points #2, the mean of multi-point forces, the
default Verlet skin, no flow-stop criterion (the run goes to time.end_time) -- over three fill seeds,
and then each variant of VARIANTS (one seed) that applies to the family. Each variant is a list of
--set overrides on top of the reference's; two value forms are expanded per family:
  time.dt=K*auto           K times the family's reference step (the step `auto` chooses);
  time.dt=translational    the step `auto` would choose if the shortest contact were computed with
                           the body mass m instead of the rotational min(m, I_min / R^2).
A variant whose key the solver does not know (polydem-solve --list-keys) is listed as "key missing"
instead of run, so a variant for a feature still to land is one line in VARIANTS.

Metrics, each against the seed-1 reference (the variants run with seed 1; mass in the hopper m(t)
from mass.csv):
  L1        integral of |m_variant(t) - m_ref(t)| over [gate_open_start, end_time], divided by the fill
            mass and by that span: the mean distance of the discharge curves as a fraction of the fill;
  rate      minus the least-squares slope of m(t) over the rate window (the same fit is checked
            against polydem-post discharge's mass.csv rate for every seed-1 reference, over a window
            holding three frames);
  residual  m(end_time) as a fraction of the fill (a run that stopped early holds its last value);
  bed KE    the kinetic energy per kg when the gate starts to open (run.json): a step too coarse
            for the bed that the solver does not stop shows as a bed that has not come to rest;
and their seed spread: the largest deviation of reference seed 2 or 3 from reference seed 1 in the
same metric, i.e. what a change of seed alone does. A variant is "beyond spread" when a deviation is
larger than that spread, and "ok" for a default when its rate and residual deviations are both within
2 % and within the spread.
Run time is the solver's processor time (run.json frame timeline): on this shared machine the wall
time of a one-thread run mostly measures the other load. Speed-up = reference processor time (mean of
the seeds) / the variant's.

Runs that finished before with the same overrides and the same solver binary are reused, so a killed
program resumes and a second call only redoes the analysis; a run that an earlier call left going
is waited for. At most --jobs runs at once, each `nice -n 10` with one thread: the references first,
then the variants of spheres and clusters, then those of the polyhedra, each in the order of VARIANTS.
Writes RESULTS/table.md, RESULTS/table.csv, RESULTS/pareto.png and RESULTS/pareto_dev.png
(vtkChartXY through pvbatch, see pareto_chart.py) and prints the table.
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import re
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# The reduced scene: design 1 (flat bottom, 6d orifice, 1d of floor beside it in y as in the paper)
# in a box 0.3 m wide instead of 0.4 (3d of floor beside the orifice in x instead of 5d), 1 kg
# instead of 15 kg (a bed about 3 cm, one to two bodies, deep), the gate opening 0.25-0.4 s, the run
# ending at 1.0 s. Sized to the budget: the whole full mode is about 20 processor-minutes. Frames
# every 0.1 s (the metrics come from mass.csv, every 1 ms).
MODES = {
    "full": {
        "scene": "hoppers/design1.cfg",
        "sets": ["hopper.width=0.3", "hopper.height=0.4", "fill.mass=1.0", "hopper.gate_open_start=0.25",
                 "hopper.gate_open_end=0.4", "time.end_time=1.0", "stop.enabled=false",
                 "output.frame_interval=0.1"],
        "gate_open_start": 0.25,
        "end_time": 1.0,
        "rate_window": (0.35, 0.15),  # start, length [s]: the drain of the bed above the orifice
        "check_window": (0.3, 0.2),  # the cross-check with polydem-post, which needs three frames in it
        "families": ["sphere", "cls1", "ps1", "ps3"],
        "seeds": [1, 2, 3],
    },
    # A few minutes on an idle machine: 0.2 kg (a layer one body deep), spheres and PS1, two seeds,
    # four variants. A smoke check of the chain, not figures to quote.
    "quick": {
        "scene": "hoppers/design1.cfg",
        "sets": ["hopper.width=0.3", "hopper.height=0.4", "fill.mass=0.2", "hopper.gate_open_start=0.15",
                 "hopper.gate_open_end=0.25", "time.end_time=0.6", "stop.enabled=false",
                 "output.frame_interval=0.1"],
        "gate_open_start": 0.15,
        "end_time": 0.6,
        "rate_window": (0.2, 0.1),
        "check_window": (0.1, 0.2),
        "families": ["sphere", "ps1"],
        "seeds": [1, 2],
        "variants": ["dt x2", "dt x4", "flow stop", "Cundall"],
    },
}

SPHERE, CLUSTER, POLY = "sphere", "cluster", "polyhedron"
FAMILY_KIND = {"sphere": SPHERE, "cls1": CLUSTER, "cls2": CLUSTER, "cls3": CLUSTER,
               "ps1": POLY, "ps2": POLY, "ps3": POLY}
ALL, NONSPHERE = (SPHERE, CLUSTER, POLY), (CLUSTER, POLY)

# name, kinds it applies to, overrides on top of the reference. A "dt xK" ladder stops at the first
# rung that goes unstable (exit 3): the larger rungs are listed as not run.
VARIANTS = [
    ("dt x2", ALL, ["time.dt=2*auto", "time.allow_coarse_step=true"]),
    ("dt x4", ALL, ["time.dt=4*auto", "time.allow_coarse_step=true"]),
    ("dt x8", ALL, ["time.dt=8*auto", "time.allow_coarse_step=true"]),
    ("dt x16", ALL, ["time.dt=16*auto", "time.allow_coarse_step=true"]),
    ("dt x32", ALL, ["time.dt=32*auto", "time.allow_coarse_step=true"]),
    ("dt x64", ALL, ["time.dt=64*auto", "time.allow_coarse_step=true"]),
    ("flow stop", ALL, ["stop.enabled=true", "stop.margin=0.3", "stop.idle_time=0.3"]),
    ("dt 1e-5 s", NONSPHERE, ["time.dt=1e-5", "time.allow_coarse_step=true"]),
    ("translational dt", NONSPHERE, ["time.dt=translational", "time.allow_coarse_step=true"]),
    ("skin x2", ALL, ["neighbour.skin=5e-3"]),
    ("Cundall", (POLY,), ["polyhedra.common_plane=cundall"]),
    ("contact points #1", (POLY,), ["polyhedra.contact_points=1"]),
    ("sum of forces", NONSPHERE, ["particles.multi_contact=sum"]),
    ("asleep", ALL, ["world.sleep=on"]),
]
LADDER = re.compile(r"^dt x(\d+)$")

SOLVER = os.path.join(ROOT, "build", "solver", "polydem-solve")
POST = os.path.join(ROOT, "build", "postproc", "polydem-post")
POST_RATE = re.compile(r"mass\.csv ([0-9.eE+-]+) kg/s from (\d+) rows")
UNSTABLE = 3


def set_args(sets):
    return [a for s in sets for a in ("--set", s)]


def sets_of(command_line):
    """The --set values of a recorded command line, in order."""
    words = command_line.split()
    return [words[i + 1] for i, w in enumerate(words[:-1]) if w in ("--set", "-s")]


class Solver:
    """The binary, its known keys and the hash it records (to reuse only runs of the same binary)."""

    def __init__(self, path, probe_dir):
        self.path = path
        listed = subprocess.run([path, "--list-keys"], stdout=subprocess.PIPE, text=True, check=True).stdout
        self.keys = set(re.findall(r"^([a-z_]+\.[a-z_]+) ", listed, re.M))
        self.probe_dir = probe_dir
        self.binary_hash = None

    def probe(self, mode, family):
        """Runs the family's reference for one step: the automatic step, the shortest contact, the
        template's mass properties (for the translational criterion) and the binary hash."""
        out = os.path.join(self.probe_dir, family)
        cmd = [self.path, os.path.join(ROOT, mode["scene"]), "--out", out, "--overwrite", "--threads", "1",
               "--log-interval", "0"] + set_args(mode["sets"] + ["particles.shape=" + family,
                                                                   "time.end_time=1e-6"])
        log = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if log.returncode != 0:
            sys.exit("probe of %s failed (exit %d): %s" % (family, log.returncode, log.stdout[-1500:]))
        with open(os.path.join(out, "run.json")) as f:
            rj = json.load(f)
        self.binary_hash = rj["provenance"]["binary_hash"]
        info = {"dt_auto": rj["time_step_s"], "t_c": rj["shortest_contact_s"],
                "mass_interval": rj["scene"]["output.mass_interval"]}
        info["dt_translational"] = translational_step(log.stdout, info, FAMILY_KIND[family])
        return info


def mass_properties(log):
    """(mass kg, I_min kg m^2, bounding radius m) from the template line polydem-solve prints."""
    def unit(value, u, scale):
        return float(value) * scale.get(u, 1.0)
    m = re.search(r"mass ([0-9.eE+-]+) (k?g)\b", log)
    r = re.search(r"bounding radius ([0-9.eE+-]+) (m|mm)\b", log)
    i = re.search(r"principal inertia \(?([0-9.eE+-]+),? ([0-9.eE+-]+),? ([0-9.eE+-]+)\)? kg m\^2", log)
    if not (m and r and i):
        sys.exit("cannot read the template's mass properties from polydem-solve's output:\n" + log[-1500:])
    mass = unit(m.group(1), m.group(2), {"g": 1e-3})
    radius = unit(r.group(1), r.group(2), {"mm": 1e-3})
    return mass, min(float(x) for x in i.groups()), radius


def translational_step(log, info, kind):
    """The step `auto` would take with the translational mass m instead of min(m, I_min / R^2).
    The contact duration of the linear law with the dashpot set from e scales as sqrt(reduced mass), so
    t_c grows by sqrt(m / m_eff); `auto` takes t_c / 50 rounded down to divide output.mass_interval."""
    if kind == SPHERE:
        return info["dt_auto"]
    mass, i_min, radius = mass_properties(log)
    m_eff = min(mass, i_min / radius ** 2)
    t_c = info["t_c"] * math.sqrt(mass / m_eff)
    interval = info["mass_interval"]
    return interval / math.ceil(interval / (t_c / 50.0) - 1e-9)


def expand(sets, info):
    out = []
    for s in sets:
        key, value = s.split("=", 1)
        if key == "time.dt" and value.endswith("*auto"):
            value = "%.10g" % (float(value[:-5]) * info["dt_auto"])
        elif key == "time.dt" and value == "translational":
            value = "%.10g" % info["dt_translational"]
        out.append(key + "=" + value)
    return out


class Run:
    def __init__(self, family, variant, seed, sets, directory):
        self.family, self.variant, self.seed, self.sets, self.dir = family, variant, seed, sets, directory
        self.status = "pending"
        self.note = ""
        self.rj = None
        self.load = None


def finished_before(run, solver):
    try:
        with open(os.path.join(run.dir, "run.json")) as f:
            rj = json.load(f)
    except (OSError, ValueError):
        return None
    if rj.get("provenance", {}).get("binary_hash") != solver.binary_hash:
        return None
    if sets_of(rj.get("command_line", "")) != run.sets:
        return None
    return rj if rj.get("status") == "finished" else None


def wait_if_running(run):
    """A run still going in another process (an earlier call of this program that was stopped while
    its solvers went on) is waited for rather than started again."""
    try:
        with open(os.path.join(run.dir, "run.json")) as f:
            rj = json.load(f)
        pid = int(rj["process"]["pid"])
        with open("/proc/%d/cmdline" % pid, "rb") as f:
            alive = rj.get("status") == "running" and run.dir.encode() in f.read()
    except (OSError, ValueError, KeyError):
        return
    while alive and os.path.exists("/proc/%d" % pid):
        time.sleep(5)


def execute(run, solver, mode):
    """Runs one simulation (or reuses it); sets run.status to finished, unstable or failed."""
    wait_if_running(run)
    rj = finished_before(run, solver)
    if rj is None and os.path.exists(os.path.join(run.dir, "unstable.txt")):
        with open(os.path.join(run.dir, "unstable.txt")) as f:
            if f.readline().strip() == " ".join(run.sets) + " " + solver.binary_hash:
                run.status, run.note = "unstable", f.read().strip()
                return run
    if rj is not None:
        run.rj, run.status = rj, "finished"
        run.load = rj.get("tve_load")
        return run
    os.makedirs(os.path.dirname(run.dir), exist_ok=True)
    cmd = ["nice", "-n", "10", solver.path, os.path.join(ROOT, mode["scene"]), "--out", run.dir,
           "--overwrite", "--threads", "1", "--log-interval", "120"] + set_args(run.sets)
    load0 = os.getloadavg()[0]
    with open(run.dir + ".log", "w") as log:
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT).returncode
    load = (load0 + os.getloadavg()[0]) / 2
    if rc == UNSTABLE:
        with open(run.dir + ".log") as log:
            lines = [l for l in log.read().splitlines() if "simulation stopped" in l or "error" in l.lower()]
        note = lines[-1].split("simulation stopped: ")[-1].split("; the contact")[0] if lines else "exit 3"
        run.status, run.note = "unstable", note[:200]
        with open(os.path.join(run.dir, "unstable.txt"), "w") as f:
            f.write(" ".join(run.sets) + " " + solver.binary_hash + "\n" + run.note + "\n")
        return run
    if rc != 0:
        run.status, run.note = "failed", "exit %d, see %s.log" % (rc, run.dir)
        return run
    with open(os.path.join(run.dir, "run.json")) as f:
        run.rj = json.load(f)
    run.rj["tve_load"] = load
    with open(os.path.join(run.dir, "run.json"), "w") as f:
        json.dump(run.rj, f, indent=1)
    run.status, run.load = "finished", load
    return run


# ---- metrics -------------------------------------------------------------------------------------

def curve(run, mode):
    """m(t) on a 1 ms grid over [gate_open_start, end_time]; a run that stopped early holds its last row."""
    times, masses = [], []
    with open(os.path.join(run.dir, "mass.csv")) as f:
        for row in csv.DictReader(f):
            times.append(float(row["time_s"]))
            masses.append(float(row["mass_in_hopper_kg"]))
    t0, t1 = mode["gate_open_start"], mode["end_time"]
    n = int(round((t1 - t0) / 1e-3))
    grid = [t0 + k * 1e-3 for k in range(n + 1)]
    out, j = [], 0
    for t in grid:
        while j + 1 < len(times) and times[j + 1] <= t:
            j += 1
        if j + 1 < len(times) and times[j] < t:
            w = (t - times[j]) / (times[j + 1] - times[j])
            out.append(masses[j] + w * (masses[j + 1] - masses[j]))
        else:
            out.append(masses[j])
    return grid, out


def fitted_rate(points, window):
    """Minus the least-squares slope of (t, m) over the points inside the window; and their count."""
    start, length = window
    pts = [(t, m) for t, m in points if start - 1e-9 <= t <= start + length + 1e-9]
    tm = statistics.fmean(t for t, _ in pts)
    mm = statistics.fmean(m for _, m in pts)
    return -sum((t - tm) * (m - mm) for t, m in pts) / sum((t - tm) ** 2 for t, _ in pts), len(pts)


def raw_rate(run, window):
    """The fit on the raw mass.csv rows, as polydem-post fits them (for the cross-check)."""
    with open(os.path.join(run.dir, "mass.csv")) as f:
        rows = [(float(r["time_s"]), float(r["mass_in_hopper_kg"])) for r in csv.DictReader(f)]
    return fitted_rate(rows, window)


def cross_check(run, window):
    """polydem-post discharge's mass.csv rate over the window against ours, to 1e-6 relative."""
    out = subprocess.run([POST, "discharge", run.dir, "--window-start", str(window[0]), "--window-length",
                          str(window[1])], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    found = POST_RATE.search(out.stdout)
    if out.returncode != 0 or not found:
        sys.exit("polydem-post discharge %s failed (exit %d):\n%s" % (run.dir, out.returncode, out.stdout[-800:]))
    ours, rows = raw_rate(run, window)
    theirs = float(found.group(1))
    if int(found.group(2)) != rows or abs(ours - theirs) > 1e-6 * abs(theirs) + 5e-4:
        sys.exit("rate cross-check failed for %s: ours %.6g kg/s from %d rows, polydem-post %.6g from %s"
                 % (run.dir, ours, rows, theirs, found.group(2)))
    return theirs


def cpu_seconds(rj):
    tl = rj["frame_timeline"]
    return tl["rows"][-1][tl["columns"].index("cpu_s")]


def measure(run, mode):
    grid, m = curve(run, mode)
    fill = run.rj["initial_mass_kg"]
    return {"grid": grid, "m": m, "fill": fill, "rate": fitted_rate(zip(grid, m), mode["rate_window"])[0],
            "residual": m[-1] / fill, "cpu": cpu_seconds(run.rj), "wall": run.rj["wall_seconds"],
            "dt": run.rj["time_step_s"], "end": run.rj["stop"]["time_s"], "reason": run.rj["stop"]["reason"],
            "ke_gate": run.rj["gate_opening"]["kinetic_energy_j_per_kg"]}


def l1(a, b, fill):
    """Mean |a - b| over the grid (trapezoid rule) as a fraction of the fill."""
    s = sum(0.5 * (abs(a[k] - b[k]) + abs(a[k + 1] - b[k + 1])) for k in range(len(a) - 1))
    return s / (len(a) - 1) / fill


def pct(x, ref):
    return 100.0 * (x - ref) / ref


# ---- the program ---------------------------------------------------------------------------------

def plan(mode, families, solver, infos, runs_dir, only, ref_seeds):
    variants = [v for v in VARIANTS if only is None or v[0] in only]
    refs, rest = [], []
    for fam in families:
        base = mode["sets"] + ["particles.shape=" + fam]
        for seed in mode["seeds"][:ref_seeds.get(fam, len(mode["seeds"]))]:
            refs.append(Run(fam, "reference", seed, base + ["fill.seed=%d" % seed],
                            os.path.join(runs_dir, fam, "ref_s%d" % seed)))
    for name, kinds, sets in variants:
        for fam in families:
            if FAMILY_KIND[fam] not in kinds:
                continue
            full = mode["sets"] + ["particles.shape=" + fam, "fill.seed=1"] + expand(sets, infos[fam])
            slug = re.sub(r"[^a-z0-9]+", "_", name.lower()).strip("_")
            r = Run(fam, name, 1, full, os.path.join(runs_dir, fam, slug + "_s1"))
            missing = [s.split("=")[0] for s in sets if s.split("=")[0] not in solver.keys]
            if missing:
                r.status, r.note = "key missing", "the solver has no key " + ", ".join(missing)
            rest.append(r)
    return refs, rest


def run_all(runs, solver, mode, jobs):
    """Runs in order, at most `jobs` at once; a ladder rung waits for the rung below and is skipped
    if that one went unstable."""
    todo = [r for r in runs if r.status == "pending"]
    # References first, then every variant of the cheap families (spheres, clusters), then the
    # polyhedra variant by variant: what a cut-short call leaves undone is the dearest.
    todo.sort(key=lambda r: (r.variant != "reference", FAMILY_KIND[r.family] == POLY))
    below = {}
    for r in todo:
        k = LADDER.match(r.variant)
        if k:
            below[id(r)] = next((q for q in todo if q.family == r.family and LADDER.match(q.variant)
                                 and int(LADDER.match(q.variant).group(1)) == int(k.group(1)) // 2), None)
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        running = {}
        while todo or running:
            ready = [r for r in todo if below.get(id(r)) is None or below[id(r)].status not in ("pending", "running")]
            while ready and len(running) < jobs:
                r = ready.pop(0)
                todo.remove(r)
                b = below.get(id(r))
                if b is not None and b.status in ("unstable", "not run"):
                    r.status, r.note = "not run", "a smaller step was unstable"
                    continue
                r.status = "running"
                running[pool.submit(execute, r, solver, mode)] = r
                print("  run %-7s %-18s seed %d" % (r.family, r.variant, r.seed), flush=True)
            if not running:
                continue
            done, _ = concurrent.futures.wait(running, return_when=concurrent.futures.FIRST_COMPLETED)
            for fut in done:
                r = running.pop(fut)
                fut.result()
                print("  done %-7s %-18s seed %d: %s %s" % (r.family, r.variant, r.seed, r.status, r.note),
                      flush=True)


def fmt(x, spec):
    return "" if x is None else format(x, spec)


def analyse(mode, families, refs, rest):
    rows = []
    summary = {}
    for fam in families:
        rs = [r for r in refs if r.family == fam and r.status == "finished"]
        if not rs or rs[0].seed != 1:
            summary[fam] = None
            continue
        ms = [measure(r, mode) for r in rs]
        cross = cross_check(rs[0], mode["check_window"])
        # Variants run with seed 1, so they are compared with the seed-1 reference; the yardstick is
        # what a change of seed alone does to the same metric.
        one, fill = ms[0], ms[0]["fill"]
        ref = {"rate": one["rate"], "residual": one["residual"], "m": one["m"], "fill": fill, "dt": one["dt"],
               "cpu": statistics.fmean(m["cpu"] for m in ms), "cross": cross, "seeds": len(ms)}
        others = ms[1:]
        ref["spread_l1"] = max(l1(m["m"], one["m"], fill) for m in others) if others else None
        ref["spread_rate"] = max(abs(pct(m["rate"], one["rate"])) for m in others) if others else None
        ref["spread_res"] = max(abs(pct(m["residual"], one["residual"])) for m in others) if others else None
        summary[fam] = ref
        for r, m in zip(rs, ms):
            rows.append(row_of(r, m, ref, fam))
        for r in (q for q in rest if q.family == fam):
            if r.status != "finished":
                rows.append({"family": fam, "variant": r.variant, "seed": r.seed, "status": r.status,
                             "overrides": overrides_of(r, mode), "note": r.note})
                continue
            rows.append(row_of(r, measure(r, mode), ref, fam))
    return rows, summary


def overrides_of(r, mode):
    base = mode["sets"] + ["particles.shape=" + r.family, "fill.seed=%d" % r.seed]
    return " ".join(s for s in r.sets if s not in base)


def row_of(r, m, ref, fam):
    d = {"family": fam, "variant": r.variant, "seed": r.seed, "status": r.status, "dt": m["dt"],
         "l1": 100 * l1(m["m"], ref["m"], ref["fill"]), "rate": m["rate"], "rate_dev": pct(m["rate"], ref["rate"]),
         "residual": 100 * m["residual"], "res_dev": pct(m["residual"], ref["residual"]), "cpu": m["cpu"],
         "wall": m["wall"], "speedup": ref["cpu"] / m["cpu"], "load": r.load, "end": m["end"],
         "reason": m["reason"], "ke_gate": m["ke_gate"], "overrides": "", "note": r.note}
    if r.variant != "reference" and ref["seeds"] == 1:
        d["overrides"] = overrides_of(r, MODE)
        d["beyond"] = d["ok"] = "no spread (1 seed)"
    elif r.variant != "reference":
        d["overrides"] = overrides_of(r, MODE)
        beyond = []
        if d["l1"] > 100 * ref["spread_l1"]:
            beyond.append("L1")
        if abs(d["rate_dev"]) > ref["spread_rate"]:
            beyond.append("rate")
        if abs(d["res_dev"]) > ref["spread_res"]:
            beyond.append("residual")
        d["beyond"] = " ".join(beyond) if beyond else "-"
        d["ok"] = ("yes" if abs(d["rate_dev"]) <= min(2.0, ref["spread_rate"])
                   and abs(d["res_dev"]) <= min(2.0, ref["spread_res"]) else "no")
    return d


COLUMNS = [("family", "family"), ("variant", "variant"), ("seed", "seed"), ("status", "status"),
           ("dt", "dt [s]"), ("l1", "L1 [% fill]"), ("rate", "rate [kg/s]"), ("rate_dev", "rate dev [%]"),
           ("residual", "residual [% fill]"), ("res_dev", "residual dev [%]"), ("beyond", "beyond spread"),
           ("ok", "ok"), ("ke_gate", "bed KE at the gate [J/kg]"), ("cpu", "CPU [s]"), ("wall", "wall [s]"), ("speedup", "speed-up"),
           ("load", "load"), ("end", "end [s]"), ("reason", "stop reason"), ("overrides", "overrides"),
           ("note", "note")]
# The Markdown table: one section per family, the status folded into the figures.
MD_COLUMNS = [c for c in COLUMNS if c[0] not in ("family", "status", "load", "reason", "note")]
FORMATS = {"dt": ".4g", "l1": ".3f", "rate": ".3f", "rate_dev": "+.1f", "residual": ".2f", "res_dev": "+.1f",
           "ke_gate": ".2g", "cpu": ".1f", "wall": ".0f", "speedup": ".2f", "load": ".1f", "end": ".3g"}


def cell(row, key):
    v = row.get(key)
    if v is None:
        return ""
    return format(v, FORMATS[key]) if key in FORMATS else str(v)


def md_row(row):
    cells = [cell(row, k).replace("|", "/") for k, _ in MD_COLUMNS]
    if row["status"] != "finished":
        i = [k for k, _ in MD_COLUMNS].index("l1")
        cells[i] = "**%s**" % row["status"] + (": " + row["note"] if row.get("note") else "")
    elif row.get("reason") and row["reason"] != "end_time":
        i = [k for k, _ in MD_COLUMNS].index("end")
        cells[i] += " (%s)" % row["reason"]
    return "| " + " | ".join(cells) + " |"


def write_tables(rows, summary, results, header):
    os.makedirs(results, exist_ok=True)
    with open(os.path.join(results, "table.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([k for k, _ in COLUMNS])
        for row in rows:
            w.writerow(["" if row.get(k) is None else row.get(k) for k, _ in COLUMNS])
    lines = header + ["", "Reference (seed 1; CPU: mean of the seeds) and seed spread (largest deviation of "
                      "seed 2 or 3 from seed 1):", "",
                      "| family | seeds | dt auto [s] | rate [kg/s] | spread [%] | residual [% fill] | spread [%] | "
                      "L1 spread [% fill] | CPU [s] | seed 1 rate over the check window: polydem-post = ours [kg/s] |",
                      "|---|---|---|---|---|---|---|---|---|---|"]
    for fam, ref in summary.items():
        if ref is None:
            lines.append("| %s | reference not finished | | | | | | | | |" % fam)
            continue
        spread = ("%.1f" % ref["spread_rate"], "%.1f" % ref["spread_res"], "%.3f" % (100 * ref["spread_l1"])) \
            if ref["seeds"] > 1 else ("1 seed",) * 3
        lines.append("| %s | %d | %.4g | %.3f | %s | %.2f | %s | %s | %.1f | %.3f |" % (
            fam, ref["seeds"], ref["dt"], ref["rate"], spread[0], 100 * ref["residual"], spread[1], spread[2],
            ref["cpu"], ref["cross"]))
    for fam in summary:
        lines += ["", "### " + fam, "", "| " + " | ".join(t for _, t in MD_COLUMNS) + " |",
                  "|" + "---|" * len(MD_COLUMNS)]
        lines += [md_row(row) for row in rows if row["family"] == fam]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(results, "table.md"), "w") as f:
        f.write(text)
    return text


def chart(results):
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", "pvbatch", os.path.join(HERE, "pareto_chart.py"),
           os.path.join(results, "table.csv"), os.path.join(results, "pareto.png")]
    out = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if out.returncode != 0:
        sys.exit("pareto_chart.py failed (exit %d):\n%s" % (out.returncode, out.stdout[-1500:]))


MODE = None


def main():
    global MODE, POST
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="the few-minute smoke check (0.2 kg, sphere and ps1)")
    ap.add_argument("--runs", default=None, help="run directories (default build/time_vs_error/<mode>)")
    ap.add_argument("--results", default=None,
                    help="table and picture (default build/time_vs_error/<mode>/results; the committed "
                         "ones are bench/time_vs_error/results)")
    ap.add_argument("--families", default=None, help="comma-separated subset of the mode's families")
    ap.add_argument("--only", default=None, help="comma-separated variant names to run (default all)")
    ap.add_argument("--jobs", type=int, default=2, help="simulations at once (default 2)")
    ap.add_argument("--ref-seeds", default="", help="fewer reference seeds for some families, e.g. ps3=1 "
                    "(with one seed a family has no spread and no verdict)")
    ap.add_argument("--analyse-only", action="store_true", help="run nothing; table from the runs on disk")
    ap.add_argument("--no-chart", action="store_true", help="skip the PNG")
    ap.add_argument("--solver", default=SOLVER, help="polydem-solve to run (default build/solver/...): a copy "
                    "keeps a long call on one binary while the build moves on")
    ap.add_argument("--post", default=POST, help="polydem-post for the rate cross-check (default build/...)")
    args = ap.parse_args()
    name = "quick" if args.quick else "full"
    MODE = mode = MODES[name]
    runs_dir = os.path.abspath(args.runs or os.path.join(ROOT, "build", "time_vs_error", name))
    results = os.path.abspath(args.results or os.path.join(runs_dir, "results"))
    families = args.families.split(",") if args.families else mode["families"]
    ref_seeds = {f: int(n) for f, n in (x.split("=") for x in args.ref_seeds.split(",") if x)}
    only = set(args.only.split(",")) if args.only else (set(mode["variants"]) if "variants" in mode else None)
    POST = os.path.abspath(args.post)
    for p in (args.solver, POST):
        if not os.access(p, os.X_OK):
            sys.exit("%s not found: build first (bash scripts/build.sh)" % p)
    solver = Solver(os.path.abspath(args.solver), os.path.join(runs_dir, "probe"))
    infos = {fam: solver.probe(mode, fam) for fam in families}
    for fam in families:
        print("%-7s dt auto %.5g s, translational %.5g s, t_c %.5g s" % (
            fam, infos[fam]["dt_auto"], infos[fam]["dt_translational"], infos[fam]["t_c"]))
    refs, rest = plan(mode, families, solver, infos, runs_dir, only, ref_seeds)
    start = time.time()
    load0 = os.getloadavg()
    if args.analyse_only:
        for r in refs + rest:
            if r.status == "pending":
                rj = finished_before(r, solver)
                if rj is not None:
                    r.rj, r.status, r.load = rj, "finished", rj.get("tve_load")
                elif os.path.exists(os.path.join(r.dir, "unstable.txt")):
                    execute(r, solver, mode)
                else:
                    r.status, r.note = "not run", ""
    else:
        run_all(refs + rest, solver, mode, args.jobs)
    rows, summary = analyse(mode, families, refs, rest)
    git = subprocess.run(["git", "-C", ROOT, "log", "-1", "--format=%h", "--", "solver"], stdout=subprocess.PIPE,
                         text=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no", "solver"],
                           stdout=subprocess.PIPE, text=True).stdout.strip()
    header = ["# Run time against error (%s mode)" % name, "",
              "Solver binary hash %s, built from the solver/ of commit %s%s. Scene: `%s` with `%s`; rate window %.2f-%.2f s; "
              "L1 over %.2f-%.2f s. This call%s: %.0f s of wall time, load average %.1f at the start, %.1f at "
              "the end (1, 5, 15 min at the start: %s)." % (
                  solver.binary_hash, git, " (solver/ modified)" if dirty else "", mode["scene"],
                  " ".join(mode["sets"]), mode["rate_window"][0], sum(mode["rate_window"]),
                  mode["gate_open_start"], mode["end_time"],
                  " (analysis of the runs on disk only; each run's load is in table.csv)" if args.analyse_only else "",
                  time.time() - start, load0[0],
                  os.getloadavg()[0], ", ".join("%.1f" % x for x in load0))]
    print(write_tables(rows, summary, results, header))
    if not args.no_chart:
        chart(results)
        print("wrote", os.path.join(results, "pareto.png"))


if __name__ == "__main__":
    main()
