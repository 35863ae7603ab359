#!/usr/bin/env bash
# map_edit_session.sh FACET MAP SCRATCH [RECORDING CALIBRATION]: an
# operator's session on a copy of MAP through the command line — rename, tag,
# notes, flag features, undo and redo across runs, the history, the integrity
# check, the errors a user can make, and (with the 7-Scenes recording) adding
# a local model from two frames, which then recognises a query beside them —
# each step checked. Prints "session ok" at the end.
set -u
facet=$1 src=$2 dir=$3 rec=${4:-} calib=${5:-}
mkdir -p "$dir"
map=$dir/session.facetmap
rm -f "$map" "$map-wal" "$map-shm"
cp "$src" "$map"
fail() { echo "FAIL: $*"; exit 1; }
# expect CODE REGEX CMD...: runs CMD, checks its exit code and output.
expect() {
  local code=$1 regex=$2
  shift 2
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  echo "\$ ${*#$facet }"
  echo "$out" | head -12
  [[ $rc -eq $code ]] || fail "exit code $rc, expected $code"
  grep -qE -- "$regex" <<<"$out" || fail "output does not match /$regex/"
}

expect 0 'edit #1 \(rename, 20[0-9-]+T[0-9:]+Z\): renamed local model 3 from "frame-000127" to "Kitchen counter"' \
  "$facet" map edit "$map" rename 3 "Kitchen counter"
expect 0 'tagged local model 3 with counter, window' "$facet" map edit "$map" tag 3 counter window
expect 0 'ignored 2 surfaces of local model 3' "$facet" map edit "$map" ignore 3 surface 0 2
expect 0 'labelled surface 1 of local model 3 "kettle"' "$facet" map edit "$map" label 3 surface 1 kettle
expect 0 'set the notes of local model 3' "$facet" map edit "$map" notes 3 "Kettle moves daily"
expect 0 '3 +Kitchen counter +[0-9]+ +[0-9]+ +1 +2  20[0-9-]+T[0-9:]+Z +\[counter, window\] Kettle moves daily' \
  "$facet" map show "$map"
expect 0 '^  0 .* ign' "$facet" map show "$map" 3 --features
expect 0 'undid #5 \(notes' "$facet" map undo "$map"
expect 0 'undid #4 \(flag' "$facet" map undo "$map"
expect 0 '#5 .*notes .*\(undone\)' "$facet" map history "$map"
expect 0 'redid #4 \(flag' "$facet" map redo "$map"
# A new edit drops the redo stack.
expect 0 'edit #6 \(rename' "$facet" map edit "$map" rename 4 "Sink"
expect 3 'nothing to redo' "$facet" map redo "$map"
expect 0 'ok \(schema version 1, 15 local models' "$facet" map check "$map"

# Mistakes: each one line naming what is wrong, exit 3, nothing changed.
expect 3 'local model 99: is not in the map \(its ids: 0, 1, 2' "$facet" map edit "$map" rename 99 x
expect 3 'surface 40 is out of range \(it has 40 surfaces, 0..39\)' "$facet" map edit "$map" ignore 3 surface 40
expect 3 'has no tag "office" \(its tags: counter, window\)' "$facet" map edit "$map" untag 3 office
expect 2 'kind: .*not in' "$facet" map edit "$map" ignore 3 plane 1
expect 0 'ok \(schema version 1' "$facet" map check "$map"

# A new local model from two images of one viewpoint (frames 700 and 702),
# fused; a query right beside them is then recognised as that place.
if [[ -n $rec ]]; then
  expect 0 'added local model 15 "counter left" \([0-9]+ surfaces, [0-9]+ lines\)' \
    "$facet" map edit "$map" add "$rec" --frames 700,702 --name "counter left" --calibration "$calib"
  expect 0 'recognised: local model counter left' "$facet" localize --map "$map" "$rec" --frames 701:702 --calibration "$calib"
  expect 0 'undid #[0-9]+ \(add' "$facet" map undo "$map"
  expect 0 'ok \(schema version 1, 15 local models' "$facet" map check "$map"
fi

# A read-only copy opens and shows, but refuses edits and stays as it was.
ro=$dir/readonly.facetmap
rm -f "$ro"
cp "$map" "$ro"
chmod 0444 "$ro"
sum=$(sha256sum <"$ro")
expect 0 'Kitchen counter' "$facet" map show "$ro"
expect 3 'read-only' "$facet" map edit "$ro" rename 3 x
[[ $(sha256sum <"$ro") == "$sum" ]] || fail "the read-only map changed"
[[ ! -e $ro-wal && ! -e $ro-shm ]] || fail "opening read-only left files next to the map"
chmod 0644 "$ro"

# Not a map database.
echo "not a map" >"$dir/text.facetmap"
expect 3 'text.facetmap: .*not a' "$facet" map edit "$dir/text.facetmap" rename 0 x
echo "session ok"
