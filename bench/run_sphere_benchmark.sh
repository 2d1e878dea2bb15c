#!/usr/bin/env bash
# Sphere benchmark of issue 2: particle-steps per second of the design-1 sphere fill (settle + gate +
# discharge) in polydem (1 and 2 threads) and in LIGGGHTS (1 rank, and 2 ranks split along x) from the
# same initial state, same machine, same run; prints the figures, the ratios and peak memory.
#
# usage: bench/run_sphere_benchmark.sh [END_TIME_S]     (default 2.5 s = 250 000 steps of 1e-5 s)
# Needs a built tree (scripts/build.sh) and, for the peer, `apt-get install liggghts openmpi-bin time`.
set -euo pipefail
cd "$(dirname "$0")/.."
end_time=${1:-2.5}
dt=1e-5
steps=$(python3 -c "print(round($end_time / $dt))")
work=$(mktemp -d /tmp/polydem-bench.XXXXXX)
bench=./build/bench/bench-sphere-hopper

echo "# design-1 sphere fill, end time $end_time s ($steps steps of $dt s), $(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg)"
"$bench" --end-time 1e-5 --set time.dt=$dt --initial-csv "$work/fill.csv" > /dev/null
results=()
for threads in 1 2; do
  line=$("$bench" --threads "$threads" --end-time "$end_time" --set time.dt=$dt | tee "$work/polydem_$threads.txt" | head -1)
  echo "$line"
  results+=("$line")
  sed -n '2,$p' "$work/polydem_$threads.txt"
done

lg=()
if command -v liggghts > /dev/null && [ -x /usr/bin/time ]; then
  for ranks in 1 2; do
    bench/liggghts/make_deck.py "$work/fill.csv" "$work/lg$ranks" --steps "$steps" --ranks "$ranks" > /dev/null
    line=$(bench/liggghts/run_liggghts.sh "$work/lg$ranks" "$ranks" | tail -1)
    echo "$line"
    lg+=("$line")
  done
else
  echo "# liggghts or /usr/bin/time missing: apt-get install liggghts openmpi-bin time"
fi

field() { sed -n "s/.*$1=\([^ ]*\).*/\1/p" <<< "$2"; }
echo
printf '%-28s %16s %14s %16s\n' "run" "particle-steps/s" "peak MB" "vs LIGGGHTS"
for k in 0 1; do
  ours=$(field particle_steps_per_s "${results[$k]}")
  mem=$(field peak_rss_mb "${results[$k]}")
  ratio="-"
  if [ ${#lg[@]} -eq 2 ]; then
    theirs=$(field particle_steps_per_s "${lg[$k]}")
    ratio=$(python3 -c "print(f'{$ours / $theirs:.2f}x')")
  fi
  printf '%-28s %16s %14s %16s\n' "polydem $((k + 1)) thread(s)" "$ours" "$mem" "$ratio"
done
if [ ${#lg[@]} -eq 2 ]; then
  for k in 0 1; do
    printf '%-28s %16s %14s\n' "liggghts $((k + 1)) rank(s)" "$(field particle_steps_per_s "${lg[$k]}")" \
      "$(field peak_rss_mb_per_rank "${lg[$k]}")/rank"
  done
fi
echo "# raw output in $work"
