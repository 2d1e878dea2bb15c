#!/usr/bin/env python3
"""Where each run of the study stands, read from the run directories of a results tree.

One line per run of the matrix (study/config.yaml, then any --configfile, then --only): finished (why it
stopped, when, the mass left, its processor time), running (the simulated time reached of its end time,
the mass in the hopper, processor time so far, the processor time to its end time at the rate of its last
second of simulated time, and whether its process still lives on this machine), interrupted (where, and
whether a checkpoint will let it resume), failed (the solver's error), or not started. Then the totals
and the estimate of what is left (study/estimate.py). A study runs for hours to days: this answers "how
far along is it?" without reading logs.

A run.json that says "running" is the solver's own record, rewritten at every frame; its process is
alive when run.json's pid exists on this host and boot with the start time the solver recorded (a pid
reused by another process has another start time). On another host nothing can be said, and the line
says so.

usage: study/status.py [--configfile FILE ...] [--results DIR] [--only RUN ...]
"""
import argparse
import json
import os
import signal
import socket
import sys

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import estimate  # noqa: E402


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return "unreadable"


def boot_id():
    try:
        with open("/proc/sys/kernel/random/boot_id") as f:
            return f.read().strip()
    except OSError:
        return None


def process_alive(process):
    """True / False when it can be told here, None when the run was on another host or boot."""
    if not isinstance(process, dict):
        return None
    if process.get("host") != socket.gethostname() or process.get("boot_id") != boot_id():
        return None
    try:
        with open("/proc/%d/stat" % int(process["pid"])) as f:
            stat = f.read()
    except (OSError, ValueError, KeyError, TypeError):
        return False
    # Field 22 (start time in clock ticks) counts from after the command name, which may hold spaces.
    fields = stat[stat.rfind(")") + 2:].split()
    # A zombie (state Z or X) is dead, awaiting reaping; where no init reaps orphans it stays one.
    if fields and fields[0] in ("Z", "X"):
        return False
    return len(fields) > 19 and fields[19] == str(process.get("start_ticks"))


def cpu_seconds(record):
    try:
        timeline = record["frame_timeline"]
        return float(timeline["rows"][-1][timeline["columns"].index("cpu_s")])
    except (KeyError, IndexError, TypeError, ValueError):
        return None


# The frames a projection looks back over: 1 s of simulated time at the study's 0.05 s frame interval.
RECENT_FRAMES = 20


def remaining_text(record):
    """For a run not yet ended: the processor time it needs to its end time at the rate of its last
    RECENT_FRAMES frames (a bed's cost per simulated second changes as it drains, so the mean since the
    start would mislead), as text; empty without two frames of the timeline to measure from."""
    try:
        timeline = record["frame_timeline"]
        t_col, cpu_col = timeline["columns"].index("time_s"), timeline["columns"].index("cpu_s")
        rows = timeline["rows"]
        last, first = rows[-1], rows[max(0, len(rows) - 1 - RECENT_FRAMES)]
        span = float(last[t_col]) - float(first[t_col])
        per_second = (float(last[cpu_col]) - float(first[cpu_col])) / span
        left = float(record["end_time_s"]) - float(last[t_col])
    except (KeyError, IndexError, TypeError, ValueError, ZeroDivisionError):
        return ""
    if not (span > 0.0 and per_second >= 0.0 and left >= 0.0):
        return ""
    stop = record.get("stop") if isinstance(record.get("stop"), dict) else {}
    early = "; less if the flow stop ends it" if stop.get("enabled") is True else ""
    return "; about %s more to %g s at the rate of its last %.2g s (%s per simulated second%s)" % (
        estimate.duration(left * per_second), float(record["end_time_s"]), span,
        estimate.duration(per_second), early)


def hopper_mass_now(directory):
    """The mass in the hopper on the last complete row of the run's mass.csv (run.json holds it only once
    the run has ended), as text; "?" without one."""
    try:
        with open(os.path.join(directory, "mass.csv"), "rb") as f:
            f.seek(0, os.SEEK_END)
            f.seek(max(0, f.tell() - 512))
            lines = f.read().decode("ascii", "replace").split("\n")
    except OSError:
        return "?"
    for line in reversed(lines[1:-1] if len(lines) > 2 else lines[:-1]):
        fields = line.split(",")
        try:
            return "%.3f" % float(fields[1])
        except (IndexError, ValueError):
            continue
    return "?"


def number(record, key, fmt):
    value = record.get(key)
    return fmt % value if isinstance(value, (int, float)) else "?"


def describe(results, run):
    """(state, text) of one run: state is finished, running, interrupted, failed, stale, missing or
    unreadable; text the rest of its line."""
    directory = os.path.join(results, run)
    record = read_json(os.path.join(directory, "run.json"))
    if record is None:
        return "missing", "not started"
    if not isinstance(record, dict) or not isinstance(record.get("status"), str):
        return "unreadable", "run.json is not a run record"
    status = record["status"]
    cpu = cpu_seconds(record)
    cpu_text = estimate.duration(cpu) if cpu is not None else "?"
    t = number(record, "simulated_time_s", "%.3f")
    end = number(record, "end_time_s", "%g")
    mass = number(record, "mass_in_hopper_kg", "%.3f") if status == "finished" else hopper_mass_now(directory)
    stop = record.get("stop") if isinstance(record.get("stop"), dict) else {}
    if status == "finished":
        reason = stop.get("reason", "?")
        at = stop.get("time_s", record.get("simulated_time_s"))
        at_text = "%.3f s" % at if isinstance(at, (int, float)) else "?"
        return "finished", "%s at %s, %s kg left, %s of processor time" % (reason, at_text, mass, cpu_text)
    if status == "running":
        alive = process_alive(record.get("process"))
        updated = record.get("updated_at_utc", "?")
        text = "t = %s of %s s, %s kg in the hopper, %s of processor time so far%s, record of %s" % (
            t, end, mass, cpu_text, remaining_text(record), updated)
        if alive is False:
            return "stale", text + "; its process is gone (killed?): the workflow redoes it" + (
                " from its checkpoint" if os.path.exists(os.path.join(directory, "checkpoint.bin")) else "")
        if alive is None:
            return "running", text + "; on another host or boot, so whether it still runs is not known here"
        return "running", text
    if status == "interrupted":
        signal = record.get("interrupted", {}).get("signal", "a signal") if isinstance(
            record.get("interrupted"), dict) else "a signal"
        resume = "resumes from its checkpoint" if os.path.exists(
            os.path.join(directory, "checkpoint.bin")) else "no checkpoint: redone from t = 0"
        return "interrupted", "by %s at t = %s of %s s, %s kg in the hopper, %s of processor time; %s" % (
            signal, t, end, mass, cpu_text, resume)
    if status == "failed":
        return "failed", "at t = %s s: %s" % (t, record.get("error", "no error recorded"))
    return "unreadable", "status '%s' is not one the solver writes" % status


def main(argv=None):
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `status.py | head` ends quietly
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--configfile", action="append", default=[], help="as for snakemake (e.g. study/quick.yaml)")
    parser.add_argument("--results", metavar="DIR", help="the results tree (default: the configuration's)")
    parser.add_argument("--only", nargs="+", metavar="RUN", help="these runs only")
    args = parser.parse_args(argv)
    config = {}
    for file in [os.path.join(HERE, "config.yaml")] + args.configfile:
        with open(file) as f:
            config.update(yaml.safe_load(f) or {})
    if args.only:
        config["only"] = args.only
    root = os.path.dirname(HERE)
    results = args.results or config["results"]
    if not os.path.isabs(results):
        results = os.path.join(root, results) if not args.results else os.path.abspath(results)
    runs = [name for name, _, _ in estimate.run_matrix(config)]
    unknown = [r for r in (args.only or []) if r not in runs]
    if unknown:
        print("study/status.py: --only %s: not a run of the matrix (its runs are named like d1-sphere, "
              "d4-cls2, d1-ps3-cp1)" % " ".join(unknown), file=sys.stderr)
        return 2
    if not os.path.isdir(results):
        print("study: %s does not exist yet: none of the %d runs has started" % (results, len(runs)))
        return 0
    counts = {}
    width = max(len(r) for r in runs)
    for run in runs:
        state, text = describe(results, run)
        counts[state] = counts.get(state, 0) + 1
        print("%-*s  %-11s %s" % (width, run, state, text))
    order = ("finished", "running", "stale", "interrupted", "failed", "unreadable", "missing")
    print("study: %d runs in %s: %s" % (len(runs), results, ", ".join(
        "%d %s" % (counts[s], "not started" if s == "missing" else s) for s in order if s in counts)))
    finished, spent = estimate.read_runs(results, runs)
    seconds, count = estimate.measured_seconds(finished)
    if count:
        print("study: the %d finished runs took %s of processor time" % (count, estimate.duration(seconds)))
    if len(finished) < len(runs):
        done = estimate.runs_with_results(results, finished, archives=True)
        estimate.estimate(config, root, out=sys.stdout, done=done,
                          measured=estimate.measured_by_run(finished), spent=spent)
    return 0


if __name__ == "__main__":
    sys.exit(main())
