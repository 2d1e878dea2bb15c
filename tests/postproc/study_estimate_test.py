#!/usr/bin/env python3
"""study/estimate.py's wall time: runs at once share the total, but no run ends before its own time.

One run of a shape alone must take that run's time (it was halved on two cores); two equal runs on two
cores take one run's time; four take two. The processor time of finished runs is read from their
run.json. usage: study_estimate_test.py SOURCE_DIR
"""
import io
import json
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
        estimate.finished_runs(results, ["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere"]))
    if count != 2 or abs(seconds - 42.5) > 1e-12:
        failures.append("measured: %d runs, %.1f s; expected 2 runs, 42.5 s" % (count, seconds))
    # Runs with results (left out of the estimate): a mass.csv and a run.json that says finished; the
    # running one has work ahead of it even with a mass.csv.
    for run in ("d1-sphere", "d2-sphere"):
        open(os.path.join(results, run, "mass.csv"), "w").close()
    with_results = list(estimate.runs_with_results(
        results, estimate.finished_runs(results, ["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere"])))
    if with_results != ["d1-sphere"]:
        failures.append("runs with results: %s; expected d1-sphere only" % with_results)
    # An archived run (archive.json and hopper_mass.csv, no mass.csv) has its results for status.py and
    # --results, which read archive trees, but not for Snakemake, which would run it again.
    for name in ("archive.json", "hopper_mass.csv"):
        open(os.path.join(results, "d3-sphere", name), "w").close()
    three = estimate.finished_runs(results, ["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere"])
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
    # The finished approach-#2 runs of a shape in one kind of hopper give the approach-#2 runs of that
    # shape and kind still to do their mean processor time, in place of the speed figure: d1-sphere's
    # 30.5 s the flat d2-sphere, d3-sphere's 12 s the sloped d4-sphere. A running run and an approach-#1
    # run (its contact points cost differently) are not counted.
    os.makedirs(os.path.join(results, "d1-ps3-cp1"))
    with open(os.path.join(results, "d1-ps3-cp1", "run.json"), "w") as f:
        json.dump({"status": "finished", "frame_timeline": {"columns": ["cpu_s"], "rows": [[500.0]]}}, f)
    matrix = ["d1-sphere", "d2-sphere", "d3-sphere", "d4-sphere", "d1-ps3-cp1"]
    by_shape = estimate.measured_by_shape(estimate.finished_runs(results, matrix))
    if by_shape != {("sphere", "flat"): [30.5], ("sphere", "sloped"): [12.0]}:
        failures.append("measured by shape: %s; expected sphere flat [30.5], sloped [12.0] only" % by_shape)
    for only, expected in ((["d2-sphere"], 30.5), (["d4-sphere"], 12.0), (["d2-sphere", "d4-sphere"], 30.5)):
        wall = estimate.estimate(dict(base, only=only), root, out=io.StringIO(), measured=by_shape)
        if abs(wall - expected) > 1e-9:
            failures.append("%s from measured runs on 2 cores: wall %.2f s, expected %.2f s"
                            % (" and ".join(only), wall, expected))
    # A flat run's time does not stand for a sloped run of the shape, nor an approach-#2 run's for an
    # approach-#1 run: both take the speed figure (design-aware: the cube's own flat fraction).
    cubes = dict(flat, designs=[1, 3], approach1={"designs": [1], "shapes": ["ps3"]})
    measured = {("ps3", "flat"): [7.0e5]}
    for only, design in ((["d3-ps3"], 3), (["d1-ps3-cp1"], 1)):
        wall = estimate.estimate(dict(cubes, only=only), root, out=io.StringIO(), measured=measured)
        expected = estimate.run_seconds(cubes, speeds, "ps3", design)
        if abs(wall - expected) > 1e-9 * expected:
            failures.append("%s beside a finished flat cube run: wall %.1f s, expected the speed figure's %.1f s"
                            % (only[0], wall, expected))
    wall = estimate.estimate(dict(cubes, only=["d1-ps3"]), root, out=io.StringIO(), measured=measured)
    if abs(wall - 7.0e5) > 1e-9 * 7.0e5:
        failures.append("d1-ps3 beside a finished flat cube run: wall %.1f s, expected its 7e5 s" % wall)
    # Without a speed file the measured shapes still give an estimate.
    os.rename(os.path.join(root, "speeds.json"), os.path.join(root, "speeds.moved"))
    wall = estimate.estimate(dict(base, only=["d2-sphere"]), root, out=io.StringIO(), measured=by_shape)
    if wall is None or abs(wall - 30.5) > 1e-9:
        failures.append("measured runs without a speed file: wall %s, expected 30.5 s" % wall)
if failures:
    print("\n".join(failures))
    sys.exit(1)
print("estimate: one run %.0f s alone, the wall time follows the longest run and the shared total" % one)
