#!/usr/bin/env bash
# Installs the Debian 12 packages Facet needs (only the missing ones), then
# configures and builds Facet (Release) in build/. Idempotent: with everything
# installed and built it only runs an incremental build.
#
#   scripts/setup.sh            install what is missing, configure, build
#   scripts/setup.sh --deps     install what is missing, nothing else
#
# Also installs the pinned Khronos glTF validator (npm) into BUILD_DIR/npm
# when npm is present.
#
# Environment: BUILD_DIR (default build), JOBS (default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."

missing=()
while read -r pkg; do
  [[ -z "$pkg" || "$pkg" == \#* ]] && continue
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done < scripts/packages.txt

if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} missing Debian packages: ${missing[*]}"
  if [[ $(id -u) -eq 0 ]]; then
    SUDO=()
  elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    SUDO=(sudo)
  else
    echo "setup: not root and no password-less sudo. Install the packages yourself, then re-run:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${SUDO[@]}" apt-get update -qq
  "${SUDO[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  echo "setup: packages installed"
fi

[[ "${1:-}" == "--deps" ]] && exit 0

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

# The Khronos glTF validator (npm package, pinned) for gltf_export_test, into
# BUILD_DIR/npm. Optional: without npm, or offline, the test skips its
# validator part, so a failure here only prints a line.
GLTF_VALIDATOR_VERSION=2.0.0-dev.3.10
if command -v npm >/dev/null; then
  if ! grep -qs "\"version\": \"$GLTF_VALIDATOR_VERSION\"" "$BUILD_DIR/npm/node_modules/gltf-validator/package.json"; then
    mkdir -p "$BUILD_DIR/npm"
    if timeout 300 npm install --no-audit --no-fund --silent --prefix "$BUILD_DIR/npm" \
        "gltf-validator@$GLTF_VALIDATOR_VERSION" >"$BUILD_DIR/npm/install.log" 2>&1; then
      echo "setup: gltf-validator $GLTF_VALIDATOR_VERSION installed in $BUILD_DIR/npm"
    else
      echo "setup: could not install gltf-validator (offline?), see $BUILD_DIR/npm/install.log; the glTF validator test will skip"
    fi
  fi
else
  echo "setup: npm not found; the glTF validator test will skip"
fi
if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
# Hide the per-file progress lines; keep warnings and errors.
set +e
cmake --build "$BUILD_DIR" -j "$JOBS" 2>&1 | grep -vE '^\[ *[0-9]+%\] (Building|Linking)|Scanning|Consolidate|^\[ *[0-9]+%\] Built target'
rc=${PIPESTATUS[0]}
set -e
[[ $rc -eq 0 ]] || { echo "build failed (exit $rc)" >&2; exit 1; }
