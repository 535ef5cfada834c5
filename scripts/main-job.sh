#!/usr/bin/env bash
# Installs the dependencies, builds avdet and runs the main job on its
# default input: the demo dataset under tests/data/demo (Pascal VOC test
# layout with a handheld scene), scored per split of the published dataset.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
mkdir -p results/generated
build/avdet score --gt tests/data/demo/voc --pred tests/data/demo/pred.json \
  --splits results/splits/freiburg.json --format markdown --out results/generated/demo_score.md
build/avdet score --gt tests/data/demo/voc --pred tests/data/demo/pred.json \
  --splits results/splits/freiburg.json
