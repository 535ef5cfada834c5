#!/usr/bin/env bash
# Builds the Python package's wheel offline (pip wheel, Debian's setuptools,
# the extension from the configured build tree BUILD_DIR), installs it into a
# fresh virtual environment that sees Debian's numpy, and scores a sample
# there, from outside the source tree. Usage:
#   scripts/check-python-wheel.sh BUILD_DIR PYTHON
# Writes nothing in the source tree; removes its temporary folder on exit.
set -euo pipefail
build=$(cd "$1" && pwd)
python=$2
root="$(cd "$(dirname "$0")/.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tree_state() { find "$root/python" -newer "$tmp" -print 2>/dev/null | sort; }
AVDET_CMAKE_BUILD_DIR="$build" AVDET_PYTHON_BUILD_BASE="$tmp/setuptools" \
  "$python" -m pip wheel --no-build-isolation --no-index --no-deps -q -w "$tmp/dist" "$root/python" \
  > "$tmp/wheel.log" 2>&1 || { tail -n 30 "$tmp/wheel.log"; exit 1; }
"$python" -m venv --system-site-packages "$tmp/venv"
"$tmp/venv/bin/pip" install --no-index --no-deps -q "$tmp/dist"/avdet-*.whl
cd "$tmp"
"$tmp/venv/bin/python" - "$root/tests/data/samples/gt_coco.json" "$root/tests/data/samples/pred.json" <<'PY'
import sys
import avdet
assert avdet.__file__.startswith(sys.prefix), avdet.__file__
r = avdet.score(sys.argv[1], sys.argv[2])
print("installed wheel:", avdet.__file__, "AP@0.1 =", r["full"]["AP@0.1"])
PY
written=$(tree_state)
if [ -n "$written" ]; then
  echo "the wheel build wrote into the source tree:"; echo "$written"; exit 1
fi
