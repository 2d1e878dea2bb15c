#!/usr/bin/env bash
# Cluster benchmark of issue 3: particle-steps per second of the design-1 fill with CLS1, CLS2, CLS3 at
# 1 and 2 threads, the cost per sub-sphere contact, and the sphere figure beside them.
#
# usage: bench/run_cluster_benchmark.sh [END_TIME_S]   (default 0.3 s: the fall and the first impacts)
set -euo pipefail
cd "$(dirname "$0")/.."
end_time=${1:-0.3}
bench=./build/bench/bench-sphere-hopper
echo "# design-1 fill, end time $end_time s, $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)"
for shape in sphere cls1 cls2 cls3; do
  for threads in 1 2; do
    line=$("$bench" --threads "$threads" --end-time "$end_time" --set particles.shape=$shape --set time.dt=auto | head -1)
    echo "$shape $line"
  done
done
