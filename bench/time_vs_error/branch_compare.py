#!/usr/bin/env python3
"""A run against its branches (polydem-solve --branch): what a changed key does from one state on.

usage: bench/time_vs_error/branch_compare.py PARENT BRANCH [BRANCH ...]

PARENT is the finished run the branches left (it went on unchanged from the branch point); each BRANCH
is a finished run whose run.json names PARENT's state in "branched_from" (same step). From run.json and
mass.csv of each, printed as a Markdown table:
  stop       why and when the run ended (flow stop, empty hopper, end time);
  residual   mass in the hopper at the end, kg and % of the fill (after a flow stop it holds to 20 s by
             the stop's criterion);
  rate       minus the least-squares slope of the hopper mass over the first second after the branch
             point, kg/s;
  L1         the mean distance of the two hopper-mass curves from the branch point to the earlier end,
             in % of the fill (integral of |m_branch - m_parent| dt / fill / span);
  CPU        processor seconds after the branch point: the run's total less the parent's at the branch
             point (branched_from.cpu_seconds; the histories are one up to there), and the ratio to
             PARENT's;
  asleep     the fraction of body-steps after the branch point spent asleep (the body-steps at the
             branch point interpolated in the frame timeline between the frames either side).
One pair is one trajectory each: the bed is chaotic, so a difference no larger than what a change of
seed does (bench/time_vs_error/README.md, the seed spreads) is not an effect of the change.
"""
import bisect
import json
import os
import sys


def load(run):
    with open(os.path.join(run, "run.json")) as f:
        record = json.load(f)
    times, masses = [], []
    with open(os.path.join(run, "mass.csv")) as f:
        header = f.readline().strip().split(",")
        t_col, m_col = header.index("time_s"), header.index("mass_in_hopper_kg")
        for line in f:
            fields = line.strip().split(",")
            if len(fields) == len(header):
                times.append(float(fields[t_col]))
                masses.append(float(fields[m_col]))
    return record, times, masses


def slope(times, masses, start, end):
    pts = [(t, m) for t, m in zip(times, masses) if start - 1e-12 <= t <= end + 1e-12]
    n = len(pts)
    if n < 3:
        return float("nan")
    mt = sum(t for t, _ in pts) / n
    mm = sum(m for _, m in pts) / n
    sxx = sum((t - mt) ** 2 for t, _ in pts)
    return sum((t - mt) * (m - mm) for t, m in pts) / sxx


def mass_at(times, masses, t):
    """The hopper mass at t: the row at or before it (rows every output.mass_interval); a run that
    ended earlier holds its last value."""
    k = bisect.bisect_right(times, t + 1e-12) - 1
    return masses[max(k, 0)]


def timeline_value(record, column, t):
    tl = record["frame_timeline"]
    rows, cols = tl["rows"], tl["columns"]
    ti, ci = cols.index("time_s"), cols.index(column)
    for a, b in zip(rows, rows[1:]):
        if a[ti] <= t <= b[ti]:
            w = (t - a[ti]) / (b[ti] - a[ti]) if b[ti] > a[ti] else 0.0
            return a[ci] + w * (b[ci] - a[ci])
    return rows[-1][ci]


def describe(record):
    stop = record.get("stop", {})
    return "%s at %.3f s" % (stop.get("reason", "?"), record["simulated_time_s"])


def main(argv):
    if len(argv) < 3:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    parent_dir, branch_dirs = argv[1], argv[2:]
    parent, pt, pm = load(parent_dir)
    if parent.get("status") != "finished":
        print("%s: status %s, not finished" % (parent_dir, parent.get("status")), file=sys.stderr)
        return 2
    fill = parent["initial_mass_kg"]
    rows = []
    point = None
    for d in branch_dirs:
        record, t, m = load(d)
        origin = record.get("branched_from")
        if origin is None or record.get("status") != "finished":
            print("%s: not a finished branch (status %s, branched_from %s)"
                  % (d, record.get("status"), "present" if origin else "missing"), file=sys.stderr)
            return 2
        if point is None:
            point = origin
        elif origin["step"] != point["step"]:
            print("%s: branched at step %d, the others at %d" % (d, origin["step"], point["step"]), file=sys.stderr)
            return 2
        rows.append((d, record, t, m, origin))
    t0, cpu0 = point["simulated_time_s"], point["cpu_seconds"]

    def figures(record, t, m, reference):
        end = record["simulated_time_s"]
        residual = record["mass_in_hopper_kg"]
        rate = -slope(t, m, t0, t0 + 1.0)
        cpu = record["frame_timeline"]["rows"][-1][record["frame_timeline"]["columns"].index("cpu_s")] - cpu0
        body_steps = record["profile_s"]["body_steps"] - timeline_value(record, "body_steps", t0)
        asleep = record["profile_s"].get("asleep_body_steps", 0) / body_steps if body_steps > 0 else 0.0
        l1 = None
        if reference is not None:
            rt, rm = reference
            span_end = min(end, rt[-1], t[-1])
            grid = [x for x in t if t0 - 1e-12 <= x <= span_end + 1e-12]
            if len(grid) > 1:
                acc = 0.0
                for a, b in zip(grid, grid[1:]):
                    acc += abs(mass_at(t, m, a) - mass_at(rt, rm, a)) * (b - a)
                l1 = acc / fill / (grid[-1] - grid[0]) * 100.0
        return describe(record), residual, rate, l1, cpu, asleep

    print("branch point: %s, step %d, t = %.4f s; fill %.3f kg" % (parent_dir, point["step"], t0, fill))
    print()
    print("| run | changed | stop | residual | rate, 1 s after the branch | L1 | CPU after the branch (parent / run) | asleep |")
    print("|---|---|---|---|---|---|---|---|")
    p_stop, p_res, p_rate, _, p_cpu, p_asleep = figures(parent, pt, pm, None)
    print("| %s (parent) | - | %s | %.3f kg (%.2f %%) | %.3f kg/s | - | %.0f s | %.1f %% |"
          % (os.path.basename(os.path.normpath(parent_dir)), p_stop, p_res, 100 * p_res / fill, p_rate, p_cpu,
             100 * p_asleep))
    for d, record, t, m, origin in rows:
        stop, res, rate, l1, cpu, asleep = figures(record, t, m, (pt, pm))
        print("| %s | %s | %s | %.3f kg (%.2f %%; %+.1f %%) | %.3f kg/s (%+.1f %%) | %s | %.0f s (%.2fx) | %.1f %% |"
              % (os.path.basename(os.path.normpath(d)), "; ".join(origin["changed"]) or "nothing", stop, res,
                 100 * res / fill, 100 * (res - p_res) / p_res if p_res else float("nan"), rate,
                 100 * (rate - p_rate) / p_rate if p_rate else float("nan"),
                 "%.2f %%" % l1 if l1 is not None else "-", cpu, p_cpu / cpu if cpu > 0 else float("nan"),
                 100 * asleep))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
