#!/usr/bin/env bash
# Builds wetdem for 64-bit Arm (aarch64) on a Debian 12 x86-64 machine and checks, under
# qemu-user, that its NEON and SVE vector kernels give the same bits as its portable kernels, and both
# the same bits as this machine's build, without an Arm machine. Installs the cross compiler,
# qemu-user and the arm64 packages of the dependencies (Debian multiarch), as root or with sudo.
#   bash scripts/check_arm64.sh [BUILD_DIR]
# BUILD_DIR (default build-arm64) gets the cross build; the native build (build/bin/wetdem, the
# README's) makes the start states. The SVE targets of a fixed vector length run on qemu's
# processor with that length (sve_256: QEMU_CPU=max,sve256=on; sve2_128: max,sve128=on), the
# others on its default one. qemu runs the double-precision code some 500 times slower
# than the processor, so the test suite's vector-target tests (hours there) are not run: instead
# four small scenes are brought to a state with many contacts and bridges natively, written as
# checkpoints, and continued for 2000 steps under qemu on each Arm target and natively; the final
# checkpoints are compared byte for byte.
#   wet drum, rolling resistance between the beads and with the walls
#   wet drum, lubrication
#   dry drum
#   hopper: a cone, an orifice plate and a box, wet, rolling resistance with the walls
#     (cases/validation/hopper_walls.toml)
#   wet drum of two species that differ in size, restitution, friction and contact angle (each
#     contact's numbers by its pair type: the kernels' table lookup)
# Exits non-zero on the first difference. About two minutes here, most of it the cross build.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-arm64}
native=build/bin/wetdem
[ -x "$native" ] || { echo "check_arm64: build the native wetdem first (README)" >&2; exit 2; }
bash scripts/setup.sh --arm64
cmake -S . -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE=cmake/aarch64-linux-gnu.cmake \
  -DWETDEM_BENCH=OFF -DWETDEM_PYTHON=OFF -DWETDEM_TESTS=OFF -DWETDEM_MPI=OFF
cmake --build "$build" --target wetdem
export QEMU_LD_PREFIX=/usr/aarch64-linux-gnu
arm="qemu-aarch64 $build/bin/wetdem"
cpu_of() {  # the qemu processor that has the target
  case $1 in
    sve_256) echo max,sve256=on ;;
    sve2_128) echo max,sve128=on ;;
    *) echo max ;;
  esac
}
targets=""
for cpu in max max,sve256=on max,sve128=on; do
  for t in $(QEMU_CPU=$cpu $arm info cases/wet_case4.toml |
    sed -n 's/^vector targets *\([^(]*\)(.*/\1/p' | tr -d ' ' | tr ',' ' '); do
    case " $targets " in *" $t "*) ;; *) targets="$targets $t" ;; esac
  done
done
for t in sve_256 sve2_128; do
  case " $targets " in *" $t "*) ;; *) echo "check_arm64: no $t target in the build" >&2; exit 1 ;; esac
done
echo "check_arm64: Arm targets here:$targets"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
drum=(--set particles.count=400 --set drum.diameter=0.03 --set liquid.total_volume=2.6e-07
  --set drum.rotation_start=0.1)
steps=2000
dt=2.5e-6
quiet=(--threads 1 --no-progress --no-analyze --set checkpoint.interval=1e9)
failed() {
  echo "check_arm64: $1: a run failed:" >&2
  tail -5 "$work/$1.log" >&2
  exit 1
}
scene() {  # name, the time to settle [s], then the case arguments
  local name=$1 settle=$2
  shift 2
  local end
  end=$(awk -v s="$settle" -v n="$steps" -v dt="$dt" 'BEGIN { printf "%.9f", s + n * dt }')
  "$native" run "$@" --out "$work/$name/start" "${quiet[@]}" --set output.vtu_interval=1.0 \
    --set simulation.end_time="$settle" >"$work/$name.log" 2>&1 || failed "$name"
  local tail
  tail=$(tail -1 "$work/$name/start/timeseries.csv" | cut -d, -f3,5,13)
  echo "check_arm64: $name at t = $settle s: contacts, wall contacts, bridges = $tail"
  local reference=""
  for where in native $targets; do
    cp -r "$work/$name/start" "$work/$name/$where"
    if [ "$where" = native ]; then
      "$native" run --resume "$work/$name/$where" "${quiet[@]}" --set simulation.end_time="$end" \
        >>"$work/$name.log" 2>&1 || failed "$name"
    else
      QEMU_CPU=$(cpu_of "$where") WETDEM_SIMD=$where $arm run --resume "$work/$name/$where" "${quiet[@]}" \
        --set simulation.end_time="$end" >>"$work/$name.log" 2>&1 || failed "$name"
    fi
    local last
    last=$(ls "$work/$name/$where/checkpoints/" | sort | tail -1)
    local file=$work/$name/$where/checkpoints/$last
    if [ -z "$reference" ]; then
      reference=$file
    elif cmp -s "$reference" "$file"; then
      echo "check_arm64: $name: $where after $steps steps = native x86-64, bit for bit"
    else
      echo "check_arm64: $name: $where DIFFERS from native x86-64 after $steps steps" >&2
      exit 1
    fi
  done
}
scene wet_rolling 0.15 "${drum[@]}" --set particle_particle.rolling_friction=0.1 \
  --set particle_wall.rolling_friction=0.1
scene wet_lubrication 0.15 "${drum[@]}" --set liquid.lubrication=true --set liquid.viscosity=1e-3
scene dry 0.15 "${drum[@]}" --set liquid.enabled=false
scene hopper 0.25 cases/validation/hopper_walls.toml
cat >"$work/two_species.toml" <<'EOF'
[liquid]
enabled = true

[[species]]
name = "large"
radius = 1.25e-3
restitution = 0.9
friction_static = 0.2
friction_dynamic = 0.2
rolling_friction = 0.05
contact_angle = 20.0
fraction = 0.5

[[species]]
name = "small"
radius = 1.0e-3
restitution = 0.6
friction_static = 0.5
friction_dynamic = 0.4
contact_angle = 70.0
fraction = 0.5
EOF
scene two_species 0.15 "$work/two_species.toml" "${drum[@]}"
echo "check_arm64: every Arm target gives the native bits in every scene"
