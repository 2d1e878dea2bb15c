# The quick study: the whole 45-run matrix as a smoke check (minutes, not days). 0.2 kg of each shape
# (26 spheres, 70 cubes) in the same hoppers, the gate opening from 0.25 to 0.3 s, 1.2 s in all, the
# flow stop allowed from 0.5 s. It exercises every design, shape and variant, the flow stop, the tables
# and the plots; its numbers are not the study's (a bed one or two bodies deep discharges differently).
results: study/runs/quick
fill_kg: 0.2
gate_open_start: 0.25
gate_open_end: 0.3
end_time: 1.2
set: [stop.margin=0.2, stop.idle_time=0.3, output.frame_interval=0.01]
# Table 4 at the end time. 0.2 kg is a layer one body deep: it leaves a 6d orifice within about 0.1 s
# of the gate being fully open (spheres: 0.202 kg in the hopper at 0.32 s, 0.008 kg at 0.38 s), so the
# rate windows are 0.1 s from the full opening for every shape (frames every 0.01 s: 11 in a window). A
# window that starts earlier finds the spheres of design 5 still in the hopper and no reference rate.
tables_options: "--horizon 1.2 --window-offset 0 --window-length 0.1 --short-window-length 0.1"
# Zones over the slug's exit (0.3-0.4 s), with the thresholds lowered to a bed of a few dozen bodies.
zones_options: "--window-start 0.3 --window-length 0.1 --min-bodies 5 --min-occupancy 0.1"
alive_fraction: 0.5
# The quick runs are too short for the flat-bottom cube bed to differ (config.yaml's figure is for 20 s).
alive_fraction_flat:
  ps3: 0.5
