#!/usr/bin/python3
"""Mass in the hopper over time and the discharge rate of a LIGGGHTS run, as polydem-post computes them.

usage: mass_curve.py DECK_DIR [--log FILE] [--csv OUT.csv] --window-start S --window-length S

Reads DECK_DIR/deck.json and the thermo rows of DECK_DIR/log.liggghts (column inhop, the variable v_inhop: spheres whose
centre is at or above the probe plane, written by make_deck.py). The mass in the hopper at a row is
v_inhop times the sphere mass (one radius only: the deck's data file gives every sphere the same
density and diameter). The rate is minus the least-squares slope of that mass over the rows inside
[window-start, window-start + window-length] (ends included to 1e-9 s, as in polydem-post), centred
sums. Prints one line:

  liggghts_discharge rate_kg_s=R window=A-B rows=N initial_mass_kg=M mass_at_window_start_kg=...

Exit code 2 for a missing file, no v_inhop column, several radii, or a window the rows do not cover
(fewer than 3 rows in it, or a window end past the last row).
"""
import argparse
import json
import os
import sys

TIME_TOLERANCE = 1e-9  # s, as polydem-post's kTimeTolerance


def fail(msg):
    sys.stderr.write("mass_curve: %s\n" % msg)
    sys.exit(2)


def thermo_rows(log_path):
    """{step: inhop} from every thermo block whose header has v_inhop (later rows win on repeats)."""
    rows = {}
    header = None
    with open(log_path, errors="replace") as f:
        for line in f:
            tok = line.split()
            if tok and tok[0] == "Step":
                header = tok if "inhop" in tok else None
                continue
            if header and len(tok) == len(header):
                try:
                    vals = [float(t) for t in tok]
                except ValueError:
                    header = None
                    continue
                d = dict(zip(header, vals))
                rows[int(d["Step"])] = int(d["inhop"])
            elif header and tok:
                header = None
    return sorted(rows.items())


def fit_rate(times, masses):
    n = len(times)
    tm = sum(times) / n
    mm = sum(masses) / n
    sxy = sum((t - tm) * (m - mm) for t, m in zip(times, masses))
    sxx = sum((t - tm) ** 2 for t in times)
    return -sxy / sxx


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("deck")
    p.add_argument("--log", help="LIGGGHTS log (default DECK_DIR/log.liggghts)")
    p.add_argument("--csv", help="write time_s,mass_in_hopper_kg,bodies_in_hopper per thermo row")
    p.add_argument("--window-start", type=float, required=True, help="s")
    p.add_argument("--window-length", type=float, required=True, help="s")
    a = p.parse_args(argv)
    jpath = os.path.join(a.deck, "deck.json")
    log = a.log or os.path.join(a.deck, "log.liggghts")
    for f in (jpath, log):
        if not os.path.isfile(f):
            fail("%s: no such file" % f)
    info = json.load(open(jpath))
    if len(info["masses"]) != 1:
        fail("%s: %d sphere radii; the mass curve needs one" % (jpath, len(info["masses"])))
    mass = info["masses"][0]
    dt = info["dt"]
    rows = thermo_rows(log)
    if not rows:
        fail("%s: no thermo rows with a v_inhop column (deck made by an older make_deck.py?)" % log)
    series = [(step * dt, n * mass, n) for step, n in rows]
    if a.csv:
        with open(a.csv, "w") as f:
            f.write("time_s,mass_in_hopper_kg,bodies_in_hopper\n")
            for t, m, n in series:
                f.write("%.17g,%.17g,%d\n" % (t, m, n))
    t0, t1 = a.window_start, a.window_start + a.window_length
    if t1 > series[-1][0] + TIME_TOLERANCE or t0 < series[0][0] - TIME_TOLERANCE:
        fail("%s: window %g-%g s is not covered by the rows (%g-%g s)" % (log, t0, t1, series[0][0], series[-1][0]))
    inside = [(t, m) for t, m, _ in series if t0 - TIME_TOLERANCE <= t <= t1 + TIME_TOLERANCE]
    if len(inside) < 3:
        fail("%s: only %d rows in the window %g-%g s" % (log, len(inside), t0, t1))
    rate = fit_rate([t for t, _ in inside], [m for _, m in inside])
    print("liggghts_discharge rate_kg_s=%.6g window=%g-%g rows=%d initial_mass_kg=%.6g "
          "mass_at_window_start_kg=%.6g mass_at_window_end_kg=%.6g final_time_s=%g final_mass_kg=%.6g"
          % (rate, t0, t1, len(inside), series[0][1], inside[0][1], inside[-1][1], series[-1][0], series[-1][1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
