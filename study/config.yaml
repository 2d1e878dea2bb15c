# The study of Hoehner, Wirtz & Scherer (2012): every shape in every hopper design, plus approach #1 of
# the contact points for PS1-3 in design 1 (the paper's Fig. 8): 7 x 6 + 3 = 45 runs. Paths are relative
# to the repository root. Override any value with --config key=value or a second --configfile (quick.yaml).

results: study/runs/full           # the results tree: one run directory per run, then tables/ and plots/
solver: build/solver/polydem-solve
post: build/postproc/polydem-post

designs: [1, 2, 3, 4, 5, 6]        # hoppers/designN.cfg
shapes: [sphere, cls1, cls2, cls3, ps1, ps2, ps3]
approach1:                         # runs with polyhedra.contact_points = 1, named dN-SHAPE-cp1
  designs: [1]
  shapes: [ps1, ps2, ps3]
only: []                           # run names to restrict the matrix to (e.g. [d1-sphere, d3-sphere])
archive: ""                        # for the archive target: where the runs are archived (a results tree)

# The protocol (paper 4-5): 15 kg, the gate opening from 1.0 to 1.2 s, Table 4 at 20 s. The design files
# hold the same values; they are passed again so that the quick configuration can change them.
fill_kg: 15
gate_open_start: 1.0               # s
gate_open_end: 1.2                 # s
end_time: 20                       # s
set: []                            # further --set section.key=value overrides for every run

# polydem-post tables and plot options (windows: paper 5.3-5.4; see polydem-post tables --help).
tables_options: ""
# polydem-post zones --table options (window: 0.5 s after the full opening for 1 s, the time of the
# paper's velocity pictures; see polydem-post zones --help).
zones_options: ""

# Threads per run. On the project's 2-core machine two 1-thread runs at once finished a pair of runs
# sooner than two 2-thread runs in turn (study/bench_threads.sh; figures in study/README.md).
threads_per_run: 1

# For the time estimate printed before the start (study/estimate.py): the per-shape speeds, and the mean
# fraction of the bodies still in the simulation after the gate opens, counted to 20 s (a run stopped
# earlier has none left after its stop). Measured on the design-1 sphere run to 20 s (4.46e8 body-steps
# for 1930 bodies: 0.097 after the opening); the design-1 runs of CLS1-3 and PS1-2 gave 0.08-0.10 with
# their flow stops, those of design 2 0.13-0.21.
speeds: study/speeds.json
alive_fraction: 0.1
# Shapes whose flat-bottomed runs (designs 1-2) keep much more: the 15 kg cube bed of design 1 held 40 %
# of its bodies from 4.2 s to its flow stop at 8.7 s (d1-ps3: 0.195; it took 5 h 37 min of one core).
alive_fraction_flat:
  ps3: 0.2
two_thread_speedup: 1.0            # of a 2-thread run over a 1-thread run (bench_threads.sh)
cores: 2                           # for the estimate when snakemake does not say (its --cores wins)
