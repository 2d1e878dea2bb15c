# snakemake -s study/Snakefile --profile study/profiles/local [--configfile study/quick.yaml]
# This machine: 2 cores, two 1-thread runs at a time (config.yaml: threads_per_run).
cores: 2
rerun-incomplete: true   # a run killed midway is redone, not left half-written
keep-going: true         # one failed run does not stop the others
keep-incomplete: true    # a failed run keeps its run.json ("failed" and why) and mass.csv; it is redone next time
printshellcmds: true
show-failed-logs: true
