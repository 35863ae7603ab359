#!/usr/bin/env bash
# Builds the CPU tests with AddressSanitizer + UndefinedBehaviorSanitizer in
# build-asan/ and runs them (ctest label "cpu").
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --deps
if [[ ! -f build-asan/CMakeCache.txt ]]; then
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFACET_SANITIZE=ON \
    -DFACET_BUILD_GUI=OFF -DFACET_BENCH=OFF >/dev/null
fi
# Hide the per-file progress lines; keep warnings and errors.
set +e
cmake --build build-asan -j "$(nproc)" 2>&1 | grep -vE '^\[ *[0-9]+%\] (Building|Linking)|Scanning|Consolidate|^\[ *[0-9]+%\] Built target'
rc=${PIPESTATUS[0]}
set -e
[[ $rc -eq 0 ]] || { echo "build failed (exit $rc)" >&2; exit 1; }
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -L cpu --output-on-failure -j "$(nproc)" --timeout 900
