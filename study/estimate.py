#!/usr/bin/env python3
"""How long the study matrix takes, estimated before it starts from measured per-shape speeds.

A run of N bodies costs N body-steps per step until the gate starts to open, then on average
alive_fraction * N per step to its end time (bodies leave through the orifice; the fraction is measured
from finished runs, see study/config.yaml; a shape that keeps part of its fill in a flat-bottomed hopper
has its own, alive_fraction_flat, for designs 1-2). Its wall time is that cost divided by the shape's
speed in body-steps per second (study/speeds.json, written by study/measure_speeds.py: a settled design-1
bed, one thread). Runs that stop early (flow stopped, hopper empty) take less, so this is an upper bound
for them. Where the results tree already holds finished approach-#2 runs, an approach-#2 run to do is
instead given the processor time of a design x shape fit to them (design_shape_fit): log t = a_design +
b_shape by least squares, so a run's time is that of its shape's finished runs scaled by how much dearer
its design was than theirs for the shapes run in both. Every shape in a design drains much the same way
(design 4 took 1.5-1.7 times design 5's processor time for CLS1-3 and PS1 alike), so one design's runs
say how long its next one takes better than a small bed does, or than the runs of the same shape in the
same kind of hopper (flat or sloped) the estimate took until 2026-12-25: left out one at a time, the 32
archived runs that can be predicted were within 6.3 % of their time at the median and 27 % at most by
the fit, 27 % and 65 % by that mean or the speed figure (--leave-one-out prints the table). A run whose
shape or design has no finished run, or whose shape and design are joined by no chain of finished runs,
takes the speed figure, as approach-#1 runs always do (their contact points cost differently). Prints
one line per shape and hopper kind and the matrix's total for the given cores and threads per run.

usage: study/estimate.py [--configfile study/config.yaml] [--configfile study/quick.yaml ...] [--results DIR]
                         [--leave-one-out]
(--results: the finished runs of that tree are summed from their run.json, left out of the estimate, and
fitted for the runs to do; --leave-one-out: predict each finished run from the others and print the errors)
"""
import argparse
import json
import math
import os
import statistics
import sys

import yaml

# Bodies in 15 kg of each shape with the default sizes (hoppers/README.md, "Particle shapes").
BODIES_15KG = {"sphere": 1930, "cls1": 2320, "cls2": 3274, "cls3": 7053, "ps1": 2228, "ps2": 3032, "ps3": 5251}


def run_matrix(config):
    runs = [(d, s, False) for d in config["designs"] for s in config["shapes"]]
    runs += [(d, s, True) for d in config["approach1"]["designs"] for s in config["approach1"]["shapes"]]
    only = config.get("only") or []
    names = [("d%d-%s%s" % (d, s, "-cp1" if one else ""), d, s) for d, s, one in runs]
    return [r for r in names if not only or r[0] in only]


def alive_fraction(config, shape, design=None):
    """The mean share of a run's bodies still simulated after the opening: the shape's figure for a
    flat-bottomed hopper (designs 1-2, config alive_fraction_flat) where one is given, else the
    study-wide alive_fraction."""
    flat = config.get("alive_fraction_flat") or {}
    if design in (1, 2) and shape in flat:
        return flat[shape]
    return config["alive_fraction"]


def run_seconds(config, speeds, shape, design=None):
    """Estimated wall seconds of one run of this shape (in this design, when given) at one thread (None
    when no speed is known)."""
    speed = speeds.get(shape)
    if speed is None:
        return None
    bodies = BODIES_15KG[shape] * config["fill_kg"] / 15.0
    dt = speed["time_step_s"]
    before = config["gate_open_start"] / dt
    after = max(0.0, config["end_time"] - config["gate_open_start"]) / dt
    body_steps = bodies * (before + alive_fraction(config, shape, design) * after)
    return body_steps / speed["body_steps_per_second"]


def hopper_kind(design):
    """'flat' for the flat-bottomed designs 1-2, else 'sloped'."""
    return "flat" if design in (1, 2) else "sloped"


def design_shape_fit(runs):
    """The least-squares fit log t = a[design] + b[shape] to `runs`, (design, shape) -> processor seconds,
    as a function (design, shape) -> seconds, None where the fit says nothing: a design or shape with no
    run, or a pair in two parts of the matrix that no chain of runs joins (their a + b would be
    arbitrary). Found by alternating means, each of which lowers the squared error, to convergence."""
    runs = {key: math.log(seconds) for key, seconds in runs.items() if seconds and seconds > 0}
    parent = {}

    def root(node):
        while parent.setdefault(node, node) != node:
            node = parent[node]
        return node

    for design, shape in runs:
        parent[root(("shape", shape))] = root(("design", design))
    a = {design: 0.0 for design, _ in runs}
    b = {shape: 0.0 for _, shape in runs}
    for _ in range(10000):
        change = 0.0
        for shape in b:
            values = [log_t - a[d] for (d, s), log_t in runs.items() if s == shape]
            new = sum(values) / len(values)
            change, b[shape] = max(change, abs(new - b[shape])), new
        for design in a:
            values = [log_t - b[s] for (d, s), log_t in runs.items() if d == design]
            new = sum(values) / len(values)
            change, a[design] = max(change, abs(new - a[design])), new
        if change < 1e-12:
            break

    def predict(design, shape):
        if design not in a or shape not in b or root(("design", design)) != root(("shape", shape)):
            return None
        return math.exp(a[design] + b[shape])
    return predict


def estimate(config, root, out=sys.stderr, done=(), measured=None, spent=None):
    """Prints and returns the wall time of the matrix's runs not in `done`. `measured`: (design, shape) ->
    processor seconds of finished approach-#2 runs (measured_by_run); their design x shape fit is
    preferred to the speed figures for approach-#2 runs it can predict. `spent`: run -> processor seconds
    already spent on a run that will resume from its checkpoint (read_runs), taken off its estimate
    (down to zero for a run past it)."""
    measured = measured or {}
    spent = spent or {}
    fit = design_shape_fit(measured)
    path = os.path.join(root, config["speeds"])
    speeds = {}
    if os.path.exists(path):
        with open(path) as f:
            speeds = json.load(f)["shapes"]
    elif not measured:
        print("study: no speed figures (%s); run study/measure_speeds.py for an estimate" % path, file=out)
        return None
    per_shape = {}
    unknown = []
    longest = 0.0
    for name, design, shape in run_matrix(config):
        if name in done:
            continue
        approach_one = name.endswith("-cp1")
        group = (shape, hopper_kind(design) + (" #1" if approach_one else ""))
        fitted = None if approach_one else fit(design, shape)
        seconds = fitted if fitted is not None else run_seconds(config, speeds, shape, design)
        if seconds is None:
            unknown.append(name)
            continue
        seconds = max(0.0, seconds - spent.get(name, 0.0))
        count, total, from_fit = per_shape.get(group, (0, 0.0, 0))
        per_shape[group] = (count + 1, total + seconds, from_fit + (fitted is not None))
        longest = max(longest, seconds)
    threads = config["threads_per_run"]
    cores = config.get("cores", 2)
    # Two-thread runs: the speed-up measured by study/bench_threads.sh (config: two_thread_speedup).
    speedup = config.get("two_thread_speedup", 1.0) if threads >= 2 else 1.0
    parallel = max(1, cores // threads)
    total = sum(t for _, t, _ in per_shape.values())
    # Runs at once share the total, but no run finishes before its own time: a single run is not halved.
    wall = max(total / parallel, longest) / speedup
    print("study: estimated time of the %d runs to do (fill %g kg, end time %g s, %d thread(s) per run, "
          "%d at once), from %s%s:" % (sum(c for c, _, _ in per_shape.values()), config["fill_kg"],
                                       config["end_time"], threads, parallel, config["speeds"],
                                       " and the finished runs" if measured else ""), file=out)
    for (shape, kind), (count, seconds, from_fit) in sorted(per_shape.items(), key=lambda kv: -kv[1][1]):
        label = "%s %s" % (shape, kind)
        if from_fit == count:
            print("  %-13s %2d runs x %9s  (design x shape fit of the %d finished approach-#2 runs in this "
                  "tree)" % (label, count, duration(seconds / count), len(measured)), file=out)
            continue
        figure = speeds[shape]
        print("  %-13s %2d runs x %9s  (%s%.3g body-steps/s measured at load %.1f)"
              % (label, count, duration(seconds / count), "%d from the fit, the others " % from_fit
                 if from_fit else "", figure["body_steps_per_second"], figure["load_average_1min"]), file=out)
    if unknown:
        print("  no speed figure for: " + ", ".join(unknown), file=out)
    print("  total %s of one core; wall time about %s (an upper bound where runs stop early)"
          % (duration(total), duration(wall)), file=out)
    under_way = [run for run in spent if run not in done]
    if under_way:
        print("  (taken off: the %s of processor time already spent on %s, which resume%s from %s "
              "checkpoint%s)" % (duration(sum(spent[r] for r in under_way)), ", ".join(sorted(under_way)),
                 "s" if len(under_way) == 1 else "", "its" if len(under_way) == 1 else "their",
                 "" if len(under_way) == 1 else "s"), file=out)
    return wall


def run_record(results, run):
    """(status, processor seconds) of a run in the results tree, from one read of its run.json: the status
    it gives ("finished", "interrupted", "failed", "running"), None when there is no run.json,
    "unreadable" when the file is not a run record; the seconds from the last row of its frame timeline,
    None when it has none."""
    try:
        with open(os.path.join(results, run, "run.json")) as f:
            record = json.load(f)
        status = record.get("status")
    except FileNotFoundError:
        return None, None
    except (OSError, ValueError, AttributeError):
        return "unreadable", None
    try:
        timeline = record["frame_timeline"]
        cpu = float(timeline["rows"][-1][timeline["columns"].index("cpu_s")])
    except (KeyError, IndexError, TypeError, ValueError):
        cpu = None
    return (status if isinstance(status, str) else "unreadable"), cpu


def run_status(results, run):
    """The status its run.json gives a run in the results tree (run_record)."""
    return run_record(results, run)[0]


def read_runs(results, runs):
    """(finished, spent) from one read of each run.json of `runs` in the results tree, in the order of
    `runs`. finished: run -> processor seconds (None when its run.json has no frame timeline) of the runs
    whose run.json says finished; it serves the runs with results, the measured total and the fit below.
    spent: run -> processor seconds its run.json records, for the runs not finished that hold a
    checkpoint.bin: what a resume keeps (the record may be a little newer than the checkpoint, so this
    errs towards the short side by at most one checkpoint interval)."""
    finished, spent = {}, {}
    for run in runs:
        status, cpu = run_record(results, run)
        if status == "finished":
            finished[run] = cpu
        elif status not in (None, "unreadable") and cpu is not None and os.path.exists(
                os.path.join(results, run, "checkpoint.bin")):
            spent[run] = cpu
    return finished, spent


def runs_with_results(results, finished, archives=False):
    """The finished runs (read_runs) that also have a mass.csv (left out of the estimate), as a dict
    of the same kind. An interrupted or failed run still has its work ahead of it. With `archives`, an
    archived run (polydem-post archive: archive.json and hopper_mass.csv in place of the frames and
    mass.csv) counts too: status.py and --results read archive trees, where every run is one. Snakemake
    does not pass it: in a tree it runs into, a run without mass.csv is one it would run again."""
    def has_results(run):
        directory = os.path.join(results, run)
        if os.path.exists(os.path.join(directory, "mass.csv")):
            return True
        return archives and all(os.path.exists(os.path.join(directory, f))
                                for f in ("archive.json", "hopper_mass.csv"))
    return {r: cpu for r, cpu in finished.items() if has_results(r)}


def measured_seconds(finished):
    """Processor seconds the finished runs (read_runs) took, read from their run.json (the last row
    of its frame timeline), and how many runs that is; runs without a timeline are skipped."""
    seconds = [cpu for cpu in finished.values() if cpu is not None]
    return sum(seconds, 0.0), len(seconds)


def measured_by_run(finished):
    """(design, shape) -> processor seconds of each finished (read_runs) approach-#2 run (run names
    dN-SHAPE; the approach-#1 runs dN-SHAPE-cp1 are left out, their contact points cost differently)."""
    by_run = {}
    for run, cpu in finished.items():
        parts = run.split("-")
        if len(parts) == 2 and cpu is not None:
            by_run[(int(parts[0][1:]), parts[1])] = cpu
    return by_run


def leave_one_out(config, speeds, measured, out=sys.stdout):
    """Predicts each run in `measured` from the others by the fit, and by what the estimate used before
    it (the mean of the shape's runs in the same kind of hopper, else the speed figure); prints each
    run's errors and their median and largest size."""
    errors = {"fit": [], "kind mean or speed figure": []}
    print("run          processor    fit        kind mean / speed figure", file=out)
    for (design, shape), seconds in sorted(measured.items()):
        rest = {key: t for key, t in measured.items() if key != (design, shape)}
        fitted = design_shape_fit(rest)(design, shape)
        same = [t for (d, s), t in rest.items() if s == shape and hopper_kind(d) == hopper_kind(design)]
        before = sum(same) / len(same) if same else run_seconds(config, speeds, shape, design)
        cells = []
        for label, value in (("fit", fitted), ("kind mean or speed figure", before)):
            if value is None:
                cells.append("%-10s" % "-")
                continue
            errors[label].append(value / seconds - 1.0)
            cells.append("%-10s" % ("%+.0f %%" % (100.0 * (value / seconds - 1.0))))
        print("d%d-%-9s %9s    %s %s" % (design, shape, duration(seconds), cells[0], cells[1]), file=out)
    for label, values in errors.items():
        if values:
            sizes = [abs(v) for v in values]
            print("%s: %d runs predicted, median error %.1f %%, largest %.1f %%"
                  % (label, len(sizes), 100.0 * statistics.median(sizes), 100.0 * max(sizes)), file=out)
    return errors


def duration(seconds):
    seconds = int(round(seconds))
    if seconds >= 86400:
        return "%dd%02dh" % (seconds // 86400, seconds % 86400 // 3600)
    if seconds >= 3600:
        return "%dh%02dm" % (seconds // 3600, seconds % 3600 // 60)
    if seconds >= 60:
        return "%dm%02ds" % (seconds // 60, seconds % 60)
    return "%ds" % seconds


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--configfile", action="append", default=[])
    parser.add_argument("--results", metavar="DIR",
                        help="a results tree: its finished runs are measured (run.json), not estimated")
    parser.add_argument("--leave-one-out", action="store_true",
                        help="with --results: predict each finished run from the others and print the errors")
    args = parser.parse_args()
    if args.leave_one_out and not args.results:
        parser.error("--leave-one-out needs --results DIR")
    config = {}
    for file in [os.path.join(here, "config.yaml")] + args.configfile:
        with open(file) as f:
            config.update(yaml.safe_load(f) or {})
    done, spent = (), None
    if args.results:
        runs = [name for name, _, _ in run_matrix(config)]
        finished, spent = read_runs(args.results, runs)
        done = runs_with_results(args.results, finished, archives=True)
        seconds, count = measured_seconds(finished)
        print("study: %d finished runs in %s took %s of processor time (their run.json)"
              % (count, args.results, duration(seconds)))
    measured = measured_by_run(finished) if args.results else None
    if args.leave_one_out:
        with open(os.path.join(os.path.dirname(here), config["speeds"])) as f:
            leave_one_out(config, json.load(f)["shapes"], measured)
        return
    estimate(config, os.path.dirname(here), out=sys.stdout, done=done, measured=measured, spent=spent)


if __name__ == "__main__":
    main()
