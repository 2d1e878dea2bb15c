#!/usr/bin/python3
"""Summarise a LIGGGHTS run made by run_liggghts.sh: wall time, particle-steps, peak RSS per rank.

usage: parse_log.py DECK_DIR NRANKS LOGFILE

Reads LOGFILE (LIGGGHTS log or screen output), DECK_DIR/deck.json and DECK_DIR/rss.<rank> (GNU
time's "%M %U %S %e": peak resident set size in KiB, user, system and elapsed seconds), and prints one line:

  liggghts ranks=N steps=S particles_initial=P loop_seconds=X particle_steps_per_s=Y peak_rss_mb_per_rank=Z ...

loop_seconds   sum of the "Loop time of X on N procs for S steps with M atoms" lines (one per run
               segment); LIGGGHTS' per-run setup (neighbour build, mesh setup) is not in it.
particle_steps sum over the thermo rows (step, atoms) of interval * mean of the atom counts at the
               interval's two ends (trapezoid rule), so the particles actually present are counted;
               lost (sunk) particles leave at a re-neighbouring, so this is exact to within one thermo
               interval's change. If no thermo rows are found it falls back to the atom count each
               "Loop time" line reports times that segment's steps.
peak_rss_mb    the largest peak RSS over the ranks, MiB (1 MiB = 1024 KiB); the per-rank values follow.
cpu_s_ranks    user+system CPU seconds of each rank's whole process (setup included; MPI ranks
               busy-wait, so this is not compute time for NRANKS>1).
load1_*        1-minute load average just before and after the run (from DECK_DIR/loadavg.*): on this
               2-core machine anything well above NRANKS before the run means the timing is shared
               with other work and should be repeated.
"""
import json
import os
import re
import sys

LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")


def parse(log_path):
    loops = []
    rows = {}
    header = None
    with open(log_path, errors="replace") as f:
        for line in f:
            m = LOOP.match(line)
            if m:
                loops.append((float(m.group(1)), int(m.group(2)), int(m.group(3)), int(m.group(4))))
                header = None
                continue
            tok = line.split()
            if tok and tok[0] == "Step":
                header = tok
                continue
            if header and len(tok) == len(header):
                try:
                    vals = [float(t) for t in tok]
                except ValueError:
                    header = None
                    continue
                d = dict(zip(header, vals))
                if "Atoms" in d:
                    rows[int(d["Step"])] = int(d["Atoms"])
            elif header and tok:
                header = None
    return loops, sorted(rows.items())


def main(argv):
    if len(argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    deck, nranks, log_path = argv[1], int(argv[2]), argv[3]
    info = json.load(open(os.path.join(deck, "deck.json")))
    loops, rows = parse(log_path)
    if not loops:
        sys.stderr.write("parse_log: no 'Loop time' line in %s: the run failed?\n" % log_path)
        return 1
    loop_s = sum(l[0] for l in loops)
    steps = sum(l[2] for l in loops)
    if len(rows) >= 2 and rows[-1][0] - rows[0][0] == steps:
        ps = 0.0
        for (s0, a0), (s1, a1) in zip(rows, rows[1:]):
            ps += (s1 - s0) * 0.5 * (a0 + a1)
        how = "thermo_trapezoid"
    else:
        ps = float(sum(l[2] * l[3] for l in loops))
        how = "loop_line_atoms"
    rss, cpu = [], []
    for r in range(nranks):
        p = os.path.join(deck, "rss.%d" % r)
        try:
            txt = open(p).read().split("\n")
            # GNU time puts "Command exited with non-zero status" first on failure: take the last line
            f = [l for l in txt if l.strip()][-1].split()
            rss.append(int(f[0]) / 1024.0)
            cpu.append(float(f[1]) + float(f[2]))
        except (OSError, ValueError, IndexError):
            rss.append(float("nan"))
            cpu.append(float("nan"))
    final_atoms = rows[-1][1] if rows else loops[-1][3]
    load = []
    for k in ("before", "after"):
        try:
            load.append(open(os.path.join(deck, "loadavg." + k)).read().strip() or "nan")
        except OSError:
            load.append("nan")
    print("liggghts ranks=%d steps=%d particles_initial=%d loop_seconds=%.3f particle_steps_per_s=%.4g "
          "peak_rss_mb_per_rank=%.1f particles_final=%d particle_steps=%.6g counted_by=%s "
          "processors=%s segments=%s rss_mb_ranks=%s cpu_s_ranks=%s load1_before=%s load1_after=%s"
          % (nranks, steps, info["particles_initial"], loop_s, ps / loop_s if loop_s > 0 else float("nan"),
             max(rss), final_atoms, ps, how,
             "x".join(str(v) for v in info["processors"]) if isinstance(info["processors"], list) else "default",
             ",".join("%.3f" % l[0] for l in loops), ",".join("%.1f" % v for v in rss), ",".join("%.1f" % v for v in cpu), load[0], load[1]))
    if steps != info["steps"]:
        sys.stderr.write("parse_log: warning: ran %d steps, deck asked for %d\n" % (steps, info["steps"]))
    if loops[0][1] != nranks:
        sys.stderr.write("parse_log: warning: LIGGGHTS ran on %d procs, expected %d\n" % (loops[0][1], nranks))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
