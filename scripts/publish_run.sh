#!/usr/bin/env bash
# Copies one finished run directory into the docs, compacted: what a report cites (summary.json,
# run.json, the case and the log, the time series and wall loads, the analysis' tables and its
# liquid, flow-speed and angle figures), without the frames, snapshots and checkpoints; the CSV
# files gzipped (-n: the same bytes for the same file).
#   bash scripts/publish_run.sh RUN_DIR docs/validation/mixer/drum_lifters_wet
set -euo pipefail
src=$1
dest=$2
[ -f "$src/summary.json" ] || { echo "publish_run: $src has no summary.json (not analysed)" >&2; exit 1; }
rm -rf "$dest"
mkdir -p "$dest/analysis/figures"
for f in case.toml run.json summary.json wetdem.log; do
  [ -f "$src/$f" ] && cp "$src/$f" "$dest/"
done
for f in timeseries walls outflow; do
  [ -f "$src/$f.csv" ] && gzip -nc "$src/$f.csv" > "$dest/$f.csv.gz"
done
for f in "$src"/analysis/*.csv; do
  [ -f "$f" ] && gzip -nc "$f" > "$dest/analysis/$(basename "$f").gz"
done
for f in angle_of_repose flow_speed liquid; do
  [ -f "$src/analysis/figures/$f.png" ] && cp "$src/analysis/figures/$f.png" "$dest/analysis/figures/"
done
du -sh "$dest"
