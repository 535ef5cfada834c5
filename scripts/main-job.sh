#!/usr/bin/env bash
# Installs the dependencies, builds avdet and runs the main job: `avdet
# reproduce`, which generates the synthetic dataset, trains the reference
# models beside every baseline, scores them into Tables I and II with
# bootstrap intervals beside the paper's figures, runs the volume heuristic
# and the SNR sweep with the models' AP@0.1, and links it all from
# out/reproduce/index.md (10 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/build-env.sh
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
build/avdet reproduce --out out/reproduce
