#!/usr/bin/env bash
# Installs a configured and built avdet into a temporary prefix, then builds
# tests/install (a project that calls find_package(avdet) and links
# avdet::avdet) against it and runs it on a sample. Usage:
#   scripts/check-install.sh BUILD_DIR
# Removes its temporary folder on exit, whatever happens.
set -euo pipefail
build=$1
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cmake -S "$root/tests/install" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release \
  > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" > "$tmp/build.log" 2>&1 || { tail -n 30 "$tmp/build.log"; exit 1; }
"$tmp/consumer/consumer" "$root/tests/data/samples/gt_coco.json" "$root/tests/data/samples/pred.json"
# The installed program finds its media module.
"$tmp/prefix/bin/avdet" synth --help > /dev/null
