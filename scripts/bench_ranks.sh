#!/usr/bin/env bash
# Ranks against threads on this machine (docs/scaling.md): the default drum, dry and wet, from the
# flowing states of wetdem_bench's cache, STEPS steps on R ranks x T threads (mpirun; R x T above
# the cores only shows that it runs), ROUNDS rounds in turn; prints a Markdown table of the
# median ns per particle-step (lowest-highest) with each configuration's communication (from
# run.json's rank_traffic) and the state digest, which must be one per scene.
#   bash scripts/bench_ranks.sh [BUILD_DIR] [CACHE_DIR] [STEPS] [ROUNDS]
# The cache is wetdem_bench's (--cache DIR, which makes it on its first run: the default drum at
# t = 2 s). Run nothing else meanwhile.
set -euo pipefail
build=${1:-build}
cache=${2:-bench-cache}
steps=${3:-4000}
rounds=${4:-3}
wetdem=$build/bin/wetdem
[ -f "$cache/wet_flowing.ckpt" ] || { echo "bench_ranks: no $cache/wet_flowing.ckpt; run $build/bin/wetdem_bench --cache $cache first" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMP_WAIT_POLICY=passive
# (shared-memory transfers without ptrace: containers often forbid it)
export OMPI_MCA_btl_vader_single_copy_mechanism=none
mpi=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
configs="1x1 1x2 2x1 2x2 3x1 4x1"
echo "| scene | ranks x threads | ns/particle-step, median (lowest-highest) | communication, % of the step | messages to neighbours / step / rank | collective calls / step | bytes sent / step / rank | state digest |"
echo "|---|---|---|---|---|---|---|---|"
for scene in dry wet; do
  declare -A ns=()
  declare -A info=()
  for r in $(seq "$rounds"); do
    for how in $configs; do
      dir=$work/$scene-$how-$r
      ranks=${how%x*} threads=${how#*x}
      args=(run --from "$cache/${scene}_flowing.ckpt" --out "$dir" --threads "$threads" --fixed-threads
        --no-progress --no-analyze --set output.vtu_interval=0 --set checkpoint.interval=1e9)
      [ $scene = dry ] && args+=(--set liquid.enabled=false)
      # (the cached states are at t = 2 s, wetdem_bench's flowing time)
      end=$(awk -v n="$steps" 'BEGIN { printf "%.9f", 2.0 + n * 2.5e-6 }')
      if [ "$ranks" = 1 ]; then
        "$wetdem" "${args[@]}" --set simulation.end_time="$end" >"$dir.log" 2>&1
      else
        "${mpi[@]}" -np "$ranks" "$wetdem" "${args[@]}" --set simulation.end_time="$end" >"$dir.log" 2>&1
      fi
      ns[$how]="${ns[$how]:-} $(sed -n 's/.*"ns_per_particle_step": \([0-9.e+-]*\).*/\1/p' "$dir/run.json")"
      info[$how]=$(/usr/bin/python3 - "$dir/run.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
t = j.get("rank_traffic")
if t:
    print(f'{100 * t["communication_seconds"] / t["step_seconds"]:.1f} | {t["messages_per_step"]:.1f} | {t["collectives_per_step"]:.1f} | {t["bytes_per_step"]:.0f} | {j["state_digest"]}')
else:
    print(f'- | - | - | - | {j["state_digest"]}')
PY
)
    done
  done
  for how in $configs; do
    stats=$(echo "${ns[$how]}" | tr ' ' '\n' | grep . | sort -g | awk '{ v[NR] = $1 } END { printf "%.1f (%.1f-%.1f)", v[int((NR + 1) / 2)], v[1], v[NR] }')
    echo "| $scene drum | $how | $stats | ${info[$how]} |"
  done
done
