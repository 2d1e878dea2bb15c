#!/usr/bin/env python3
"""Tables 4-6 of the archived study, recomputed here without the C++ tool, against `polydem-post tables`.

An independent implementation of the tables' definitions (study/README.md, postproc/DESIGN.md) from the
archived runs' hopper_mass.csv and run.json:
  residual  the hopper mass at the frame at t = 20 s, or at the last frame of a run that stopped
            earlier, in % of run.json's initial_mass_kg (Table 4, designs 1-2);
  rate      minus the least-squares slope of the frames' hopper mass over [gate_open_end, + window],
            the window 1 s for spheres and clusters in design 5, else 2 s;
  deviation 100 (rate / rate of the design's sphere run - 1) (Tables 5 and 6, designs 3-6).
Every cell of the tool's CSV files must agree to 1e-9 relative, every cell it leaves empty must have no
run, and the tables committed under study/results/full/tables must be the ones the tool makes from the
committed runs (an archive changed without its tables remade fails here).

usage: study_tables_crosscheck_test.py SOURCE_DIR POLYDEM_POST SCRATCH_DIR
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

source, post, scratch = sys.argv[1:4]
tree = os.path.join(source, "study", "results", "full")
EPS = 1e-9  # s: the tool's tolerance on frame times at a window's ends


def read_run(run):
    with open(os.path.join(tree, run, "run.json")) as f:
        info = json.load(f)
    with open(os.path.join(tree, run, "hopper_mass.csv")) as f:
        rows = list(csv.DictReader(f))
    return info, [float(r["time_s"]) for r in rows], [float(r["mass_in_hopper_kg"]) for r in rows]


def rate(times, mass, start, length):
    pts = [(t, m) for t, m in zip(times, mass) if start - EPS <= t <= start + length + EPS]
    mean_t = sum(t for t, _ in pts) / len(pts)
    mean_m = sum(m for _, m in pts) / len(pts)
    slope = sum((t - mean_t) * (m - mean_m) for t, m in pts) / sum((t - mean_t) ** 2 for t, _ in pts)
    return -slope


expected = {}  # (table, shape label, column) -> value
spheres = {}
runs = sorted(d for d in os.listdir(tree) if os.path.isfile(os.path.join(tree, d, "run.json")))
computed = {}
for run in runs:
    info, times, mass = read_run(run)
    scene = info["scene"]
    design, shape = int(scene["hopper.design"]), scene["particles.shape"]
    approach_one = shape.startswith("ps") and str(scene["polyhedra.contact_points"]) == "1"
    label = ("sphere" if shape == "sphere" else shape.upper()) + (" (#1)" if approach_one else "")
    at20 = [k for k, t in enumerate(times) if abs(t - 20.0) <= EPS]
    k = at20[0] if at20 else len(times) - 1
    round_body = shape == "sphere" or shape.startswith("cls")
    length = 1.0 if design == 5 and round_body else 2.0
    computed[(design, label)] = {
        "residual_percent": 100.0 * mass[k] / info["initial_mass_kg"], "residual_time_s": times[k],
        "rate_kg_per_s": rate(times, mass, float(scene["hopper.gate_open_end"]), length),
        "window_length_s": length}
    if label == "sphere":
        spheres[design] = computed[(design, label)]["rate_kg_per_s"]
for (design, label), v in computed.items():
    if design in (1, 2):
        for key in ("residual_percent", "residual_time_s"):
            expected[("table4", label, "design%d_%s" % (design, key))] = v[key]
    else:
        table = "table5" if design in (3, 4) else "table6"
        expected[(table, label, "design%d_rate_kg_per_s" % design)] = v["rate_kg_per_s"]
        expected[(table, label, "design%d_window_length_s" % design)] = v["window_length_s"]
        if label != "sphere" and design in spheres:
            expected[(table, label, "design%d_deviation_percent" % design)] = \
                100.0 * (v["rate_kg_per_s"] / spheres[design] - 1.0)

out = os.path.join(scratch, "tables")
shutil.rmtree(out, ignore_errors=True)
os.makedirs(scratch, exist_ok=True)
subprocess.run([post, "tables", tree, "--out", out, "--allow-mixed-binaries"], check=True,
               stdout=subprocess.DEVNULL)
failures, checked = [], 0
for table in ("table4", "table5", "table6"):
    with open(os.path.join(out, table + ".csv")) as f:
        for row in csv.DictReader(f):
            for column, text in row.items():
                want = expected.pop((table, row["shape"], column), None)
                if column == "shape" or not column.split("_", 1)[1] in (
                        "residual_percent", "residual_time_s", "rate_kg_per_s", "window_length_s",
                        "deviation_percent"):
                    continue
                if want is None:
                    if text != "":
                        failures.append("%s %s %s: the tool gives %s, no run gives it" % (table, row["shape"],
                                                                                          column, text))
                    continue
                checked += 1
                if text == "" or not math.isclose(float(text), want, rel_tol=1e-9, abs_tol=1e-12):
                    failures.append("%s %s %s: the tool gives %r, recomputed %r" % (table, row["shape"],
                                                                                   column, text, want))
failures += ["%s %s %s: recomputed %r, the tool gives no cell" % (t, s, c, v) for (t, s, c), v in expected.items()]
for name in ("table4.csv", "table5.csv", "table6.csv", "runs.csv", "steadiness.csv", "tables.md"):
    with open(os.path.join(out, name)) as a, open(os.path.join(tree, "tables", name)) as b:
        if a.read() != b.read():
            failures.append("study/results/full/tables/%s is not what polydem-post tables makes from the "
                            "committed runs: remake it (study/README.md, \"Keeping a run: archives\")" % name)
for f in failures:
    print("FAIL " + f)
if not failures:
    print("tables cross-check: %d cells of %d runs agree with the recomputation" % (checked, len(runs)))
sys.exit(1 if failures else 0)
