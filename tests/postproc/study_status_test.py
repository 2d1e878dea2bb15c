#!/usr/bin/env python3
"""study/status.py on a results tree with a run in every state the solver can leave: finished, running
(this test's own process, so it is alive), running but with its process gone (a stale record, with a
checkpoint), interrupted with a checkpoint, failed, and not started. usage: study_status_test.py SOURCE_DIR
"""
import json
import os
import socket
import subprocess
import sys
import tempfile

source = sys.argv[1]
with open("/proc/sys/kernel/random/boot_id") as f:
    boot = f.read().strip()
with open("/proc/self/stat") as f:
    stat = f.read()
own_ticks = stat[stat.rfind(")") + 2:].split()[19]


def record(status, t, cpu, **extra):
    j = {"status": status, "simulated_time_s": t, "end_time_s": 20.0, "mass_in_hopper_kg": 0.0,
         "updated_at_utc": "2026-12-24T10:00:00Z",
         "frame_timeline": {"columns": ["time_s", "wall_s", "cpu_s"], "rows": [[t, cpu, cpu]]}}
    j.update(extra)
    return j


def process(pid, ticks):
    return {"pid": pid, "host": socket.gethostname(), "boot_id": boot, "start_ticks": ticks}


runs = {
    "d1-sphere": record("finished", 6.2, 100.0, mass_in_hopper_kg=1.5,
                        stop={"reason": "flow_stopped", "time_s": 6.2}),
    # Its last frames cost 10 s of processor time per simulated second, after a dearer start: 17 s to
    # go at that rate.
    "d2-sphere": record("running", 3.0, 50.0, process=process(os.getpid(), own_ticks),
                        end_time_s=4.7, stop={"enabled": True},
                        frame_timeline={"columns": ["time_s", "wall_s", "cpu_s"],
                                        "rows": [[0.0, 0.0, 0.0], [1.0, 30.0, 30.0]] +
                                                [[1.0 + 0.1 * k, 0.0, 30.0 + k] for k in range(1, 21)]}),
    "d3-sphere": record("running", 2.0, 40.0, process=process(os.getpid(), str(int(own_ticks) + 1))),
    "d4-sphere": record("interrupted", 4.0, 60.0, interrupted={"signal": "SIGTERM"}),
    "d5-sphere": record("failed", 0.5, 5.0, error="scene.cfg:3: bad value"),
}
failures = []
with tempfile.TemporaryDirectory() as root:
    for run, j in runs.items():
        os.makedirs(os.path.join(root, run))
        with open(os.path.join(root, run, "run.json"), "w") as f:
            json.dump(j, f)
        with open(os.path.join(root, run, "mass.csv"), "w") as f:
            f.write("time_s,mass_in_hopper_kg,discharged_mass_kg,bodies_in_hopper,bodies_discharged\n")
            f.write("%g,%.17g,0,100,0\n" % (j["simulated_time_s"] - 0.001, 7.5))
            f.write("%g,%.17g,0,99,1\n" % (j["simulated_time_s"], 7.25))
    for run in ("d3-sphere", "d4-sphere"):
        open(os.path.join(root, run, "checkpoint.bin"), "w").close()
    config = os.path.join(root, "matrix.yaml")
    with open(config, "w") as f:
        f.write("shapes: [sphere]\napproach1: {designs: [], shapes: []}\n")
    out = subprocess.run([sys.executable, os.path.join(source, "study", "status.py"), "--configfile", config,
                          "--results", root], capture_output=True, text=True)
    if out.returncode != 0:
        failures.append("exit %d: %s" % (out.returncode, out.stderr))
    lines = {line.split()[0]: line for line in out.stdout.splitlines() if line.startswith("d")}
    expected = {
        "d1-sphere": ["finished", "flow_stopped at 6.200 s", "1.500 kg left", "1m40s of processor time"],
        "d2-sphere": ["running", "t = 3.000 of 4.7 s", "7.250 kg in the hopper", "50s of processor time so far",
                      "about 17s more to 4.7 s at the rate of its last 2 s (10s per simulated second; less if "
                      "the flow stop ends it)"],
        "d3-sphere": ["stale", "its process is gone", "from its checkpoint"],
        "d4-sphere": ["interrupted", "by SIGTERM at t = 4.000", "7.250 kg", "resumes from its checkpoint"],
        "d5-sphere": ["failed", "scene.cfg:3: bad value"],
        "d6-sphere": ["missing", "not started"],
    }
    for run, words in expected.items():
        line = lines.get(run, "")
        for word in words:
            if word not in line:
                failures.append("%s: '%s' not in: %s" % (run, word, line))
    if "gone" in lines.get("d2-sphere", ""):
        failures.append("a live run called stale: " + lines["d2-sphere"])
    summary = "1 finished, 1 running, 1 stale, 1 interrupted, 1 failed, 1 not started"
    if summary not in out.stdout:
        failures.append("no summary '%s' in:\n%s" % (summary, out.stdout))
    # The processor time of the runs that resume from a checkpoint (d3 and d4, 40 s and 60 s) is taken
    # off the estimate; d2's is not: it has no checkpoint, so a restart begins at t = 0.
    taken = "taken off: the 1m40s of processor time already spent on d3-sphere, d4-sphere, which resume from"
    if taken not in out.stdout:
        failures.append("no '%s' in:\n%s" % (taken, out.stdout))
if failures:
    print("\n".join(failures))
    sys.exit(1)
print("study status: six runs in six states told apart")
