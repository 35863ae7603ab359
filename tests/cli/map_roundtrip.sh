#!/usr/bin/env bash
# map_roundtrip.sh FACET MAP SCRATCH: `facet eval recognition` gives the same
# results from the map as built by the protocol and from MAP (a map database
# built by `facet map build` with the protocol's frames) after a JSON export
# and import. Prints "round trip ok".
set -u
facet=$1 map=$2 dir=$3
mkdir -p "$dir"
rm -rf "$dir/built" "$dir/roundtrip" "$dir/rt.facetmap"
fail() { echo "FAIL: $*"; exit 1; }
"$facet" map export "$map" --json "$dir/rt.json" || fail "export"
"$facet" map import "$dir/rt.json" --out "$dir/rt.facetmap" || fail "import"
"$facet" map check "$dir/rt.facetmap" || fail "check"
"$facet" eval recognition --synthetic none --out "$dir/built" >/dev/null || fail "eval (built map)"
"$facet" eval recognition --synthetic none --map "$dir/rt.facetmap" --out "$dir/roundtrip" | head -8 || fail "eval (round trip)"
# Every column but the timings (the last two) must agree, query by query.
a=$(cut -d, -f1-15 "$dir/built/7scenes_queries.csv")
b=$(cut -d, -f1-15 "$dir/roundtrip/7scenes_queries.csv")
[[ $(wc -l <<<"$a") -eq 101 ]] || fail "expected 100 queries"
if [[ "$a" != "$b" ]]; then diff <(echo "$a") <(echo "$b") | head; fail "results differ"; fi
echo "round trip ok: 100 queries, same answers, scores and poses"
