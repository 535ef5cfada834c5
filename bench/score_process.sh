#!/usr/bin/env bash
# Times the whole `avdet score` process (start-up, reading, scoring, report)
# on a generated case of 50,000 images, 100,000 ground-truth boxes and
# 200,000 predictions at IoU 0.1, 0.2, 0.3, and records wall time and peak
# memory (max RSS) of each run. Usage: bench/score_process.sh [BUILD_DIR] [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-7}
case_dir=${TMPDIR:-/tmp}/avdet_score_process_case
[ -f "$case_dir/pred.json" ] || "$build/bench/make_large_case" "$case_dir" 50000 100000 200000
# Warm the page cache: the figures are for files already on this machine.
cat "$case_dir/gt.json" "$case_dir/pred.json" > /dev/null
walls=(); rss=()
for i in $(seq "$runs"); do
  out=$( { /usr/bin/time -f "%e %M" "$build/avdet" score --gt "$case_dir/gt.json" \
           --pred "$case_dir/pred.json" > /dev/null; } 2>&1 | tail -n 1)
  walls+=("${out% *}"); rss+=("${out#* }")
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
wall=$(median "${walls[@]}"); mem=$(median "${rss[@]}")
echo "avdet score, 50000 images / 100000 gt / 200000 predictions, ${runs} runs:"
echo "  wall time: median ${wall} s (runs: ${walls[*]})"
echo "  max RSS:   median $((mem / 1024)) MB (runs KB: ${rss[*]})"
mkdir -p results/bench
cat > results/bench/score_process.json <<JSON
{
  "case": {"images": 50000, "gt_boxes": 100000, "predictions": 200000,
           "gt_bytes": $(stat -c %s "$case_dir/gt.json"), "pred_bytes": $(stat -c %s "$case_dir/pred.json")},
  "command": "avdet score --gt gt.json --pred pred.json (coco, IoU 0.1,0.2,0.3, table output)",
  "runs": ${runs},
  "wall_seconds_median": ${wall},
  "max_rss_kb_median": ${mem},
  "wall_seconds": [$(IFS=,; echo "${walls[*]}")],
  "max_rss_kb": [$(IFS=,; echo "${rss[*]}")],
  "machine": "$(nproc) cores, $(awk '/MemTotal/ {printf "%d MB", $2/1024}' /proc/meminfo)"
}
JSON
