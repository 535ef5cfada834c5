#!/usr/bin/env bash
# Installs the dependencies, builds avdet and runs the main job: `avdet
# reproduce`, which generates the synthetic dataset, runs every baseline,
# scores them into Table I with bootstrap intervals beside the paper's
# figures, runs the volume heuristic and the SNR sweep, and links it all
# from out/reproduce/index.md.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
build/avdet reproduce --out out/reproduce
