#!/usr/bin/env bash
# Runs every baseline on a synthetic dataset and prints AP@0.1/0.2/0.3 and CD
# per split (static scenes, handheld scenes, all) as a Markdown table.
# Usage: scripts/baselines-table.sh DATASET_DIR [BUILD_DIR]
set -euo pipefail
ds=$1
build=${2:-build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/splits.json" <<JSON
{"splits": {"full": ["*"], "static": ["street[0-9][0-9]"], "dynamic": ["*handheld*"]}}
JSON
det="$ds/test/vehicle_detections.json"
run() {  # label, baseline, options...
  local label=$1 name=$2; shift 2
  "$build/avdet" baseline "$name" --dataset "$ds" --out "$work/pred.json" --threads 2 --quiet "$@" > /dev/null
  "$build/avdet" score --gt "$ds/test" --pred "$work/pred.json" --splits "$work/splits.json" --cd-min-score 0 \
    --format csv > "$work/score.csv"
  awk -F, -v label="$label" 'NR > 1 {
      printf "| %s | %s | %.4f | %.4f | %.4f | %.2f |\n", label, $2, $6, $11, $16, $21 }' "$work/score.csv"
}
echo "| baseline | split | AP@0.1 | AP@0.2 | AP@0.3 | CD (px) |"
echo "|---|---|---|---|---|---|"
run "framediff" framediff
run "flow (DIS medium)" flow
run "flow (DIS ultrafast)" flow --flow-backend dis-ultrafast
run "flow (Farneback)" flow --flow-backend farneback
run "flow (TV-L1)" flow --flow-backend tvl1
run "flow + camera motion" flow --camera-motion
run "detector (ideal, every vehicle)" detector --detections "$det"
run "detector + flow" detector+flow --detections "$det"
run "detector + flow + camera motion" detector+flow --detections "$det" --camera-motion
