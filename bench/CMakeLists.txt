add_library(avdet_bench_case STATIC large_case.cc)
target_include_directories(avdet_bench_case PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(avdet_bench_case PUBLIC avdet::avdet)
target_compile_definitions(avdet_bench_case PRIVATE AVDET_BENCH_DATA_DIR="${CMAKE_BINARY_DIR}/bench-data")

add_executable(make_large_case make_large_case.cc)
target_link_libraries(make_large_case PRIVATE avdet_bench_case)

add_executable(score_benchmark score_benchmark.cc)
target_link_libraries(score_benchmark PRIVATE avdet::avdet avdet_bench_case benchmark::benchmark)

add_executable(synth_benchmark synth_benchmark.cc)
target_link_libraries(synth_benchmark PRIVATE avdet::media avdet_bench_case benchmark::benchmark)

add_executable(audio_benchmark audio_benchmark.cc)
target_link_libraries(audio_benchmark PRIVATE avdet::media avdet_bench_case benchmark::benchmark)

add_executable(baselines_benchmark baselines_benchmark.cc)
target_link_libraries(baselines_benchmark PRIVATE avdet::media avdet_bench_case benchmark::benchmark)

add_executable(tables_benchmark tables_benchmark.cc)
target_link_libraries(tables_benchmark PRIVATE avdet::avdet avdet_bench_case benchmark::benchmark)

add_executable(metrics_benchmark metrics_benchmark.cc)
target_link_libraries(metrics_benchmark PRIVATE avdet::avdet avdet_bench_case benchmark::benchmark)

# The reference models (libtorch), where they are built.
if(AVDET_MODELS)
  add_executable(models_benchmark models_benchmark.cc)
  target_link_libraries(models_benchmark PRIVATE avdet::models benchmark::benchmark)
endif()

# The whole program, spawned: built after it.
add_executable(process_benchmark process_benchmark.cc)
target_link_libraries(process_benchmark PRIVATE avdet_bench_case benchmark::benchmark)
target_compile_definitions(process_benchmark PRIVATE AVDET_BINARY="$<TARGET_FILE:avdet_cli>")
add_dependencies(process_benchmark avdet_cli)

# Compares a benchmark pass with the committed figures (scripts/bench.sh).
add_executable(compare_benchmarks compare_benchmarks.cc)
target_link_libraries(compare_benchmarks PRIVATE nlohmann_json::nlohmann_json CLI11::CLI11)
# A tool, not a measurement: compiled for compile time (22 s at -O3, 9 at -O1).
target_compile_options(compare_benchmarks PRIVATE -O1)
