#!/usr/bin/env bash
# Copies the finished points of a study directory into docs/validation/<study>/, compacted, with
# the study's table and figures: what the validation report (docs/validation.md) cites.
#   bash scripts/publish_study.sh cases/studies/capillary.toml /work/studies/capillary
# Failed points come too (their failed.txt and wetdem.log say why); unfinished points are left
# out (they stay resumable where they run); run it again as more points finish. Needs a built
# wetdem (build/bin/wetdem or WETDEM=...).
set -euo pipefail
study_file=$1
source_dir=$2
wetdem=${WETDEM:-build/bin/wetdem}
name=$(basename "$study_file" .toml)
target=docs/validation/$name
mkdir -p "$target/points"
for point in "$source_dir"/points/*/; do
  point=${point%/}
  mark=summary.json
  [ -f "$point/$mark" ] || mark=failed.txt
  [ -f "$point/$mark" ] || continue
  dest=$target/points/$(basename "$point")
  [ -f "$dest/$mark" ] && cmp -s "$point/$mark" "$dest/$mark" && continue
  rm -rf "$dest"
  mkdir -p "$dest"
  # everything but what compaction drops anyway (frames, snapshots, checkpoints)
  tar -C "$point" --exclude=frames.bin --exclude=snapshots --exclude=checkpoints \
    --exclude='*.pvd' -cf - . | tar -C "$dest" -xf -
done
"$wetdem" study "$study_file" --out "$target" --table --no-figures
"$wetdem" study --compact "$target"
"$wetdem" study "$study_file" --out "$target" --table
rm -rf "$target/logs" "$target/figures/figures.log" "$target/figures/study_figures.py"
du -sh "$target"
