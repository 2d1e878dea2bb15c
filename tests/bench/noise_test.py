#!/usr/bin/env python3
"""bench/noise.py: a speed-up is only called one when the two binaries' runs do not overlap.

Overlapping runs are within noise even when the medians differ; separated runs give the direction (and
its opposite for a figure where higher is better); fewer than five runs each give no verdict; the spread
is (max - min) / median. usage: noise_test.py SOURCE_DIR
"""
import os
import sys

sys.path.insert(0, os.path.join(sys.argv[1], "bench"))
from noise import spread, verdict  # noqa: E402

failures = []


def expect(what, got, want):
    if got != want:
        failures.append(f"{what}: got {got!r}, expected {want!r}")


base = [10.0, 10.4, 9.8, 10.1, 10.2]
expect("faster, apart", verdict(base, [9.0, 9.1, 8.9, 9.2, 9.05]), "new faster")
expect("slower, apart", verdict(base, [11.0, 11.1, 10.9, 11.2, 10.5]), "new slower")
# Medians 10.1 against 9.7, but one run of each binary lies inside the other's range.
expect("overlap", verdict(base, [9.7, 9.6, 9.9, 9.5, 9.8]), "within noise")
expect("higher is better", verdict(base, [9.0, 9.1, 8.9, 9.2, 9.05], lower_is_better=False), "new slower")
expect("too few", verdict(base[:4], [1.0] * 4), "no verdict: fewer than 5 runs each")
expect("NaN runs do not count", verdict(base, [9.0] * 4 + [float("nan")]), "no verdict: fewer than 5 runs each")
s = spread([9.0, 10.0, 11.0])
if abs(s - 0.2) > 1e-12:
    failures.append(f"spread of 9, 10, 11: got {s}, expected 0.2")
for f in failures:
    print("FAIL " + f)
sys.exit(1 if failures else 0)
