#!/usr/bin/env bash
# The state-hash table of short design-1 runs of every shape at 1 and 2 threads (bench/state_hashes.cpp).
#   bash bench/state_hashes.sh            run, print, and write the table to bench/state_hashes.txt
#   bash bench/state_hashes.sh --check    run and compare with the committed table: rows whose hash changed
#                                         are listed and the exit code is 1
# Extra arguments go to bench-state-hashes (e.g. --scenes ps3 mixed --threads 1 2 3 8).
# bench/state_hashes_main.txt is the table of the engine before the contact-pipeline redesign;
# solver/DESIGN.md ("The contact pipeline") says which rows changed since and why.
set -euo pipefail
cd "$(dirname "$0")/.."
table=bench/state_hashes.txt
check=0
if [ "${1:-}" = "--check" ]; then
  check=1
  shift
fi
[ -f build/CMakeCache.txt ] || bash scripts/build.sh
cmake --build build --target bench-state-hashes >/dev/null
out=$(mktemp)
trap 'rm -f "$out"' EXIT
{
  echo "# bench-state-hashes at $(git rev-parse --short HEAD)$(git diff --quiet || echo '+changes'), $(date -u +%Y-%m-%d), load:$(uptime | sed 's/.*load average://')"
  nice -n 10 build/bench/bench-state-hashes "$@"
} | tee "$out"
if [ "$check" = 0 ]; then
  cp "$out" "$table"
  echo "written to $table"
  exit 0
fi
# Compare (scene, threads) -> hash with the committed table.
awk 'NR == FNR { if ($1 !~ /^#/ && $1 != "scene") ref[$1 " " $2] = $8; next }
     $1 !~ /^#/ && $1 != "scene" {
       key = $1 " " $2
       if (!(key in ref)) { print "new row: " key " " $8; next }
       if (ref[key] != $8) { print "CHANGED: " key " " ref[key] " -> " $8; bad = 1 } else same++
     }
     END { print same + 0 " rows unchanged"; exit bad }' "$table" "$out"
