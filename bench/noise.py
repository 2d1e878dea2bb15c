"""Whether two binaries' timings differ by more than their run-to-run noise.

A median ratio of 1.03 says nothing if either binary's own runs spread by 5 %: on a shared machine the
spread is the noise floor, and interleaving only makes it the same for both. A ratio is called a
difference only when the two sets of runs do not overlap at all (every run of one binary faster than
every run of the other); with five runs each that happens by chance with probability 2 / C(10, 5) =
1/126 when the binaries are equally fast. With fewer runs chance does it too often (1/3 with two each,
1/10 with three), so no verdict is given.
"""
import statistics


def spread(values):
    """(max - min) / median of the runs, the noise of one binary's figure."""
    values = [v for v in values if v == v]
    if len(values) < 2 or statistics.median(values) == 0:
        return float("nan")
    return (max(values) - min(values)) / statistics.median(values)


MIN_RUNS = 5


def verdict(base, new, lower_is_better=True):
    """'new faster', 'new slower' or 'within noise' for two lists of one figure's runs."""
    base = [v for v in base if v == v]
    new = [v for v in new if v == v]
    if min(len(base), len(new)) < MIN_RUNS:
        return "no verdict: fewer than %d runs each" % MIN_RUNS
    if max(new) < min(base):
        return "new faster" if lower_is_better else "new slower"
    if min(new) > max(base):
        return "new slower" if lower_is_better else "new faster"
    return "within noise"
