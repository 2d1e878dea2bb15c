#!/usr/bin/env bash
# Builds the libFuzzer harnesses (the fuzz preset: clang-14, ASan + UBSan, build-fuzz/) and fuzzes each
# target for a while, starting from its committed seeds (fuzz/corpus/TARGET) plus what earlier runs of
# this script found (build-fuzz/corpus/TARGET, never committed). Short by default, for CI; a campaign is
#   nice -n 10 bash scripts/fuzz.sh --seconds 3600 particle_frame
# Exits 1 if any target crashed, hung, leaked or broke a check; the input is then in
# build-fuzz/artifacts/TARGET/ (see fuzz/README.md for what to do with it). A campaign on a target with
# a known finding in code we cannot fix here (fuzz/crashes/) passes --keep-going: libFuzzer then runs
# in fork mode, saves every finding and carries on. --runs N [--seed S] instead fuzzes each target for N
# executions from the committed seeds alone (a fresh working corpus) with libFuzzer's seed S: a budget
# that does not depend on the machine's speed, as CI wants. (Two such runs still differ a little:
# libFuzzer's coverage feedback is not deterministic with these harnesses.)
set -euo pipefail
cd "$(dirname "$0")/.."

usage() {
  echo "usage: scripts/fuzz.sh [--seconds N | --runs N [--seed S]] [--keep-going] [--list] [TARGET...]   (default: every target, 10 s each)"
}
seconds=10
fixed_runs=0
seed=1
keep_going=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds)
      [ $# -ge 2 ] && [[ "$2" =~ ^[1-9][0-9]*$ ]] || { echo "scripts/fuzz.sh: --seconds needs a positive integer" >&2; exit 2; }
      seconds=$2
      shift 2
      ;;
    --runs | --seed)
      [ $# -ge 2 ] && [[ "$2" =~ ^[1-9][0-9]*$ ]] || { echo "scripts/fuzz.sh: $1 needs a positive integer" >&2; exit 2; }
      if [ "$1" = --runs ]; then fixed_runs=$2; else seed=$2; fi
      shift 2
      ;;
    --keep-going)
      keep_going=1
      shift
      ;;
    --list)
      ls fuzz/corpus
      exit 0
      ;;
    -h | --help)
      usage
      exit 0
      ;;
    -*)
      echo "scripts/fuzz.sh: unknown option $1" >&2
      usage >&2
      exit 2
      ;;
    *)
      [ -d "fuzz/corpus/$1" ] || { echo "scripts/fuzz.sh: no target '$1' (scripts/fuzz.sh --list)" >&2; exit 2; }
      targets+=("$1")
      shift
      ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || mapfile -t targets < <(ls fuzz/corpus)

command -v clang++-14 >/dev/null || { echo "scripts/fuzz.sh: clang++-14 is missing (apt-get install clang-14 libclang-rt-14-dev)" >&2; exit 2; }
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  command -v ninja >/dev/null 2>&1 && export CMAKE_GENERATOR=${CMAKE_GENERATOR:-Ninja}
  command -v ccache >/dev/null 2>&1 && export CMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER:-ccache}
  cmake --preset fuzz >/dev/null
fi
cmake --build build-fuzz -j "$(nproc)" --target "${targets[@]/#/fuzz-}"

# Leaks inside VTK on paths that are already errors are listed, with their reproducers, in the
# suppression file; everything else a sanitizer reports stops the target.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/fuzz/sanitizer/lsan.supp}
mode=()
[ $keep_going -eq 1 ] && mode=(-fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1)
status=0
printf '%-16s %12s %8s  %s\n' target executions seconds result
for target in "${targets[@]}"; do
  work=build-fuzz/corpus/$target
  artifacts=build-fuzz/artifacts/$target/
  log=build-fuzz/logs/$target.log
  mkdir -p "$work" "$artifacts" "$(dirname "$log")"
  dict=()
  [ -f "fuzz/dict/$target.dict" ] && dict=(-dict="fuzz/dict/$target.dict")
  stamp=$(mktemp)
  # -timeout: an input taking 30 s is a hang; -rss_limit_mb: 2 GiB is an out-of-memory finding.
  set +e
  budget=(-max_total_time="$seconds")
  if [ "$fixed_runs" -gt 0 ]; then
    # A fixed budget from the committed seeds alone: an earlier run's corpus would change the inputs.
    rm -rf "$work" && mkdir -p "$work"
    budget=(-runs="$fixed_runs" -seed="$seed")
  fi
  "build-fuzz/fuzz/fuzz-$target" "${mode[@]}" "${budget[@]}" -timeout=30 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$artifacts" "${dict[@]}" "$work" "fuzz/corpus/$target" \
    >"$log" 2>&1 &
  pid=$!
  wait $pid
  rc=$?
  set -e
  # The harness's scratch directory (fuzz/fuzz_input.cpp) survives a crash.
  rm -rf "/dev/shm/polydem-fuzz-$pid"
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  took=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)
  found=$(find "$artifacts" -type f -newer "$stamp" | wc -l)
  rm -f "$stamp"
  if [ $rc -eq 0 ] && [ "$found" -eq 0 ]; then
    result=ok
  else
    result="FOUND (exit $rc, $found new in $artifacts): $(grep -m1 -o 'Test unit written to .*' "$log" || echo "see $log")"
    status=1
  fi
  printf '%-16s %12s %8s  %s\n' "$target" "${runs:-?}" "${took:-$seconds}" "$result"
done
exit $status
