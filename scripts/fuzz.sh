#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, with ASan and UBSan) in build-fuzz/
# and runs each for SECONDS (default 60), two at a time, on a corpus seeded
# from tests/data/. Usage: scripts/fuzz.sh [SECONDS] [TARGET ...]
#   TARGET: voc_xml coco_gt coco_results splits manifest published labels
#           frame_name image_size yolo categories flo npy audio detections
#           frame manifest_paths heuristic_labels preset cli_options (default: all)
# The corpora grow in build-fuzz/corpus/<target>/ from run to run. A crash,
# a sanitizer report, a leak, a timeout (10 s per input) or memory beyond
# 2 GB is saved as build-fuzz/findings/<target>-<kind>-<hash> and the
# script exits 1; make each one a case of tests/data/bad/ once fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/build-env.sh
seconds=${1:-60}
shift || true
all=(voc_xml coco_gt coco_results splits manifest published labels frame_name image_size yolo categories flo npy audio
  detections frame manifest_paths heuristic_labels preset cli_options)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
build=build-fuzz

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DAVDET_FUZZ=ON -DAVDET_BUILD_TESTS=OFF -DAVDET_BUILD_BENCHMARKS=OFF > /dev/null
cmake --build "$build" --target avdet_fuzzers -j"$(nproc)" > "$build/build.log" 2>&1 ||
  { tail -n 40 "$build/build.log"; exit 1; }

# Seeds: the files in tests/data/ each parser reads.
seeds() {
  case $1 in
    voc_xml) find tests/data -name '*.xml' | head -n 200 ;;
    coco_gt) find tests/data -name 'gt_coco.json' -o -name 'gt*.json' | grep -v /bad/ ;;
    coco_results) find tests/data -name 'pred*.json' | grep -v /bad/ ;;
    splits) echo tests/data/samples/splits.json; echo results/splits/freiburg.json ;;
    manifest) echo tests/data/samples/manifest.json ;;
    preset) echo tests/data/samples/preset.json ;;
    published) echo tests/data/samples/published-results.json ;;
    labels) echo tests/data/samples/labels.txt ;;
    frame_name) ;;  # written below
    image_size) find tests/data/multiclass/mc_09_mixed_sizes/yolo/images -type f | head -n 12 ;;
    yolo) find tests/data/multiclass -name 'classes.txt' -o -name 'data.yaml' | head -n 6
          find tests/data/multiclass/mc_01_tiny/yolo/labels -name '*.txt' | head -n 4 ;;
    categories) echo tests/data/multiclass/mc_08_pred_categories/pred_categories.json ;;
    flo) echo tests/data/samples/flow.flo ;;
    npy) find tests/data/samples -name '*.npy' ;;
    audio) echo tests/data/samples/audio.wav ;;
    detections) echo tests/data/samples/detections.json ;;
    frame) find tests/data/bad/frames tests/data/multiclass/mc_09_mixed_sizes/yolo/images -type f | head -n 8 ;;
    heuristic_labels) echo tests/data/samples/labels.txt; find tests/data/bad -name 'labels_*.txt' ;;
    manifest_paths | cli_options) ;;  # written below
  esac
}

# Seeds of the targets whose input is in parts.
write_seeds() {
  local t=$1 corpus=$2 s=tests/data/samples
  case $t in
    frame_name) printf 'img_12_1634567890123' > "$corpus/seed-name" ;;
    manifest_paths)
      # manifest \n@@\n pred.json \n@@\n pred_b.json \n@@\n heatmaps/<first key>.npy
      { cat $s/manifest.json; printf '\n@@\n'; cat $s/pred.json; printf '\n@@\n'; cat $s/pred.json
        printf '\n@@\n'; cat $s/heatmap_f32.npy; } > "$corpus/seed-samples"
      { printf '{"ground_truth": "gt_coco.json", "splits": "splits.json", "table": "student", "rows": ['
        printf '{"name": "A", "predictions": "pred.json"}, {"name": "B", "group": "student", "heatmaps": "heatmaps"},'
        printf ' {"name": "C", "predictions": {"full": "pred_b.json", "dynamic": "a_directory"}}]}\n@@\n[]\n@@\n'
        printf '[{"image_id": 2, "category_id": 1, "bbox": [1, 2, 3, 4], "score": 0.5}]\n@@\n'
        cat $s/heatmap_u8.npy; } > "$corpus/seed-heatmaps" ;;
    cli_options)
      # The first byte picks a command's template (fuzz/cli_options_fuzzer.cc); each
      # NUL-separated part after it, <option byte><value>, sets one option.
      for k in $(seq 0 14); do printf "\\x$(printf %02x "$k")" > "$corpus/seed-template-$k"; done
      printf '\x00\x01voc11\x00\x0f0.5:0.95:0.05\x00\x02csv' > "$corpus/seed-score-options"
      printf '\x04\x010.05\x00\x04ms\x00\x02peak' > "$corpus/seed-heuristic-options" ;;
  esac
}

run_one() {
  local t=$1 corpus=$build/corpus/$1
  mkdir -p "$corpus" "$build/findings" "$build/logs"
  seeds "$t" | while read -r f; do [ -f "$f" ] && cp "$f" "$corpus/seed-$(echo "$f" | md5sum | cut -c1-12)"; done
  write_seeds "$t" "$corpus"
  local rc=0
  ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$build/fuzz/${t}_fuzzer" "$corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb=2048 -artifact_prefix="$build/findings/$t-" -print_final_stats=1 \
    > "$build/logs/$t.log" 2>&1 || rc=$?
  local runs
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$build/logs/$t.log" | grep -o '[0-9]*$' || echo "?")
  if [ $rc -eq 0 ]; then
    printf '  %-13s ok      %8s inputs, corpus %s files\n' "$t" "$runs" "$(ls "$corpus" | wc -l)"
  else
    printf '  %-13s FAILED  (exit %s); log: %s\n' "$t" "$rc" "$build/logs/$t.log"
    grep -E 'ERROR|SUMMARY|runtime error|terminate|what\(\)' "$build/logs/$t.log" | head -n 8 | sed 's/^/      /'
    return 1
  fi
}

echo "fuzzing ${#targets[@]} parsers for ${seconds} s each ($(nproc) at a time):"
export -f run_one seeds write_seeds
export build seconds
status=0
printf '%s\n' "${targets[@]}" | xargs -P "$(nproc)" -I{} bash -c 'run_one {}' || status=$?
# A target that stopped on a finding leaves its input directory behind.
rm -rf /dev/shm/avdet_fuzz_* 2> /dev/null || true
if [ $status -ne 0 ]; then
  echo "fuzz: findings in $build/findings/:"
  ls "$build/findings" | sed 's/^/  /'
  exit 1
fi
echo "fuzz: no findings"
