#!/usr/bin/env bash
# A 2-thread run beside a busy loop on one core, against a 1-thread run on the free core, and the
# same runs on the quiet machine (docs/performance.md, "the threads of a step"):
#   bash bench/shared_cores.sh [WETDEM_BINARY]
# Each run is the default drum to 0.3 s (120,000 steps) without analysis; the busy loop is
# pinned to the last core with taskset. Prints the wall times, the runs' thread switches, and a
# hash of each run's timeseries.csv (all equal: the same bits on any thread count).
# Run it on an otherwise quiet machine with at least 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
wetdem=${1:-build/bin/wetdem}
out=$(mktemp -d)
last=$(($(nproc) - 1))
run() {
  local name=$1
  shift
  local start end
  start=$(date +%s.%N)
  "$@" --out "$out/$name" --no-progress --no-analyze --set simulation.end_time=0.3 \
    >"$out/$name.log" 2>&1
  end=$(date +%s.%N)
  printf '%-26s %6.1f s  %s\n' "$name" "$(echo "$end - $start" | bc)" \
    "$(md5sum <"$out/$name/timeseries.csv" | cut -c1-12)"
  grep -h "threads:" "$out/$name/wetdem.log" || true
}
echo "quiet machine"
run quiet_1_thread "$wetdem" run --threads 1
run quiet_2_threads_fixed "$wetdem" run --threads 2 --fixed-threads
run quiet_2_threads "$wetdem" run --threads 2
taskset -c "$last" bash -c 'while :; do :; done' &
hog=$!
trap 'kill $hog 2>/dev/null || true; rm -rf "$out"' EXIT
echo "a busy loop on core $last"
run busy_1_thread_free_core taskset -c 0 "$wetdem" run --threads 1
run busy_2_threads_fixed "$wetdem" run --threads 2 --fixed-threads
run busy_2_threads "$wetdem" run --threads 2
