#!/usr/bin/env python3
"""study/estimate.py's wall time: runs at once share the total, but no run ends before its own time.

One run of a shape alone must take that run's time (it was halved on two cores); two equal runs on two
cores take one run's time; four take two. The processor time of finished runs is read from their
run.json, and their design x shape fit predicts the runs it can reach and no others.
usage: study_estimate_test.py SOURCE_DIR
"""
import io
import json
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.join(sys.argv[1], "study"))
import estimate  # noqa: E402

speed = {"body_steps_per_second": 1.0e6, "time_step_s": 1.0e-5, "load_average_1min": 0.0}
slow = dict(speed, body_steps_per_second=1.0e5)  # a run ten times dearer per body-step
speeds = {"sphere": speed, "ps3": slow}
with tempfile.TemporaryDirectory() as root:
    with open(os.path.join(root, "speeds.json"), "w") as f:
        json.dump({"shapes": speeds}, f)
    base = {"designs": [1, 2, 3, 4], "shapes": ["sphere"], "approach1": {"designs": [], "shapes": []},
            "fill_kg": 15, "gate_open_start": 1.0, "end_time": 20, "alive_fraction": 0.1,
            "threads_per_run": 1, "cores": 2, "speeds": "speeds.json"}
    one = estimate.run_seconds(base, {"sphere": speed}, "sphere")
    failures = []
    for only, expected in ((["d1-sphere"], one), (["d1-sphere", "d2-sphere"], one),
                           (["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere"], 2 * one)):
        wall = estimate.estimate(dict(base, only=only), root, out=io.StringIO())
        if abs(wall - expected) > 1e-9 * expected:
            failures.append("%d run(s) on 2 cores: wall %.1f s, expected %.1f s" % (len(only), wall, expected))
    # Processor time already spent on a run that resumes from its checkpoint is taken off its estimate,
    # down to zero.
    for spent, expected in ((100.0, one - 100.0), (2 * one, 0.0)):
        wall = estimate.estimate(dict(base, only=["d1-sphere"]), root, out=io.StringIO(),
                                 spent={"d1-sphere": spent})
        if abs(wall - expected) > 1e-9 * one:
            failures.append("d1-sphere with %.0f s spent: wall %.1f s, expected %.1f s" % (spent, wall, expected))
    # One long run beside a short one: the long one sets the wall time.
    mixed = dict(base, only=["d1-sphere", "d1-ps3"], shapes=["sphere", "ps3"])
    long_run = estimate.run_seconds(mixed, speeds, "ps3")
    wall = estimate.estimate(mixed, root, out=io.StringIO())
    if abs(wall - long_run) > 1e-9 * long_run:
        failures.append("a long and a short run: wall %.1f s, expected the long run's %.1f s" % (wall, long_run))
    # A shape's own fraction for a flat-bottomed hopper (designs 1-2) sets the work after the opening
    # there, and only there: 1 s before it and 19 s after, at 0.1 or 0.4 of the bodies.
    flat = dict(mixed, alive_fraction_flat={"ps3": 0.4})
    for design, fraction in ((1, 0.4), (2, 0.4), (3, 0.1), (6, 0.1)):
        seconds = estimate.run_seconds(flat, speeds, "ps3", design)
        expected = estimate.BODIES_15KG["ps3"] * (1.0 + fraction * 19.0) / 1.0e-5 / 1.0e5
        if abs(seconds - expected) > 1e-9 * expected:
            failures.append("ps3 in design %d: %.1f s, expected %.1f s (alive fraction %.1f)"
                            % (design, seconds, expected, fraction))
    if abs(estimate.run_seconds(flat, speeds, "sphere", 1) - one) > 1e-9 * one:
        failures.append("a shape without its own flat fraction did not take the study-wide one")
    # Finished runs are measured from their run.json (last frame-timeline row's cpu_s); a run still
    # running, or a directory without a readable run.json, is not counted.
    results = os.path.join(root, "results")
    for run, status, cpu in (("d1-sphere", "finished", 30.5), ("d2-sphere", "running", 1000.0),
                             ("d3-sphere", "finished", 12.0)):
        os.makedirs(os.path.join(results, run))
        with open(os.path.join(results, run, "run.json"), "w") as f:
            json.dump({"status": status, "frame_timeline": {
                "columns": ["time_s", "wall_s", "cpu_s"], "rows": [[0.0, 0.0, 0.0], [1.0, 99.0, cpu]]}}, f)
    os.makedirs(os.path.join(results, "d4-sphere"))
    seconds, count = estimate.measured_seconds(
        estimate.read_runs(results, ["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere"])[0])
    if count != 2 or abs(seconds - 42.5) > 1e-12:
        failures.append("measured: %d runs, %.1f s; expected 2 runs, 42.5 s" % (count, seconds))
    # Runs with results (left out of the estimate): a mass.csv and a run.json that says finished; the
    # running one has work ahead of it even with a mass.csv.
    for run in ("d1-sphere", "d2-sphere"):
        open(os.path.join(results, run, "mass.csv"), "w").close()
    with_results = list(estimate.runs_with_results(
        results, estimate.read_runs(results, ["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere"])[0]))
    if with_results != ["d1-sphere"]:
        failures.append("runs with results: %s; expected d1-sphere only" % with_results)
    # An archived run (archive.json and hopper_mass.csv, no mass.csv) has its results for status.py and
    # --results, which read archive trees, but not for Snakemake, which would run it again.
    for name in ("archive.json", "hopper_mass.csv"):
        open(os.path.join(results, "d3-sphere", name), "w").close()
    three = estimate.read_runs(results, ["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere"])[0]
    archived = list(estimate.runs_with_results(results, three, archives=True))
    if archived != ["d1-sphere", "d3-sphere"]:
        failures.append("runs with results, archives counted: %s; expected d1-sphere, d3-sphere" % archived)
    if list(estimate.runs_with_results(results, three)) != ["d1-sphere"]:
        failures.append("an archived run counted as a run with results for Snakemake")
    os.remove(os.path.join(results, "d3-sphere", "hopper_mass.csv"))
    if list(estimate.runs_with_results(results, three, archives=True)) != ["d1-sphere"]:
        failures.append("an archive without hopper_mass.csv counted as a run with results")
    os.remove(os.path.join(results, "d3-sphere", "archive.json"))
    if [estimate.run_status(results, r) for r in ("d2-sphere", "d4-sphere")] != ["running", None]:
        failures.append("run_status of a running run and of a directory without run.json")
    # The finished approach-#2 runs, (design, shape) -> processor seconds: a running run and an
    # approach-#1 run (its contact points cost differently) are not among them.
    os.makedirs(os.path.join(results, "d1-ps3-cp1"))
    with open(os.path.join(results, "d1-ps3-cp1", "run.json"), "w") as f:
        json.dump({"status": "finished", "frame_timeline": {"columns": ["cpu_s"], "rows": [[500.0]]}}, f)
    matrix = ["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere", "d1-ps3-cp1"]
    by_run = estimate.measured_by_run(estimate.read_runs(results, matrix)[0])
    if by_run != {(1, "sphere"): 30.5, (3, "sphere"): 12.0}:
        failures.append("measured by run: %s; expected d1-sphere 30.5, d3-sphere 12.0 only" % by_run)
    # The design x shape fit: times that are a design's factor times a shape's are predicted exactly for
    # a pair never run (d2-ps3 from d2-sphere and the two shapes' ratio in designs 1 and 3), whatever
    # that pair's kind of hopper; an approach-#1 run and a pair that no chain of runs joins (design 4,
    # run for a shape run nowhere else) take the speed figure.
    factor = {1: 1.0, 2: 1.6, 3: 0.7, 4: 2.0}
    cost = {"sphere": 50.0, "ps3": 4000.0, "cls1": 300.0}
    pairs = [(1, "sphere"), (2, "sphere"), (3, "sphere"), (1, "ps3"), (3, "ps3"), (4, "cls1")]
    runs = {(d, s): factor[d] * cost[s] for d, s in pairs}
    fit = estimate.design_shape_fit(runs)
    for design, shape in ((2, "ps3"), (1, "sphere"), (3, "ps3")):
        expected = factor[design] * cost[shape]
        got = fit(design, shape)
        if got is None or abs(got - expected) > 1e-9 * expected:
            failures.append("fit of d%d-%s: %s, expected %.1f s" % (design, shape, got, expected))
    for design, shape in ((4, "ps3"), (1, "cls1"), (5, "sphere"), (1, "ps2")):
        if fit(design, shape) is not None:
            failures.append("fit of d%d-%s: %s, expected none (no chain of runs joins them)"
                            % (design, shape, fit(design, shape)))
    # A run that does not fit exactly: the least-squares fit halves the disagreement of two designs.
    noisy = dict(runs)
    noisy[(3, "ps3")] *= math.exp(0.2)
    got = estimate.design_shape_fit(noisy)(2, "ps3")
    expected = factor[2] * cost["ps3"] * math.exp(0.1)
    if got is None or abs(got - expected) > 1e-6 * expected:
        failures.append("least-squares fit of d2-ps3 with d3-ps3 20 %% off: %s, expected %.1f s"
                        % (got, expected))
    cubes = dict(flat, designs=[1, 2, 3, 4], shapes=["sphere", "ps3"],
                 approach1={"designs": [1], "shapes": ["ps3"]})
    wall = estimate.estimate(dict(cubes, only=["d2-ps3"]), root, out=io.StringIO(), measured=runs)
    if abs(wall - factor[2] * cost["ps3"]) > 1e-9 * wall:
        failures.append("d2-ps3 from the fit: wall %.1f s, expected %.1f s" % (wall, factor[2] * cost["ps3"]))
    for only, shape, design in ((["d1-ps3-cp1"], "ps3", 1), (["d4-ps3"], "ps3", 4)):
        wall = estimate.estimate(dict(cubes, only=only), root, out=io.StringIO(), measured=runs)
        expected = estimate.run_seconds(cubes, speeds, shape, design)
        if abs(wall - expected) > 1e-9 * expected:
            failures.append("%s beside the finished runs: wall %.1f s, expected the speed figure's %.1f s"
                            % (only[0], wall, expected))
    # Without a speed file the measured shapes still give an estimate.
    os.rename(os.path.join(root, "speeds.json"), os.path.join(root, "speeds.moved"))
    wall = estimate.estimate(dict(base, only=["d2-sphere"]), root, out=io.StringIO(), measured=runs)
    if wall is None or abs(wall - factor[2] * cost["sphere"]) > 1e-9 * wall:
        failures.append("measured runs without a speed file: wall %s, expected %.1f s"
                        % (wall, factor[2] * cost["sphere"]))
if failures:
    print("\n".join(failures))
    sys.exit(1)
print("estimate: one run %.0f s alone, the wall time follows the longest run and the shared total" % one)
