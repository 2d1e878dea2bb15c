#!/usr/bin/env bash
# Two 1-thread runs at once, or one 2-thread run after the other: which finishes a pair of study runs
# sooner on this machine? Runs the pair both ways, interleaved, REPEATS times (default 5), and prints each
# wall time, the medians and their ratio, with the load average before each measurement. The study's
# default (study/config.yaml: threads_per_run) follows from it.
#
# usage: study/bench_threads.sh [REPEATS] [SHAPE] [END_TIME_S] [FILL_KG]
#        (defaults: 5 sphere 0.3 15: the design-1 fill, lattice falling and settling)
set -euo pipefail
cd "$(dirname "$0")/.."
repeats=${1:-5}
shape=${2:-sphere}
end_time=${3:-0.3}
fill=${4:-15}
solver=./build/solver/polydem-solve
work=$(mktemp -d /tmp/polydem-threads.XXXXXX)
trap 'rm -rf "$work"' EXIT
run() {  # run DIR THREADS
  "$solver" hoppers/design1.cfg --quiet --threads "$2" --out "$1" --overwrite \
    --set particles.shape="$shape" --set fill.mass="$fill" --set stop.enabled=false --end-time "$end_time" \
    --frame-interval "$end_time"
}
now() { date +%s.%N; }
echo "# $shape, design 1, fill $fill kg, end time $end_time s; $(nproc) cores"
parallel=() sequential=()
for ((k = 1; k <= repeats; ++k)); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  t0=$(now); run "$work/a" 1 & run "$work/b" 1 & wait; t1=$(now)
  p=$(echo "$t1 - $t0" | bc -l)
  load2=$(cut -d' ' -f1 /proc/loadavg)
  t0=$(now); run "$work/a" 2; run "$work/b" 2; t1=$(now)
  s=$(echo "$t1 - $t0" | bc -l)
  printf 'repeat %d: two 1-thread runs at once %7.2f s (load %s) | two 2-thread runs in turn %7.2f s (load %s)\n' \
    "$k" "$p" "$load" "$s" "$load2"
  parallel+=("$p") sequential+=("$s")
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
mp=$(median "${parallel[@]}") ms=$(median "${sequential[@]}")
printf 'median: two 1-thread runs at once %.2f s, two 2-thread runs in turn %.2f s; ratio (in turn / at once) %.3f\n' \
  "$mp" "$ms" "$(echo "$ms / $mp" | bc -l)"
