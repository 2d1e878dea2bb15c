#!/bin/bash
# Run a deck written by make_deck.py and print one machine-readable line:
#   liggghts ranks=N steps=S particles_initial=P loop_seconds=X particle_steps_per_s=Y peak_rss_mb_per_rank=Z ...
#
# usage: run_liggghts.sh DECK_DIR NRANKS
#   NRANKS=1 runs the binary directly; NRANKS>1 runs it under `mpirun --allow-run-as-root -np NRANKS`.
#   Each rank runs under GNU time (/usr/bin/time, package `time`), which writes its peak RSS (KiB)
#   and CPU seconds
#   to DECK_DIR/rss.<rank>. The LIGGGHTS log goes to DECK_DIR/log.liggghts, the screen to
#   DECK_DIR/screen.<NRANKS>.txt.
# Environment: LIGGGHTS (binary, default `liggghts`), MPIRUN (default `mpirun`),
#   MPIRUN_ARGS (extra mpirun arguments, default none).
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 DECK_DIR NRANKS" >&2
  exit 2
fi
deck=$1
nranks=$2
here=$(cd "$(dirname "$0")" && pwd)
bin=${LIGGGHTS:-liggghts}
mpirun=${MPIRUN:-mpirun}

[ -f "$deck/in.liggghts" ] || { echo "$0: $deck/in.liggghts not found (run make_deck.py first)" >&2; exit 2; }
command -v "$bin" >/dev/null || { echo "$0: $bin not found (apt-get install liggghts)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "$0: /usr/bin/time not found (apt-get install time)" >&2; exit 2; }

want=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["ranks"])' "$deck/deck.json")
if [ "$want" != "$nranks" ]; then
  echo "$0: warning: deck was made for --ranks $want, running on $nranks" >&2
fi

cd "$deck"
rm -f rss.* log.liggghts loadavg.*
cut -d" " -f1 /proc/loadavg >loadavg.before
screen=screen.$nranks.txt
if [ "$nranks" -eq 1 ]; then
  /usr/bin/time -f '%M %U %S %e' -o rss.0 "$bin" -in in.liggghts -log log.liggghts >"$screen" 2>&1 || {
    echo "$0: LIGGGHTS failed, see $deck/$screen" >&2; tail -20 "$screen" >&2; exit 1; }
else
  # shellcheck disable=SC2016,SC2086  # $OMPI_COMM_WORLD_RANK: expanded by each rank's shell; MPIRUN_ARGS: split on purpose
  "$mpirun" --allow-run-as-root -np "$nranks" ${MPIRUN_ARGS:-} \
    /bin/sh -c 'exec /usr/bin/time -f "%M %U %S %e" -o rss.$OMPI_COMM_WORLD_RANK "$0" -in in.liggghts -log log.liggghts' "$bin" \
    >"$screen" 2>&1 || { echo "$0: LIGGGHTS failed, see $deck/$screen" >&2; tail -20 "$screen" >&2; exit 1; }
fi
cut -d" " -f1 /proc/loadavg >loadavg.after
cd - >/dev/null
/usr/bin/python3 "$here/parse_log.py" "$deck" "$nranks" "$deck/log.liggghts"
