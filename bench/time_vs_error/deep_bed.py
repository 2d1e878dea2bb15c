#!/usr/bin/env python3
"""Twice the time step, or sleep, in the study's own bed: 15 kg, gate at 1.0-1.2 s, the study's flow stop.

The time-against-error table (README.md) runs a 1 kg bed, whose seed-to-seed spread (3-15 %) is larger
than the 2 % a default must keep, so it could not say whether t_c / 25 (twice `time.dt = auto`) is
good enough. This runs the full study bed instead, several fill seeds at each step, and compares the
means: the discharge rate (least-squares slope of the hopper mass over 1.2-2.2 s, the study's window)
and the residual (mass left when the run ends, by the flow stop or at 20 s, as a share of the fill).
`--sleep` adds a variant at the x1 step with `world.sleep=on` (resting bodies asleep), reported with
the share of body-steps asleep; `--design N` runs hoppers/designN.cfg instead of design 1.

usage: bench/time_vs_error/deep_bed.py [--families sphere,cls1] [--seeds 1,2,3] [--factors 1,2]
                                        [--sleep] [--design 1] [--jobs 2] [--runs DIR]
                                        [--solver build/solver/polydem-solve]
Finished runs (run.json with status "finished") are reused, so a stopped call resumes. Prints one line
per run and a table per family. Not part of CI: a CLS1 run takes about 12 minutes of one core.
"""
import argparse
import concurrent.futures
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
STUDY = ["--set", "fill.mass=15.0", "--set", "hopper.gate_open_start=1.0", "--set", "hopper.gate_open_end=1.2",
         "--set", "time.end_time=20.0"]
WINDOW = (1.2, 2.2)
# Relative cost per run, only to order the jobs.
BODY_COST = {"sphere": 1.0, "cls1": 14.0, "cls2": 18.0, "cls3": 60.0, "ps1": 80.0, "ps2": 140.0, "ps3": 230.0}


def scene(design):
    return os.path.join(ROOT, "hoppers", "design%d.cfg" % design)


def prefix(design):
    """Run names of design 1 carry no prefix (the runs of the first table are reused)."""
    return "" if design == 1 else "d%d-" % design


def auto_step(solver, family, runs, design):
    """The step `time.dt = auto` takes for this family in this bed (from a 0.1 ms run's run.json)."""
    out = os.path.join(runs, prefix(design) + "auto-" + family)
    subprocess.run([solver, scene(design), "--quiet", "--out", out, "--overwrite", "--threads", "1",
                    "--set", "particles.shape=" + family] + STUDY + ["--set", "time.end_time=1e-4"],
                   check=True)
    with open(os.path.join(out, "run.json")) as f:
        return json.load(f)["time_step_s"]


def finished(out):
    try:
        with open(os.path.join(out, "run.json")) as f:
            return json.load(f)["status"] == "finished"
    except (OSError, ValueError, KeyError):
        return False


# A variant: its label in run names and tables, the factor on the auto step, and further overrides.
SLEEP = ("sleep", 1.0, ["--set", "world.sleep=on"])


def factor_variant(factor):
    return ("dt%g" % factor, factor, [])


def run(solver, family, seed, variant, dt, runs, design):
    label, factor, extra = variant
    out = os.path.join(runs, "%s%s-seed%d-%s" % (prefix(design), family, seed, label))
    if not finished(out):
        command = [solver, scene(design), "--quiet", "--out", out, "--overwrite", "--threads", "1",
                   "--set", "particles.shape=" + family, "--set", "fill.seed=%d" % seed] + STUDY + extra
        if factor != 1:
            command += ["--set", "time.dt=%r" % (factor * dt)]
        subprocess.run(command, check=True)
    return out


def metrics(out):
    times, masses = [], []
    with open(os.path.join(out, "mass.csv")) as f:
        header = f.readline().strip().split(",")
        t_col, m_col = header.index("time_s"), header.index("mass_in_hopper_kg")
        for line in f:
            cells = line.split(",")
            times.append(float(cells[t_col]))
            masses.append(float(cells[m_col]))
    window = [(t, m) for t, m in zip(times, masses) if WINDOW[0] <= t <= WINDOW[1]]
    mean_t = statistics.fmean(t for t, _ in window)
    mean_m = statistics.fmean(m for _, m in window)
    slope = sum((t - mean_t) * (m - mean_m) for t, m in window) / sum((t - mean_t) ** 2 for t, _ in window)
    with open(os.path.join(out, "run.json")) as f:
        info = json.load(f)
    timeline = info["frame_timeline"]
    cpu = timeline["rows"][-1][timeline["columns"].index("cpu_s")]
    profile = info["profile_s"]
    asleep = profile["asleep_body_steps"] / profile["body_steps"] if profile.get("body_steps") else 0.0
    return {"rate": -slope, "residual": masses[-1] / masses[0], "end": times[-1], "cpu": cpu,
            "stop": info["stop"]["reason"], "hash": info["state_hash"], "asleep": asleep}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--families", default="sphere,cls1")
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--factors", default="1,2")
    p.add_argument("--sleep", action="store_true", help="add the x1 step with world.sleep=on")
    p.add_argument("--design", type=int, default=1, choices=range(1, 7))
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--runs", default=os.path.join(ROOT, "build", "time_vs_error", "deep_bed"))
    p.add_argument("--solver", default=os.path.join(ROOT, "build", "solver", "polydem-solve"))
    args = p.parse_args()
    families = args.families.split(",")
    seeds = [int(s) for s in args.seeds.split(",")]
    variants = [factor_variant(float(f)) for f in args.factors.split(",")] + ([SLEEP] if args.sleep else [])
    os.makedirs(args.runs, exist_ok=True)
    steps = {family: auto_step(args.solver, family, args.runs, args.design) for family in families}
    jobs = [(fam, seed, v) for fam in families for v in variants for seed in seeds]
    # The longest runs first, so that two workers finish together.
    jobs.sort(key=lambda j: (-BODY_COST.get(j[0], 1.0) / j[2][1]))
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run, args.solver, fam, seed, v, steps[fam], args.runs, args.design): (fam, seed, v[0])
                   for fam, seed, v in jobs}
        for future in concurrent.futures.as_completed(futures):
            key = futures[future]
            results[key] = metrics(future.result())
            r = results[key]
            print("%-6s seed %d  %-5s  rate %.4f kg/s  residual %.4f  ended %.2f s (%s)  asleep %.1f %%  cpu %.0f s"
                  "  hash %s" % (key[0], key[1], key[2], r["rate"], r["residual"], r["end"], r["stop"],
                                100 * r["asleep"], r["cpu"], r["hash"]), flush=True)
    for fam in families:
        print("\n%s, design %d (dt auto = %.4g s), %d seeds" % (fam, args.design, steps[fam], len(seeds)))
        print("| variant | rate, mean (kg/s) | seed range | residual, mean | seed range | body-steps asleep "
              "| CPU per run |")
        print("|---|---|---|---|---|---|---|")
        base = None
        for label, _, _ in variants:
            rows = [results[(fam, s, label)] for s in seeds]
            rate = statistics.fmean(r["rate"] for r in rows)
            res = statistics.fmean(r["residual"] for r in rows)
            line = "| %s | %.4f | %.4f-%.4f | %.2f %% | %.2f-%.2f %% | %.1f %% | %.0f s |" % (
                label, rate, min(r["rate"] for r in rows), max(r["rate"] for r in rows), 100 * res,
                100 * min(r["residual"] for r in rows), 100 * max(r["residual"] for r in rows),
                100 * statistics.fmean(r["asleep"] for r in rows), statistics.fmean(r["cpu"] for r in rows))
            if base is None:
                base = (rate, res)
            else:
                # A hopper that empties leaves no residual to compare.
                residual = "%+.2f %%" % (100 * (res / base[1] - 1)) if base[1] > 0 else "n/a (none left)"
                line += "  rate %+.2f %%, residual %s of the first row's mean" % (100 * (rate / base[0] - 1), residual)
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
