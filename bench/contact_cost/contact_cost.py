#!/usr/bin/env python3
"""The polyhedron rows of the per-contact cost table: a candidate bench-sphere-hopper binary against a
baseline binary, runs interleaved (base, new, new, base, ...), median of --reps runs per case.

Figures per case (bench-sphere-hopper's own counters and stage profile, see bench/README.md):
  pair ns    the `polyhedron` stage time over the touching polyhedron pairs (searches of the non-touching
             neighbour pairs included), per touching contact per step
  wall ns    the `polyhedron_wall` stage time over the touching wall contacts (facet groups)
  idle wall  the `polyhedron_wall` stage time per step (us) of a fall with no wall contact at all
  bsteps/cpu body-steps per CPU second of the whole loop (process user + system time)
Stage times are wall-clock; on a shared machine each 1-thread figure is also given as CPU time, the stage
time scaled by the process's CPU time over its wall time (a 1-thread run is descheduled evenly over its
stages, so this is the stage's CPU time to within the noise). The 2-thread speed-up is loop wall time at
1 thread over loop wall time at 2 threads of the same binary: meaningful only when the load average is
below 2, which the report prints.

usage: bench/contact_cost/contact_cost.py [--base BIN] [--new BIN] [--reps N] [--cases a,b,...]
       bench/contact_cost/contact_cost.py --summarise LOG   (the medians of a saved, possibly cut, run)
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.dirname(HERE))
from noise import spread, verdict  # noqa: E402

# name: (shape, fill kg, end time s, threads). The scenes are small so that five interleaved pairs of
# runs fit in a session on a shared machine: 1 kg of cubes (350) falls until t ~ 0.15 s and lands by
# 0.2 s (0.11 touching pairs and 0.13 wall contacts per body-step); PS1 and PS2 with 0.3 kg; the idle
# case is 4 kg (1400 cubes) in free fall, listed near the walls, touching (almost) nothing.
CASES = {
    "ps3": ("ps3", 1.0, 0.2, 1),
    "ps3-2t": ("ps3", 1.0, 0.2, 2),
    "ps2": ("ps2", 0.3, 0.2, 1),
    "ps1": ("ps1", 0.3, 0.2, 1),
    "idle": ("ps3", 4.0, 0.02, 1),
}


def load1():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def run(binary, case):
    shape, fill, end, threads = CASES[case]
    cmd = [binary, "--threads", str(threads), "--end-time", str(end), "--set", f"particles.shape={shape}",
           "--set", "time.dt=auto", "--set", f"fill.mass={fill}"]
    load = load1()
    before = os.times()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    after = os.times()
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    head = dict(re.findall(r"(\w+)=(\S+)", out.splitlines()[0]))
    poly = {}
    for line in out.splitlines():
        if line.startswith("polyhedra "):
            poly = dict(re.findall(r"(\w+)=(\S+)", line))
    stages = dict(re.findall(r"^ +(\w+) +([0-9.]+) s", out, re.M))
    loop = float(head["loop_seconds"])
    steps = int(head["steps"])
    body_steps = float(head["particle_steps_per_s"]) * loop
    scale = cpu / loop if threads == 1 else float("nan")
    pair = float(poly.get("ns_per_pair_contact", "nan"))
    wall = float(poly.get("ns_per_wall_contact", "nan"))
    return {
        "load": load,
        "loop_s": loop,
        "cpu_s": cpu,
        "pair_ns": pair,
        "pair_cpu_ns": pair * scale,
        "wall_ns": wall,
        "wall_cpu_ns": wall * scale,
        "idle_wall_us": 1e6 * float(stages.get("polyhedron_wall", "nan")) / steps,
        "idle_wall_cpu_us": 1e6 * float(stages.get("polyhedron_wall", "nan")) / steps * scale,
        "bsteps_per_cpu_s": body_steps / cpu,
        "hash": head["hash"],
    }


def median(rows, key):
    values = [r[key] for r in rows]
    return statistics.median(values) if values else float("nan")


LINE = re.compile(r"\s+rep (\d+) (\S+)\s+(base|new)\s+load\s+(\S+) loop\s+(\S+) s cpu\s+(\S+) s pair\s+(\S+) ns "
                  r"wall\s+(\S+) ns hash (\S+)")


def summarise(path):
    """Medians of the per-run lines of an earlier (possibly interrupted) run of this script."""
    rows = {}
    for line in open(path):
        m = LINE.match(line)
        if m:
            _, case, b, load, loop, cpu, pair, wall, h = m.groups()
            rows.setdefault(case, {}).setdefault(b, []).append(
                {"load": float(load), "loop_s": float(loop), "cpu_s": float(cpu), "pair_cpu_ns": float(pair),
                 "wall_cpu_ns": float(wall), "hash": h})
    print("| case | runs base/new | load | CPU s base | CPU s new | base/new | pair ns CPU base | new | base/new "
          "| wall ns CPU base | new | base/new | hashes |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for case, by in rows.items():
        b, n = by.get("base", []), by.get("new", [])
        if not b or not n:
            continue
        loads = [r["load"] for r in b + n]
        cells = [case, f"{len(b)}/{len(n)}", f"{min(loads):.1f}-{max(loads):.1f}"]
        for key in ("cpu_s", "pair_cpu_ns", "wall_cpu_ns"):
            mb, mn = median(b, key), median(n, key)
            cells += [f"{mb:.4g}", f"{mn:.4g}", f"{mb / mn:.2f}" if mn == mn and mn else "-"]
        cells.append("equal" if len({r["hash"] for r in b + n}) == 1 else "DIFFERENT")
        print("| " + " | ".join(cells) + " |")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--base", default="/work/base/build/bench/bench-sphere-hopper", help="baseline binary")
    p.add_argument("--new", default=os.path.join(ROOT, "build/bench/bench-sphere-hopper"), help="candidate")
    p.add_argument("--reps", type=int, default=5)
    p.add_argument("--cases", default=",".join(CASES), help="of " + ",".join(CASES))
    p.add_argument("--summarise", metavar="LOG", help="only print the medians of the run lines in LOG")
    a = p.parse_args()
    if a.summarise:
        summarise(a.summarise)
        return
    cases = a.cases.split(",")
    for c in cases:
        if c not in CASES:
            sys.exit(f"contact_cost.py: unknown case '{c}' (expected one of {', '.join(CASES)})")
    for b in (a.base, a.new):
        if not os.access(b, os.X_OK):
            sys.exit(f"contact_cost.py: {b} is not an executable (build bench-sphere-hopper, or pass --base/--new)")
    print(f"# base {a.base}\n# new  {a.new}\n# {os.cpu_count()} cores, {a.reps} interleaved runs per binary "
          f"and case, load at start {open('/proc/loadavg').read().split()[:3]}, {time.strftime('%H:%M:%S')}")
    results = {(c, b): [] for c in cases for b in ("base", "new")}
    for rep in range(a.reps):
        order = ("base", "new") if rep % 2 == 0 else ("new", "base")
        for c in cases:
            for b in order:
                r = run(a.base if b == "base" else a.new, c)
                results[(c, b)].append(r)
                print(f"  rep {rep} {c:7s} {b:4s} load {r['load']:5.2f} loop {r['loop_s']:7.2f} s cpu "
                      f"{r['cpu_s']:7.2f} s pair {r['pair_cpu_ns']:8.0f} ns wall {r['wall_cpu_ns']:8.0f} ns "
                      f"hash {r['hash']}", flush=True)
    print(f"# load at end {open('/proc/loadavg').read().split()[:3]}, {time.strftime('%H:%M:%S')}")
    keys = [("pair_cpu_ns", "pair ns/contact-step, CPU"), ("pair_ns", "pair ns/contact-step, wall"),
            ("wall_cpu_ns", "wall ns/contact-step, CPU"), ("wall_ns", "wall ns/contact-step, wall"),
            ("idle_wall_cpu_us", "polyhedron_wall us/step, CPU"), ("bsteps_per_cpu_s", "body-steps per CPU s"),
            ("loop_s", "loop wall s")]
    print("| case | figure | base (median) | new (median) | speed-up (> 1: new faster) | spread base / new "
          "| verdict (bench/noise.py) |")
    print("|---|---|---|---|---|---|---|")
    for c in cases:
        for key, label in keys:
            if c == "idle" and key not in ("idle_wall_cpu_us", "loop_s"):
                continue
            if c != "idle" and key == "idle_wall_cpu_us":
                continue
            if CASES[c][3] != 1 and key.endswith("cpu_ns"):
                continue
            rb, rn = [r[key] for r in results[(c, "base")]], [r[key] for r in results[(c, "new")]]
            b, n = median(results[(c, "base")], key), median(results[(c, "new")], key)
            ratio = n / b if key == "bsteps_per_cpu_s" else b / n
            noise = f"{100 * spread(rb):.1f} % / {100 * spread(rn):.1f} %"
            said = verdict(rb, rn, lower_is_better=key != "bsteps_per_cpu_s")
            print(f"| {c} | {label} | {b:.4g} | {n:.4g} | {ratio:.3f} | {noise} | {said} |")
        hashes = {r["hash"] for b in ("base", "new") for r in results[(c, b)]}
        print(f"| {c} | state hash | {'equal: ' if len(hashes) == 1 else 'DIFFERENT: '}{' '.join(sorted(hashes))} "
              "| | | | |")
    for b in ("base", "new"):
        if ("ps3", b) in results and ("ps3-2t", b) in results:
            one, two = median(results[("ps3", b)], "loop_s"), median(results[("ps3-2t", b)], "loop_s")
            print(f"# 2-thread speed-up, cubes, {b}: {one / two:.2f} (median loop wall time 1 thread / 2 threads)")


if __name__ == "__main__":
    main()
