#!/usr/bin/env bash
# The test command: set up and build Facet (Release, build/), then run the
# whole test suite with ctest. Needs no TTY; GL tests render through EGL.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir "${BUILD_DIR:-build}" --output-on-failure -j "$(nproc)" --timeout 600
