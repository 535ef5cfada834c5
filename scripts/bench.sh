#!/usr/bin/env bash
# Runs every benchmark program (bench/) and writes Google Benchmark JSON,
# then compares the pass with the committed figures in results/bench/.
#
#   scripts/bench.sh          the full pass: every size, 3 repetitions each;
#                             writes results/bench/<program>.json (commit them)
#   scripts/bench.sh --quick  the short pass of CI: small sizes, 3 repetitions
#                             of at least 0.05 s; writes build/bench-quick/
#   scripts/bench.sh [--quick] PROGRAM ...   only these (score metrics process
#                             tables synth audio baselines models)
#
# A figure more than BENCH_THRESHOLD (default 1.5) times slower than the
# committed one is marked and listed at the end; timing never fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/build-env.sh
mode=full
if [ "${1:-}" = "--quick" ]; then
  mode=quick
  shift
fi
threshold=${BENCH_THRESHOLD:-1.5}
build=build

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" -j"$(nproc)" > /dev/null

all=(score metrics process tables synth audio baselines)
# The reference models, where libtorch was found.
if [ -x "$build/bench/models_benchmark" ]; then all+=(models); fi
# libtorch spreads its work over its own threads; OpenBLAS's are off, as in the program.
export OPENBLAS_NUM_THREADS=${OPENBLAS_NUM_THREADS:-1}
programs=("${all[@]}")
if [ $# -gt 0 ]; then
  programs=()
  for p in "$@"; do
    p=${p%_benchmark}
    if [[ " ${all[*]} " != *" $p "* ]]; then
      echo "scripts/bench.sh: unknown benchmark program '$p'; expected one of: ${all[*]}" >&2
      exit 2
    fi
    programs+=("$p")
  done
fi
# The quick pass leaves out the largest sizes (negative filters).
declare -A quick_filter=(
  [score]='-50000|BM_Parse'
  [metrics]='-50000'
  [process]='.'
  [tables]='.'
  [synth]='-BM_WriteDemoDataset'
  [audio]='-minutes:70'
  [baselines]='-scale_percent:100|BM_FrameDiffRun|BM_DecodeJpegSequence|BM_FrameDiffSteps|frames:100'
  [models]='threads:1'
)
if [ "$mode" = quick ]; then
  out=$build/bench-quick
  flags=(--benchmark_repetitions=3 --benchmark_min_time=0.05 --benchmark_report_aggregates_only=true)
else
  out=$build/bench-full
  flags=(--benchmark_repetitions=3 --benchmark_report_aggregates_only=true)
fi
rm -rf "$out"
mkdir -p "$out"
start=$(date +%s)
for p in "${programs[@]}"; do
  filter=.
  [ "$mode" = quick ] && filter=${quick_filter[$p]}
  echo "== ${p}_benchmark (filter $filter)"
  "$build/bench/${p}_benchmark" "${flags[@]}" --benchmark_filter="$filter" \
    --benchmark_out="$out/${p}_benchmark.json.tmp" --benchmark_out_format=json > "$out/${p}_benchmark.txt"
  mv "$out/${p}_benchmark.json.tmp" "$out/${p}_benchmark.json"
done
# The Python package against the CLI (bench/python/), where it is built:
# the 50,000-image case in the full pass, 5,000 images in the short one.
python=$(sed -n 's/^Python3_EXECUTABLE:FILEPATH=//p' "$build/CMakeCache.txt")
if [ $# -eq 0 ] && [ -n "$python" ] && ls "$build"/python/avdet/_avdet*.so > /dev/null 2>&1; then
  images=50000 repeat=15
  [ "$mode" = quick ] && images=5000 repeat=5
  echo "== bench/python/evaluate_benchmark.py ($images images)"
  PYTHONPATH="$build/python" "$python" bench/python/evaluate_benchmark.py --build "$build" --images "$images" \
    --repeat "$repeat" --out "$out/python_evaluate.json" | tee "$out/python_evaluate.txt" ||
    echo "the Python benchmark failed (reported, not fatal)"
fi
echo "benchmarks: $mode pass in $(( $(date +%s) - start )) s"
echo
compare() {
  "$build/bench/compare_benchmarks" --committed results/bench --threshold "$threshold" \
    --peers bench/peers.json --out "$out/comparison.json" --slower-list "$out/slower.txt" "$@"
}
if [ "$mode" = quick ]; then
  # A figure beyond the threshold is measured once more before it is
  # reported; it then counts at the faster of its two passes, so that
  # a moment of noise is not reported as a slowdown.
  compare --current "$out" > "$out/first-comparison.txt"
  if [ -s "$out/slower.txt" ]; then
    echo "rechecking $(wc -l < "$out/slower.txt") figure(s) beyond ${threshold}x"
    mkdir -p "$out/recheck"
    for p in "${programs[@]}"; do
      # The names as an anchored regular expression, special characters escaped.
      names=$(grep "^${p}_benchmark/" "$out/slower.txt" | sed "s|^${p}_benchmark/||" |
        sed 's/[][\.*^$+?(){}|]/\\&/g' | paste -sd'|' || true)
      [ -n "$names" ] || continue
      "$build/bench/${p}_benchmark" "${flags[@]}" --benchmark_filter="^(${names})\$" \
        --benchmark_out="$out/recheck/${p}_benchmark.json" --benchmark_out_format=json > "$out/recheck/${p}_benchmark.txt"
    done
    echo
    compare --current "$out" --current "$out/recheck"
  else
    cat "$out/first-comparison.txt"
  fi
else
  compare --current "$out"
fi
if [ "$mode" = full ]; then
  cp "$out"/*_benchmark.json results/bench/
  [ -f "$out/python_evaluate.json" ] && cp "$out/python_evaluate.json" results/bench/
  echo "wrote results/bench/*_benchmark.json"
fi
