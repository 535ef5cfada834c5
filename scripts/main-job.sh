#!/usr/bin/env bash
# Installs the dependencies, builds avdet and runs the main job on its
# default input: the synthetic demo dataset (3 scenes of 1 minute, one
# handheld) is generated into out/demo, and the shipped demo predictions
# (tests/data/demo) are scored per split of the published dataset.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
rm -rf out/demo
build/avdet synth --out out/demo
echo "contact sheet: out/demo/contact_sheet.png"
mkdir -p results/generated
build/avdet score --gt tests/data/demo/voc --pred tests/data/demo/pred.json \
  --splits results/splits/freiburg.json --format markdown --out results/generated/demo_score.md
build/avdet score --gt tests/data/demo/voc --pred tests/data/demo/pred.json \
  --splits results/splits/freiburg.json
