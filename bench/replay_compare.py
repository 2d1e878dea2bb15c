#!/usr/bin/env python3
"""Two bench-checkpoint-replay binaries on the same checkpoint, interleaved (base, new, new, base, ...),
median of --reps runs each: CPU seconds of the replay, the stage time per touching contact of each pair
kind present, and whether the final state hashes agree (they must, for a change meant to leave the
arithmetic alone). The figures are ratios from one session, so a machine's speed and its load (printed)
cancel as far as interleaving can make them.

usage: bench/replay_compare.py --base BIN --new BIN CHECKPOINT [--steps N] [--reps N] [--threads T]
"""
import argparse
import os
import re
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from noise import spread, verdict  # noqa: E402


def load1():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


def replay(binary, checkpoint, steps, threads):
    out = subprocess.run([binary, checkpoint, "--steps", str(steps), "--threads", str(threads)],
                         check=True, capture_output=True, text=True).stdout
    fields = dict(re.findall(r"(\w+)=(\S+)", out))
    kinds = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 6 and re.fullmatch(r"[a-z_]+", parts[0]) and parts[0] != "kind":
            try:
                stage, touching = float(parts[1]), int(parts[3])
            except ValueError:
                continue
            kinds[parts[0]] = (stage, touching)
    return float(fields["cpu_s"]), float(fields["wall_s"]), kinds, fields["state_hash"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoint")
    ap.add_argument("--base", required=True)
    ap.add_argument("--new", required=True)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    runs = {"base": [], "new": []}
    loads = []
    order = []
    for r in range(args.reps):
        order += ["base", "new"] if r % 2 == 0 else ["new", "base"]
    for which in order:
        loads.append(load1())
        binary = args.base if which == "base" else args.new
        runs[which].append(replay(binary, args.checkpoint, args.steps, args.threads))
        cpu, wall, _, h = runs[which][-1]
        print(f"  {which:4s} cpu {cpu:8.3f} s  wall {wall:8.3f} s  hash {h}  load {loads[-1]:.2f}", flush=True)
    hashes = {w: {r[3] for r in runs[w]} for w in runs}
    print(f"checkpoint {args.checkpoint}, {args.steps} steps, {args.threads} thread(s), "
          f"{args.reps} interleaved runs each, load average {min(loads):.2f}-{max(loads):.2f}")
    print(f"{'figure':28s} {'base':>10s} {'new':>10s} {'base/new':>9s} {'spread base/new':>16s}  verdict")

    def row(label, values, fmt):
        b, n = statistics.median(values["base"]), statistics.median(values["new"])
        noise = f"{100 * spread(values['base']):.1f}/{100 * spread(values['new']):.1f} %"
        ratio = b / n if n > 0 else float("nan")
        print(f"{label:28s} {b:10{fmt}} {n:10{fmt}} {ratio:9.3f} {noise:>16s}  "
              f"{verdict(values['base'], values['new'])}")

    row("replay CPU s", {w: [r[0] for r in runs[w]] for w in runs}, ".3f")
    for kind in sorted(runs["base"][0][2]):
        per = {}
        for w in runs:
            # Stage time is wall-clock; scaled by the run's CPU over wall time it is the stage's CPU time on
            # a shared machine (1 thread), then per touching contact.
            vals = []
            for cpu, wall, kinds, _ in runs[w]:
                stage, touching = kinds.get(kind, (0.0, 0))
                if touching > 0:
                    vals.append(1e9 * stage * (cpu / wall if args.threads == 1 else 1.0) / touching)
            per[w] = vals if vals else [float("nan")]
        row(kind + " ns/touching", per, ".1f")
    same = len(hashes["base"]) == 1 and hashes["base"] == hashes["new"]
    print("state hashes: " + ("equal " + next(iter(hashes["base"])) if same else f"DIFFER {hashes}"))
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
