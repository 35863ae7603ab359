#!/usr/bin/env bash
# The main job: set up and build Facet, generate the embedded demo data (a
# small synthetic building with ground truth, cached in out/synth-small until
# the facet binary changes), build its map and run place recognition on it
# (and on 7-Scenes when ../shared/data is present), describe and render it;
# then do the same on a real recording when one is given.
#   scripts/run.sh [RECORDING]
# Writes out/synth-small/ (contact_sheet.png, manifest.json, map/, queries/),
# out/render-synth.png, out/render.png, and the per-frame features (planes,
# outlines, 3-D lines: JSON + overlay PNG) in out/features-synth/ and
# out/features/, the demo map out/synth-small.facetmap (and as glTF 2.0 and
# JSON: out/synth-small.glb, out/synth-small.json), the recognition benchmark
# in out/eval-recognition/ and the descriptor benchmark in out/eval-descriptors/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
facet=build/app/facet
mkdir -p out
demo=out/synth-small
if [[ ! -f $demo/manifest.json || $facet -nt $demo/manifest.json ]]; then
  $facet synth bench --out $demo --size small --seed 1
else
  echo "run: $demo is up to date (delete it to regenerate)"
fi
echo "run: contact sheet of map and query frames: $demo/contact_sheet.png"
$facet info $demo/map --stride 4
$facet render $demo/map --frame 1 --out out/render-synth.png
$facet features $demo/map --frames 0:4 --out out/features-synth

seven=../shared/data/7scenes-redkitchen-seq01
[[ -e $seven ]] || seven=none

# The main job: place recognition on the demo building (a map of its places,
# every query of the four subsets and the unknown places) and, when the
# shared data is there, the 7-Scenes protocol. Prints the tables.
$facet map build $demo/map --out out/synth-small.facetmap
$facet map check out/synth-small.facetmap
$facet localize --map out/synth-small.facetmap $demo/queries/unchanged --frames 0:1 --top 3 --gltf out/localize-synth.glb
$facet map export out/synth-small.facetmap --gltf out/synth-small.glb --json out/synth-small.json --cloud source
$facet eval recognition --synthetic $demo --seven-scenes $seven --out out/eval-recognition
echo "run: recognition tables, per-query CSVs and trade-off curves (SVG) in out/eval-recognition/"

# The descriptor benchmark: on the demo building, and on 7-Scenes when the
# shared data is there (the same 7-Scenes take the protocol uses).
$facet eval descriptors --synthetic $demo --seven-scenes $seven --out out/eval-descriptors |
  grep -E '^## |^Best colour' || true
echo "run: descriptor tables, ROC plots and pictures of the hardest pairs in out/eval-descriptors/"

rec=${1:-../shared/data/7scenes-redkitchen-seq01}
if [[ ! -e "$rec" ]]; then
  echo "run: no real recording at $rec (pass one: scripts/run.sh DIR); done with the synthetic data"
  exit 0
fi
extra=()
if $facet info "$rec" --no-scan --json | grep -q '"format": "7scenes"'; then
  extra=(--calibration assets/calibration/7scenes-kinect.json)
fi
$facet info "$rec" "${extra[@]}"
$facet render "$rec" "${extra[@]}" --frame 0 --out out/render.png
$facet features "$rec" "${extra[@]}" --frames 0:10 --out out/features
echo "run: wrote out/render-synth.png, out/render.png, out/features-synth/ and out/features/ (open the PNGs)"
