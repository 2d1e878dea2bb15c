#!/usr/bin/env pvpython
"""When would a finished run have met the flow stop of today's solver?

Reads a run's frames (particles_NNNNNN.vtu), mass.csv and run.json, and finds the first frame at which
the flow stop of run.hpp holds: no body discharged for stop.idle_time (from mass.csv), the kinetic energy
of translation per kilogram in the hopper at most stop.kinetic_energy, and no body in the hopper that
has moved faster than stop.max_speed on average over the idle time (its centre now against the frame
at the solver's position snapshot: due every idle time / 4 from the earliest stop minus the idle time,
the newest at least the idle time old). It prints that time, the mass in the hopper then and at the run's end, and the
run's own stop, so a run made with the earlier criterion (the speed of the fastest body at the record)
can be compared with the current one, and a run that reached its end time shows whether the stop would
have changed its residual.

Frames only, so it is coarser than the solver (frames every output.frame_interval, not every mass
record) and its energy has no rotational part (the frames hold no inertia), so it can find the
criterion holding a frame before the solver would; the solver's own stop is exact. Needs VTK's Python
modules: run it with pvpython (Debian's paraview), e.g.

    pvpython study/flow_stop_replay.py study/results/full/d1-cls1 [RUN_DIR ...]
"""
import argparse
import csv
import glob
import json
import math
import os
import sys

from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

SNAPSHOTS_PER_IDLE = 4  # run.hpp: kSnapshotsPerIdle


def read_frame(path):
    """(time, {body id: (centre, squared speed, mass)}) of one frame."""
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    time = grid.GetFieldData().GetArray("time").GetValue(0)
    bodies = {}
    cells = grid.GetCellData()
    points = grid.GetPointData()
    if grid.GetNumberOfCells() > 0 and cells.GetArray("id") is not None:
        # Polyhedra: one cell per body, its centre on each of its points.
        ids, velocity, mass = cells.GetArray("id"), cells.GetArray("velocity"), cells.GetArray("mass")
        centre = points.GetArray("center")
        for c in range(grid.GetNumberOfCells()):
            v = velocity.GetTuple3(c)
            x = centre.GetTuple3(grid.GetCell(c).GetPointId(0))
            bodies[int(ids.GetValue(c))] = (x, v[0] ** 2 + v[1] ** 2 + v[2] ** 2, mass.GetValue(c))
    else:
        # Spheres and clusters: points (a cluster's sub-spheres share its id and centre).
        ids, velocity, mass = points.GetArray("id"), points.GetArray("velocity"), points.GetArray("mass")
        centre = points.GetArray("center")
        for i in range(grid.GetNumberOfPoints()):
            body = int(ids.GetValue(i))
            if body in bodies:
                continue
            v = velocity.GetTuple3(i)
            x = centre.GetTuple3(i) if centre is not None else grid.GetPoints().GetPoint(i)
            bodies[body] = (x, v[0] ** 2 + v[1] ** 2 + v[2] ** 2, mass.GetValue(i))
    # Bodies below the orifice plane have been discharged (the solver books them as they cross it).
    floor = grid.GetFieldData().GetArray("probe_floor_z")
    if floor is not None:
        z = floor.GetValue(0)
        bodies = {b: v for b, v in bodies.items() if v[0][2] >= z}
    return time, bodies


def replay(run_dir):
    with open(os.path.join(run_dir, "run.json")) as f:
        run = json.load(f)
    stop = run["stop"]
    idle, energy_bound, speed_bound = stop["idle_time_s"], stop["kinetic_energy_j_per_kg"], stop["max_speed_m_per_s"]
    with open(os.path.join(run_dir, "mass.csv")) as f:
        rows = [(float(r["time_s"]), float(r["mass_in_hopper_kg"]), int(r["bodies_discharged"]))
                for r in csv.DictReader(f)]
    discharges, seen = [], 0
    for t, _, n in rows:
        if n > seen:
            discharges.append(t)
            seen = n

    def mass_at(t):
        m = rows[0][1]
        for time, mass, _ in rows:
            if time > t + 1e-9:
                break
            m = mass
        return m

    frames = sorted(glob.glob(os.path.join(run_dir, "particles_*.vtu")))
    cache = {}

    def frame(i):
        if i not in cache:
            cache[i] = read_frame(frames[i])
        return cache[i]

    times = [None] * len(frames)
    found = None
    for i in range(len(frames)):
        t, bodies = frame(i)
        times[i] = t
        if t < stop["earliest_s"] - 1e-9:
            cache.pop(i, None)
            continue
        last = max([d for d in discharges if d <= t + 1e-9], default=0.0)
        if t - last < idle - 1e-9:
            continue
        # The solver's reference: its snapshots are due every idle time / 4 from the earliest stop minus
        # the idle time, and the one compared is the newest at least the idle time old; take the first
        # frame at or after that due time (the same state when the frame interval divides idle / 4).
        period = idle / SNAPSHOTS_PER_IDLE
        first_due = stop["earliest_s"] - idle
        due = first_due + math.floor((t - idle - first_due + 1e-9) / period) * period
        if due < first_due - 1e-9:
            continue
        k = min((j for j in range(i) if times[j] is not None and times[j] >= due - 1e-9), default=None)
        if k is None or times[k] > t - idle + 1e-9:
            continue
        then_time, then = frame(k)
        mass = sum(m for _, _, m in bodies.values())
        energy = sum(0.5 * m * s2 for _, s2, m in bodies.values()) / mass if mass > 0 else 0.0
        farthest = 0.0
        for body, (x, _, _) in bodies.items():
            if body not in then:
                farthest = math.inf
                break
            farthest = max(farthest, math.dist(x, then[body][0]))
        mean_speed = farthest / (t - then_time)
        if energy <= energy_bound and mean_speed <= speed_bound:
            fastest = math.sqrt(max((s2 for _, s2, _ in bodies.values()), default=0.0))
            found = (t, energy, mean_speed, t - then_time, fastest)
            break
        for j in [j for j in cache if j < k]:
            del cache[j]
    end = run["simulated_time_s"]
    name = os.path.basename(os.path.normpath(run_dir))
    own = f"its own stop: {stop.get('reason')} at {end:.3f} s, {mass_at(end):.4f} kg in the hopper"
    last = f"last discharge {discharges[-1]:.3f} s" if discharges else "nothing discharged"
    if found is None:
        print(f"{name}: the criterion never holds in the frames; {own}; {last}")
        return
    t, energy, mean_speed, window, fastest = found
    print(f"{name}: holds at {t:.3f} s ({mass_at(t):.4f} kg in the hopper; {energy:.2e} J/kg, fastest mean "
          f"speed {mean_speed:.2e} m/s over {window:.2f} s, fastest body {fastest:.2e} m/s); {own}; {last}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", metavar="RUN_DIR")
    args = parser.parse_args()
    for run_dir in args.runs:
        try:
            replay(run_dir)
        except (OSError, KeyError, ValueError) as e:
            print(f"{run_dir}: cannot replay: {e}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
