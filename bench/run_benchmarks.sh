#!/usr/bin/env bash
# The benchmark suite of docs/performance.md, in one command:
#   bash bench/run_benchmarks.sh [BUILD_DIR]
# Builds (Release), then prints the drum table (dry and wet default drum after settling: ns per
# particle-step on 1 and 2 threads, median of 3 runs of 2000 steps, contacts and bridges per
# particle, peak memory; and two 1-thread runs side by side, whose capacity, 2 t1 / t_side, is
# what two threads can give at best on the machine at that time) and the two scaling series (about 6e3 to 1e6 particles, 1 and 2
# threads): the flowing wet drum repeated along its axis, and lattice beds in drums scaled up.
# The first run settles the two drums once (a few minutes) and caches them in
# BUILD_DIR/bench-cache.
# Run it on a quiet machine: other busy processes make OpenMP threads wait for each other.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target wetdem_bench >/dev/null
echo "wetdem benchmark, commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown), $(date -u +%Y-%m-%d), $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
"$build/bin/wetdem_bench" --steps 2000 --repeats 3 --scaling
