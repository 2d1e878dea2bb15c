#!/usr/bin/python3
"""Pay only for what a scene uses (issue 10): five figures, each from polydem-solve runs.

usage: bench/pay_for_use/pay_for_use.py [--foundation BIN] [--runs DIR] [--repeats N] [--only A,B,...]
       (from anywhere, after scripts/build.sh; see README.md here)

  A  spheres now against the foundation (commit 11963e8): the design-1 fill of 15 kg of spheres
     (1930 bodies) on the foundation's cubic lattice, dt = 1e-5 s, frames every 0.05 s, to
     --sphere-end seconds, run by each binary in turn (interleaved), --repeats times each. Figure:
     median processor time of the whole process (getrusage of the child), ratio now / foundation.
  B  polyhedra pose vertices only for bodies in candidate pairs: 1400 bodies of ps1 and of ps3 at rest
     in zero gravity, once on a lattice so tight (spacing 1.05 bounding diameters) that every
     neighbour is a candidate pair and once so loose (2.0) that none is, no wall in reach either way.
     Figure: the pose stage ("elements") per body-step with and without candidates; the goal is that
     without candidates it costs (almost) nothing. (run.json's polyhedron_pairs.candidates counts the
     pairs whose bounding spheres overlap, none in either lattice; the tight lattice's pairs are in
     the Verlet list, within the 2.5 mm skin.)
  C  polyhedron_wall for ~1400 polyhedra with no wall triangle in reach: the loose runs of B. Figure:
     the stage's time per step (the issue measured ~80 us per step).
  D  discharged bodies cost nothing: 2 kg of spheres (257) drain out of the 60-degree design 5 and the
     run goes on empty, against one sphere that falls through the same hopper. Figure: processor time
     per step once the hopper is empty (frame timeline), 257 discharged against 1.
  E  frame output at the default interval (0.05 s): the "output" stage's share of the run (profile in
     run.json, less the frame at t = 0) for A's runs of the current binary and for 1 kg of ps3
     settling in design 1; goal < 2 %.

Every run is `nice -n 10`, one thread, one at a time. The load average is printed with the figures:
on a shared machine processor time moves by ~10 %, wall time by far more, so A and D are processor
time (getrusage, frame timeline). B, C and E come from the solver's stage profile, whose timers are
wall-clock: under load a preempted thread books the wait to whatever stage it was in, so those are
medians of --repeats interleaved runs, and shares rather than absolute times are the robust figure.
Nothing is a pass or fail test; the goals are printed next to the figures.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SOLVER = os.path.join(ROOT, "build", "solver", "polydem-solve")
DESIGN1 = os.path.join(ROOT, "hoppers", "design1.cfg")
DESIGN5 = os.path.join(ROOT, "hoppers", "design5.cfg")


def solve(binary, scene, out, sets, extra=()):
    """Runs one simulation; returns (processor seconds of the child, run.json)."""
    cmd = ["nice", "-n", "10", binary, scene, "--out", out, "--overwrite", "--threads", "1", "--quiet"]
    cmd += [a for s in sets for a in ("--set", s)] + list(extra)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit("%s failed (exit %d):\n%s" % (" ".join(cmd), done.returncode, done.stdout[-1500:]))
    with open(os.path.join(out, "run.json")) as f:
        rj = json.load(f)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, rj


def cpu_of(rj):
    tl = rj["frame_timeline"]
    return tl["rows"][-1][tl["columns"].index("cpu_s")]


def load():
    return "load average %.1f" % os.getloadavg()[0]


def profile(rj, stage):
    return rj["profile_s"][stage]


def staged_seconds(rj, without=()):
    """The sum of the stage times in run.json's profile; its counters (neighbour rebuilds, body-steps,
    asleep and posed body-steps) are integers and are not times."""
    return sum(v for k, v in rj["profile_s"].items() if isinstance(v, float) and k not in without)


def output_share(rj):
    """The output stage (frames and mass.csv rows) over the sum of every stage of the run, without the
    frame at t = 0: a short run has one frame more per interval than a long one (each frame counted
    at the same cost)."""
    total = staged_seconds(rj)
    first = profile(rj, "output") / rj["frames"]
    return (profile(rj, "output") - first) / (total - first)


def body_steps(rj):
    tl = rj["frame_timeline"]
    return tl["rows"][-1][tl["columns"].index("body_steps")]


def part_a(args):
    print("A. spheres-only run, now against the foundation 11963e8")
    if not args.foundation or not os.access(args.foundation, os.X_OK):
        print("   not measured: no foundation binary (--foundation; build it from `git archive 11963e8`)\n")
        return None
    found_scene = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(args.foundation))),
                               "hoppers", "design1.cfg")
    end = "time.end_time=%g" % args.sphere_end
    now_sets = ["time.dt=1e-5", "fill.lattice=cubic", "stop.enabled=false", end]
    cpu = {"now": [], "foundation": []}
    shares = []
    for k in range(args.repeats):
        for name in ("foundation", "now") if k % 2 == 0 else ("now", "foundation"):
            out = os.path.join(args.runs, "a_%s_%d" % (name, k))
            if name == "now":
                c, rj = solve(SOLVER, DESIGN1, out, now_sets)
                shares.append(output_share(rj))
            else:
                c, rj = solve(args.foundation, found_scene, out, [end])
            cpu[name].append(c)
            print("   %-10s run %d: %6.2f s processor, %d bodies, %s" % (name, k + 1, c, rj["bodies_initial"],
                                                                        load()), flush=True)
    now, found = statistics.median(cpu["now"]), statistics.median(cpu["foundation"])
    print("   median processor time: now %.2f s, foundation %.2f s; now / foundation = %.3f "
          "(goal <= 1; spread of the runs: now %.2f-%.2f s, foundation %.2f-%.2f s)\n" % (
              now, found, now / found, min(cpu["now"]), max(cpu["now"]), min(cpu["foundation"]),
              max(cpu["foundation"])))
    return shares


def sparse_sets(shape, spacing):
    # 1400 bodies at rest, no gravity; the box is widened and raised so the loose lattice holds them,
    # and the clearance keeps every body 3 cm (more than r + skin) from every wall.
    return ["particles.shape=" + shape, "world.gravity=0 0 0", "hopper.width=0.8", "hopper.depth=0.5",
            "hopper.height=2.5", "fill.spacing_factor=%g" % spacing, "fill.jitter=0", "fill.clearance=0.03",
            "fill.pour=off", "stop.enabled=false", "output.frame_interval=1"]


def parts_bc(args):
    print("B. pose stage with and without candidate pairs; C. polyhedron_wall with no wall in reach")
    print("   (stage times scaled to processor time by each run's processor / wall time; medians of %d "
          "interleaved runs)" % args.repeats)
    for shape in ("ps1", "ps3"):
        probe = os.path.join(args.runs, "bc_probe_" + shape)
        _, rj = solve(SOLVER, DESIGN1, probe, ["particles.shape=" + shape, "time.end_time=1e-6"])
        body_mass = rj["initial_mass_kg"] / rj["bodies_initial"]
        common = ["fill.mass=%.9g" % (1400 * body_mass), "time.end_time=%.9g" % (args.pose_steps * rj["time_step_s"])]
        res = {"candidates": [], "none": []}
        for k in range(args.repeats):
            for label, spacing in (("candidates", 1.05), ("none", 2.0)):
                out = os.path.join(args.runs, "bc_%s_%s_%d" % (shape, label, k))
                _, rj = solve(SOLVER, DESIGN1, out, sparse_sets(shape, spacing) + common)
                n = rj["steps"]
                staged = staged_seconds(rj, without=("output",))
                # The stage timers read the wall clock; scaled by the run's processor / wall time they
                # estimate processor time (preemption spread evenly over the stages).
                cpu = cpu_of(rj) / rj["wall_seconds"]
                res[label].append({"pose_ns": 1e9 * cpu * profile(rj, "elements") / body_steps(rj),
                                   "wall_us": 1e6 * cpu * profile(rj, "polyhedron_wall") / n,
                                   "pair_us": 1e6 * cpu * profile(rj, "polyhedron") / n,
                                   "step_us": 1e6 * cpu * staged / n, "pairs": rj["polyhedron_pairs"]["candidates"] / n,
                                   "walls": rj["polyhedron_walls"]["candidates"] / n,
                                   "bodies": rj["bodies_initial"], "steps": n})
        med = {label: {key: statistics.median(r[key] for r in runs) for key in runs[0]}
               for label, runs in res.items()}
        for label in ("candidates", "none"):
            m = med[label]
            print("   %s, lattice %s: %d bodies, %d steps, %.0f bounding-sphere pairs and %.0f wall candidates "
                  "per step; pair stage %.1f us, pose %.1f ns per body-step, polyhedron_wall %.2f us, a step "
                  "(without output) %.0f us" % (
                      shape, "1.05 d (neighbours in the Verlet list)" if label == "candidates"
                      else "2.0 d (no pair within the skin)", m["bodies"], m["steps"], m["pairs"], m["walls"],
                      m["pair_us"], m["pose_ns"], m["wall_us"], m["step_us"]))
        c, z = med["candidates"], med["none"]
        print("   B %s: pose without candidates / with = %.2f (goal: close to 0) %s" % (
            shape, z["pose_ns"] / c["pose_ns"], load()))
        print("   C %s: polyhedron_wall with no wall in reach: %.2f us per step for %d bodies (%.1f ns per body, "
              "%.1f %% of the step; goal: close to 0)" % (shape, z["wall_us"], z["bodies"],
                                                          1e3 * z["wall_us"] / z["bodies"],
                                                          100 * z["wall_us"] / z["step_us"]), flush=True)
    print()


def empty_step_cost(rj):
    """Processor seconds per step over the frames at which no body is left in the simulation."""
    tl = rj["frame_timeline"]
    col = {c: i for i, c in enumerate(tl["columns"])}
    empty = [r for r in tl["rows"] if r[col["bodies"]] == 0]
    if len(empty) < 2:
        sys.exit("the hopper never emptied in %s" % rj["scene_file"])
    first, last = empty[0], empty[-1]
    return (last[col["cpu_s"]] - first[col["cpu_s"]]) / (last[col["steps"]] - first[col["steps"]]), \
        last[col["steps"]] - first[col["steps"]]


def part_d(args):
    print("D. discharged bodies: processor time per step once the hopper is empty (design 5, spheres)")
    base = ["hopper.gate_open_start=0.2", "hopper.gate_open_end=0.3", "time.end_time=%g" % args.empty_end,
            "stop.enabled=false", "output.frame_interval=0.05"]
    costs = {}
    for label, mass in (("257 discharged", "2.0"), ("1 discharged", "0.0078")):
        per, n = [], 0
        for k in range(args.repeats):
            out = os.path.join(args.runs, "d_%s_%d" % (label.split()[0], k))
            _, rj = solve(SOLVER, DESIGN5, out, base + ["fill.mass=" + mass])
            c, n = empty_step_cost(rj)
            per.append(c)
        costs[label] = statistics.median(per)
        print("   %s: %.0f ns per step over %d empty steps (median of %d; %s)" % (
            label, 1e9 * costs[label], n, args.repeats, load()), flush=True)
    print("   ratio 257 / 1 = %.2f (goal: 1)\n" % (costs["257 discharged"] / costs["1 discharged"]))


def part_e(args, sphere_shares):
    print("E. frame output at the default interval (0.05 s): the output stage's share of the run")
    if sphere_shares:
        print("   spheres, 15 kg design 1 (A's runs): %.2f %% of the staged time (median of %d; goal < 2 %%)" % (
            100 * statistics.median(sphere_shares), len(sphere_shares)))
    shares = []
    for k in range(args.repeats):
        _, rj = solve(SOLVER, DESIGN1, os.path.join(args.runs, "e_ps3_%d" % k),
                      ["particles.shape=ps3", "fill.mass=1.0", "time.end_time=%g" % args.ps3_end, "stop.enabled=false"])
        shares.append(output_share(rj))
    print("   ps3, 1 kg (350 cubes) design 1, settling to %g s: %.2f %% of the staged time (median of %d, "
          "%.2f-%.2f %%), %d frames (%s; goal < 2 %%)\n" % (
              args.ps3_end, 100 * statistics.median(shares), len(shares), 100 * min(shares), 100 * max(shares),
              rj["frames"], load()))


def main():
    global SOLVER
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--foundation", default="/work/found/build/solver/polydem-solve",
                    help="polydem-solve built from commit 11963e8 (its scene is read from hoppers/ beside "
                         "its build/)")
    ap.add_argument("--runs", default=os.path.join(ROOT, "build", "pay_for_use"), help="run directories")
    ap.add_argument("--repeats", type=int, default=5, help="interleaved runs per binary in A, per case in D")
    ap.add_argument("--sphere-end", type=float, default=0.5, help="simulated seconds of A's runs")
    ap.add_argument("--pose-steps", type=int, default=2000, help="steps of B's and C's runs")
    ap.add_argument("--empty-end", type=float, default=1.5, help="simulated seconds of D's runs")
    ap.add_argument("--ps3-end", type=float, default=0.1, help="simulated seconds of E's ps3 run")
    ap.add_argument("--only", default="A,B,D,E", help="parts to run (C comes with B)")
    ap.add_argument("--solver", default=SOLVER, help="the polydem-solve measured (default: this checkout's build)")
    args = ap.parse_args()
    SOLVER = os.path.abspath(args.solver)
    if not os.access(SOLVER, os.X_OK):
        sys.exit("%s not found: build first (bash scripts/build.sh)" % SOLVER)
    os.makedirs(args.runs, exist_ok=True)
    parts = set(args.only.split(","))
    print("polydem-solve %s, %s\n" % (SOLVER, load()))
    shares = part_a(args) if "A" in parts else None
    if "B" in parts or "C" in parts:
        parts_bc(args)
    if "D" in parts:
        part_d(args)
    if "E" in parts:
        part_e(args, shares)


if __name__ == "__main__":
    main()
