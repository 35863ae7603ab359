#!/usr/bin/env bash
# expect.sh CODE REGEX [--needs PATH] -- COMMAND...
# Runs COMMAND and checks its exit code is CODE and that its stderr+stdout
# match the extended regex REGEX. With --needs PATH, exits 77 (ctest SKIP)
# when PATH does not exist, saying so.
set -u
code=$1 regex=$2
shift 2
if [[ "${1:-}" == "--needs" ]]; then
  if [[ ! -e "$2" ]]; then echo "SKIP: $2 is absent"; exit 77; fi
  shift 2
fi
[[ "${1:-}" == "--" ]] && shift
out=$("$@" 2>&1)
rc=$?
echo "$out" | head -40
if [[ $rc -ne $code ]]; then echo "FAIL: exit code $rc, expected $code"; exit 1; fi
if ! grep -qE -- "$regex" <<<"$out"; then echo "FAIL: output does not match /$regex/"; exit 1; fi
echo "ok: exit $rc, output matches /$regex/"
