#!/usr/bin/env bash
# Runs on several MPI ranks (parallel/mpi_team.hpp) end in the bits of one rank: each scene is
# brought to a flowing state on one rank, written as a checkpoint, and continued for STEPS steps
# with mpirun on 1, 2, 3 and 4 ranks of 1 and 2 OpenMP threads (the wet drum every combination,
# the others some; more ranks than cores: --oversubscribe, passive waits), and without mpirun; every continuation must end in the same
# state_digest (run.json) and write the same timeseries.csv. Then a run stopped by SIGTERM on 3
# ranks resumes on 2 and on 1 rank to the bits of the run that never stopped, a run whose rank
# was killed (SIGKILL) resumes from its last checkpoint, a study runs its points on 2 ranks, and a
# case that ranks cannot run yet is refused with a message.
#   bash tests/ranks/check_ranks.sh WETDEM_BINARY [WORK_DIR]
# Scenes: the wet default drum (the thesis' case 4, 6112 beads, flowing); a dry drum; a wet bed
# thrown against the drum's top; the periodic wet chute; a wet bed in an open box of triangles (a
# mesh wall).
set -euo pipefail
wetdem=$(readlink -f "$1")
work=${2:-$(mktemp -d)}
mkdir -p "$work"
here=$(cd "$(dirname "$0")/../.." && pwd)
steps=2000
dt=2.5e-6
export OMP_WAIT_POLICY=passive
# (shared-memory transfers without ptrace: containers often forbid it)
export OMPI_MCA_btl_vader_single_copy_mechanism=none
mpi=(mpirun --oversubscribe --bind-to none)
[ "$(id -u)" -eq 0 ] && mpi+=(--allow-run-as-root)
quiet=(--no-progress --no-analyze --set checkpoint.interval=1e9)
fail() {
  echo "check_ranks: $*" >&2
  exit 1
}
digest() { sed -n 's/^  "state_digest": "\([0-9a-f]*\)",$/\1/p' "$1/run.json"; }
end_of() { awk -v s="$1" -v n="$2" -v dt="$dt" 'BEGIN { printf "%.9f", s + n * dt }'; }

# continue NAME START_DIR START_TIME CONFIGS...: the state START_DIR continued STEPS steps without
# mpirun (serial) and as each RANKSxTHREADS; every one must end in the serial run's state_digest,
# timeseries.csv and (where there are walls) walls.csv
continue_on_ranks() {
  local name=$1 start=$2 settle=$3
  shift 3
  local end reference="" d
  end=$(end_of "$settle" "$steps")
  rm -rf "$work/$name/runs"
  mkdir -p "$work/$name/runs"
  for how in serial "$@"; do
    local dir=$work/$name/runs/$how
    cp -r "$start" "$dir"
    if [ "$how" = serial ]; then
      "$wetdem" run --resume "$dir" --threads 1 "${quiet[@]}" --set simulation.end_time="$end" \
        >>"$work/$name.log" 2>&1 || fail "$name: the run without mpirun failed"
    else
      "${mpi[@]}" -np "${how%x*}" "$wetdem" run --resume "$dir" --threads "${how#*x}" \
        --fixed-threads "${quiet[@]}" --set simulation.end_time="$end" >>"$work/$name.log" 2>&1 ||
        fail "$name: $how (ranks x threads) failed: $(tail -3 "$work/$name.log")"
    fi
    d=$(digest "$dir")
    if [ -z "$reference" ]; then
      reference=$d
      echo "check_ranks: $name: contacts, wall contacts, bridges $(tail -1 "$start/timeseries.csv" |
        cut -d, -f3,5,13) -> $(tail -1 "$dir/timeseries.csv" | cut -d, -f3,5,13) in $steps steps; one rank: $d"
      continue
    fi
    local serial=$work/$name/runs/serial
    [ "$d" = "$reference" ] && cmp -s "$serial/timeseries.csv" "$dir/timeseries.csv" ||
      fail "$name: $how (ranks x threads) ends in $d, one rank in $reference"
    [ ! -f "$serial/walls.csv" ] || cmp -s "$serial/walls.csv" "$dir/walls.csv" ||
      fail "$name: $how (ranks x threads) writes another walls.csv"
    echo "check_ranks: $name: $how (ranks x threads) = one rank, bit for bit"
  done
}
# scene NAME SETTLE_TIME CONFIGS CASE [--set ...]: the start state from the case, then its
# continuations as CONFIGS (RANKSxTHREADS, comma-separated)
scene() {
  local name=$1 settle=$2 configs=$3
  shift 3
  rm -rf "$work/$name"
  "$wetdem" run "$@" --out "$work/$name/start" --threads 2 "${quiet[@]}" \
    --set output.vtu_interval=0 --set simulation.end_time="$settle" >"$work/$name.log" 2>&1 ||
    fail "$name: the start run failed"
  continue_on_ranks "$name" "$work/$name/start" "$settle" ${configs//,/ }
}

scene wet_drum 0.3 1x1,1x2,2x1,2x2,3x1,3x2,4x1,4x2 "$here/cases/wet_case4.toml" --set drum.rotation_start=0.05
scene dry_drum 0.2 1x2,2x1,3x2,4x1 "$here/cases/dry_25rpm.toml" --set particles.count=1500 \
  --set drum.diameter=0.05 --set drum.rotation_start=0.05
# impact: the bed of a small wet drum, then gravity turned upward (200 m/s^2): the bed lifts off
# the drum's bottom, flies and hits its top, where hundreds of contacts and bridges form and
# break within the 2000 steps, across the slabs' borders
small=(--set particles.count=1500 --set drum.diameter=0.05 --set liquid.total_volume=9.8e-07
  --set drum.rotation_start=1 --threads 2 "${quiet[@]}" --set output.vtu_interval=0)
rm -rf "$work/impact" "$work/impact_bed" "$work/impact_start"
"$wetdem" run "$here/cases/wet_case4.toml" "${small[@]}" --set simulation.end_time=0.15 \
  --out "$work/impact_bed" >"$work/impact.log" 2>&1 || fail "impact: the bed failed"
"$wetdem" run "$here/cases/wet_case4.toml" "${small[@]}" --set "simulation.gravity=[0.0, 200.0, 0.0]" \
  --from "$work/impact_bed" --set simulation.end_time=0.1625 --out "$work/impact_start" \
  >>"$work/impact.log" 2>&1 || fail "impact: the start failed"
continue_on_ranks impact "$work/impact_start" 0.1625 2x1 3x2 4x1

# the wet chute, periodic along and across the flow (the slabs are cut along the height, the
# one axis that is not periodic), falling onto its rough base of fixed beads
scene chute 0.1 1x2,2x1,2x2,3x1,4x1 "$here/cases/chute/chute_wet_22deg.toml"

# a wet bed settling in an open box of triangles (a mesh wall from an STL file, wall bridges):
# its contacts with the mesh's faces, edges and corners, on either side of the slabs' borders
mesh=$work/mesh_bin
rm -rf "$mesh" "$work/mesh_start"
mkdir -p "$mesh"
python3 - "$mesh/box.stl" <<'PY'
import sys
L, H = 0.015, 0.04  # an open box, 30 x 30 mm, 40 mm high
quads = [[(-L, 0, -L), (L, 0, -L), (L, 0, L), (-L, 0, L)],
         [(-L, 0, -L), (-L, H, -L), (L, H, -L), (L, 0, -L)],
         [(-L, 0, L), (L, 0, L), (L, H, L), (-L, H, L)],
         [(-L, 0, -L), (-L, 0, L), (-L, H, L), (-L, H, -L)],
         [(L, 0, -L), (L, H, -L), (L, H, L), (L, 0, L)]]
out = ["solid box"]
for q in quads:
    for t in ([q[0], q[1], q[2]], [q[0], q[2], q[3]]):
        out += [" facet normal 0 0 0", "  outer loop"]
        out += ["   vertex %r %r %r" % p for p in t]
        out += ["  endloop", " endfacet"]
open(sys.argv[1], "w").write("\n".join(out + ["endsolid box"]) + "\n")
PY
cat >"$mesh/mesh_bin.toml" <<'TOML'
[simulation]
time_step = 2.5e-6
end_time = 0.1

[drum]
enabled = false

[particles]
source = "fill"
count = 800

[fill]
shape = "box"
lower = [-0.013, 0.003, -0.013]
upper = [0.013, 0.038, 0.013]

[particle_wall]
rolling_friction = 0.05

[[wall]]
name = "bin"
type = "mesh"
file = "box.stl"
bridges = true
TOML
"$wetdem" run "$mesh/mesh_bin.toml" --threads 2 "${quiet[@]}" --set output.vtu_interval=0 \
  --out "$work/mesh_start" >"$work/mesh.log" 2>&1 || fail "mesh: the start failed"
continue_on_ranks mesh "$work/mesh_start" 0.1 2x1 3x2 4x1

# stopped on 3 ranks (SIGTERM to mpirun, which hands it to every rank), resumed on 2, then on 1
run=$work/stopped
rm -rf "$run" "$work/unstopped"
long=0.33
cp -r "$work/wet_drum/start" "$work/unstopped"
"$wetdem" run --resume "$work/unstopped" --threads 2 "${quiet[@]}" --set simulation.end_time=$long \
  >"$work/stop.log" 2>&1 || fail "stop: the run that never stops failed"
cp -r "$work/wet_drum/start" "$run"
"${mpi[@]}" -np 3 "$wetdem" run --resume "$run" --threads 1 "${quiet[@]}" \
  --set simulation.end_time=$long >>"$work/stop.log" 2>&1 &
launcher=$!
# (up to 2 min for the ranks to start: on a loaded machine 20 s were once too few, and the
# signal then came before the ranks had their handlers)
for _ in $(seq 1200); do
  grep -q "ranks (MPI)" "$run/wetdem.log" 2>/dev/null && break
  sleep 0.1
done
sleep 2
kill -TERM $launcher
code=0
wait $launcher || code=$?
grep -q "stopped by SIGTERM" "$run/wetdem.log" || fail "stop: the 3 ranks did not stop on SIGTERM (exit $code)"
"${mpi[@]}" -np 2 "$wetdem" run --resume "$run" --threads 1 "${quiet[@]}" \
  --set simulation.end_time=0.315 >>"$work/stop.log" 2>&1 || fail "stop: the resume on 2 ranks failed"
"$wetdem" run --resume "$run" --threads 2 "${quiet[@]}" --set simulation.end_time=$long \
  >>"$work/stop.log" 2>&1 || fail "stop: the resume on 1 rank failed"
[ "$(digest "$run")" = "$(digest "$work/unstopped")" ] ||
  fail "stop: stopped on 3 ranks, resumed on 2 and 1: $(digest "$run"), never stopped: $(digest "$work/unstopped")"
echo "check_ranks: stopped on 3 ranks (SIGTERM), resumed on 2, then 1 = never stopped, bit for bit"

# a rank killed (SIGKILL): the run ends; its last checkpoint resumes
run=$work/killed
rm -rf "$run"
cp -r "$work/wet_drum/start" "$run"
"${mpi[@]}" -np 2 "$wetdem" run --resume "$run" --threads 1 "${quiet[@]}" --set checkpoint.every=0.005 \
  --set simulation.end_time=$long >"$work/kill.log" 2>&1 &
launcher=$!
for _ in $(seq 300); do
  [ "$(ls "$run/checkpoints" | wc -l)" -ge 2 ] && break
  sleep 0.1
done
pkill -KILL -f "^$wetdem run --resume $run" || true
wait $launcher || true
"$wetdem" run --resume "$run" --threads 2 "${quiet[@]}" --set simulation.end_time=$long \
  >>"$work/kill.log" 2>&1 || fail "kill: the resume after SIGKILL failed"
[ "$(digest "$run")" = "$(digest "$work/unstopped")" ] || fail "kill: the resumed run differs"
echo "check_ranks: a rank killed (SIGKILL): its last checkpoint resumed = never stopped, bit for bit"

# a study whose points run on 2 ranks each (wetdem study --mpi 2) ends in the one-rank study's
# digests
study=$work/study
rm -rf "$study"
mkdir -p "$study"
cat >"$study/tiny.toml" <<'TOML'
[simulation]
end_time = 0.06
[particles]
count = 400
[drum]
diameter = 0.03
rotation_start = 0.02
[liquid]
total_volume = 2.6e-07
TOML
cat >"$study/study.toml" <<'TOML'
[study]
name = "tiny_ranks"
title = "two speeds"
case = "tiny.toml"
[[axis]]
name = "rpm"
key = "drum.rpm"
values = [25, 45]
TOML
"$wetdem" study "$study/study.toml" --out "$study/one" --threads 1 --no-figures --no-progress \
  >"$work/study.log" 2>&1 || fail "study: the one-rank study failed"
"$wetdem" study "$study/study.toml" --out "$study/two" --threads 1 --mpi 2 --no-figures \
  --no-progress >>"$work/study.log" 2>&1 || fail "study: the study on 2 ranks failed: $(tail -3 "$work/study.log")"
for point in rpm25 rpm45; do
  grep -q "2 ranks (MPI)" "$study/two/points/$point/wetdem.log" || fail "study: $point ran on one rank"
  [ "$(digest "$study/two/points/$point")" = "$(digest "$study/one/points/$point")" ] ||
    fail "study: $point on 2 ranks ends in $(digest "$study/two/points/$point"), on one in $(digest "$study/one/points/$point")"
done
echo "check_ranks: a study with --mpi 2: every point in the one-rank study's digest"

# not yet on several ranks: refused before any file is written
out=$work/refused
rm -rf "$out"
code=0
"${mpi[@]}" -np 2 "$wetdem" run "$here/cases/silo/silo_dry_D5d.toml" --out "$out" "${quiet[@]}" \
  >"$work/refused.log" 2>&1 || code=$?
grep -q "cannot run on 2 ranks yet: an outlet" "$work/refused.log" ||
  fail "refused: no message for the silo's outlet on 2 ranks: $(tail -3 "$work/refused.log")"
[ ! -e "$out/timeseries.csv" ] || fail "refused: files were written"
echo "check_ranks: the silo (an outlet) on 2 ranks is refused with a message (exit $code)"
echo "check_ranks: every run on several ranks ends in the bits of one rank"
