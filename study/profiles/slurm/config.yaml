# snakemake -s study/Snakefile --profile study/profiles/slurm [--configfile ...]
# Every run is a Slurm job (sbatch) with the run's threads, memory and a time limit of twice its
# estimate (study/estimate.py); tables and plots run where snakemake runs (localrules). Start snakemake
# itself on the login node (in tmux or screen: it waits for the jobs), from the repository root, with the
# repository on a file system the compute nodes share. Add --partition=... or --account=... to the
# sbatch line for your site. (Snakemake 7.19+ also has a built-in executor: slurm: true.)
cluster: "sbatch --parsable --cpus-per-task={threads} --mem={resources.mem_mb} --time={resources.runtime} --job-name=polydem-{rule}-{wildcards} --output=slurm-polydem-%j.log"
jobs: 45                 # at most this many runs queued at once
latency-wait: 120        # s for outputs to appear on a shared file system
rerun-incomplete: true
keep-going: true
keep-incomplete: true    # a failed run keeps its run.json ("failed" and why) and mass.csv; it is redone next time
restart-times: 1         # a run killed by its node is submitted once more
printshellcmds: true
