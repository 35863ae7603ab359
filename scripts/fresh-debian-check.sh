#!/usr/bin/env bash
# Proves the README's test command on a machine where nothing is installed:
# a minimal Debian 12 root (debootstrap, cached in $ROOT), a fresh clone of
# this repository's HEAD inside it, ../shared/data bind-mounted read-only,
# then scripts/test.sh run in a chroot with timings. Needs root and network
# access to the Debian mirror.
#   scripts/fresh-debian-check.sh [ROOT=/work/fresh-root]
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
ROOT=${1:-/work/fresh-root}
[[ $(id -u) -eq 0 ]] || { echo "needs root (debootstrap, chroot, mount)" >&2; exit 1; }
if [[ ! -x "$ROOT/usr/bin/apt-get" ]]; then
  command -v debootstrap >/dev/null || apt-get install -y -qq debootstrap
  debootstrap --variant=minbase --include=ca-certificates,git bookworm "$ROOT" http://deb.debian.org/debian
fi
cleanup() { for m in work/shared proc dev sys; do umount -l "$ROOT/$m" 2>/dev/null || true; done; }
trap cleanup EXIT
mkdir -p "$ROOT/work/shared" "$ROOT/proc" "$ROOT/dev" "$ROOT/sys"
mount -t proc proc "$ROOT/proc"
mount --rbind /dev "$ROOT/dev"
mount --rbind /sys "$ROOT/sys"
mount --bind -o ro "$repo/../shared" "$ROOT/work/shared"
cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
rm -rf "$ROOT/work/main"
chroot "$ROOT" bash -c "command -v git >/dev/null || (apt-get update -qq && apt-get install -y -qq git >/dev/null)"
git clone -q "$repo" "$ROOT/work/main"
chroot "$ROOT" env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root bash -c '
  cd /work/main
  t0=$(date +%s); scripts/setup.sh --deps; t1=$(date +%s)
  scripts/setup.sh; t2=$(date +%s)
  scripts/test.sh 2>&1 | tail -25; rc=${PIPESTATUS[0]}; t3=$(date +%s)
  echo "fresh-debian-check: install $((t1-t0)) s, build $((t2-t1)) s, tests $((t3-t2)) s, exit $rc"
  exit $rc'
