#!/usr/bin/env bash
# The main job: set up and build Facet, then describe and render a recording.
#   scripts/run.sh [RECORDING]     default: the 7-Scenes take in ../shared/data
# Writes out/render.png.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
rec=${1:-../shared/data/7scenes-redkitchen-seq01}
if [[ ! -e "$rec" ]]; then
  echo "run: no recording at $rec; pass one: scripts/run.sh DIR (TUM, 7-Scenes, ICL-NUIM or a depth image)" >&2
  exit 2
fi
extra=()
[[ "$(build/app/facet info "$rec" --no-scan --json | grep -c '"format": "7scenes"')" == 1 ]] &&
  extra=(--calibration assets/calibration/7scenes-kinect.json)
mkdir -p out
build/app/facet info "$rec" "${extra[@]}"
build/app/facet render "$rec" "${extra[@]}" --frame 0 --out out/render.png
echo "run: wrote out/render.png"
