#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/) in build-fuzz with clang and runs
# each for SECONDS_PER_TARGET seconds (default 20) on a copy of its seed
# corpus, so the source tree is never written. Prints one line per target and
# exits non-zero if any target crashed (the input that did it is kept in
# build-fuzz/fuzz-work/<target>/artifacts/; reproduce with
# build-fuzz/tests/fuzz_<target> <that file>).
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET]     FUZZ_TARGETS="tum_list image" to run a subset
set -euo pipefail

secs=${1:-20}
if ! [[ $secs =~ ^[0-9]+$ ]] || [ "$secs" -lt 1 ]; then
  echo "usage: $0 [SECONDS_PER_TARGET]  (a positive whole number, default 20)" >&2
  exit 2
fi
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$root/build-fuzz
targets=(${FUZZ_TARGETS:-tum_list tum_trajectory pose_matrix intrinsics_matrix redwood_log open3d_json calibration_json image descriptor_name map_file map_json studio_script studio_layout})

for tool in clang clang++ cmake; do
  command -v "$tool" >/dev/null || { echo "fuzz.sh: $tool not found (apt-get install clang cmake)" >&2; exit 4; }
done

# Configure once (re-running cmake on an existing build is incremental too).
mkdir -p "$build"
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DFACET_FUZZ=ON -DFACET_BUILD_GUI=OFF -DFACET_BENCH=OFF -DBUILD_TESTING=ON >"$build/fuzz-configure.log" 2>&1 ||
    { cat "$build/fuzz-configure.log" >&2; exit 1; }
fi
build_targets=()
for t in "${targets[@]}"; do build_targets+=("fuzz_$t"); done
cmake --build "$build" -j2 --target "${build_targets[@]}" >"$build/fuzz-build.log" 2>&1 ||
  { tail -40 "$build/fuzz-build.log" >&2; echo "fuzz.sh: build failed (log: $build/fuzz-build.log)" >&2; exit 1; }

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=0
for t in "${targets[@]}"; do
  exe=$build/tests/fuzz_$t
  seeds=$root/tests/fuzz/corpus/$t
  work=$build/fuzz-work/$t
  mkdir -p "$work/corpus" "$work/artifacts"
  # The working corpus keeps what earlier runs found; new seeds are added.
  if [ -d "$seeds" ]; then cp -n "$seeds"/* "$work/corpus/" 2>/dev/null || true; fi
  before=$(find "$work/artifacts" -type f | wc -l)
  set +e
  "$exe" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" "$work/corpus" >"$work/log.txt" 2>&1
  rc=$?
  set -e
  after=$(find "$work/artifacts" -type f | wc -l)
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log.txt" | grep -o '[0-9]*$' || true)
  corpus=$(find "$work/corpus" -type f | wc -l)
  if [ "$rc" -ne 0 ] || [ "$after" -gt "$before" ]; then
    failed=1
    reason=$(grep -m1 -E 'ERROR: (AddressSanitizer|libFuzzer|LeakSanitizer)|runtime error|deadly signal|out-of-memory|timeout' "$work/log.txt" || echo "exit code $rc")
    printf '%-18s CRASH  execs=%-9s %s (log: %s)\n' "$t" "${execs:-?}" "$reason" "$work/log.txt"
  else
    printf '%-18s ok     execs=%-9s corpus=%s\n' "$t" "${execs:-?}" "$corpus"
  fi
done
exit $failed
