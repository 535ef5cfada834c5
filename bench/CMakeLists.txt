add_library(avdet_bench_case STATIC large_case.cc)
target_include_directories(avdet_bench_case PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(make_large_case make_large_case.cc)
target_link_libraries(make_large_case PRIVATE avdet_bench_case)

add_executable(score_benchmark score_benchmark.cc)
target_link_libraries(score_benchmark PRIVATE avdet::avdet avdet_bench_case benchmark::benchmark)

add_executable(synth_benchmark synth_benchmark.cc)
target_link_libraries(synth_benchmark PRIVATE avdet::media benchmark::benchmark)

add_executable(audio_benchmark audio_benchmark.cc)
target_link_libraries(audio_benchmark PRIVATE avdet::media benchmark::benchmark)

add_executable(baselines_benchmark baselines_benchmark.cc)
target_link_libraries(baselines_benchmark PRIVATE avdet::media benchmark::benchmark)

add_executable(tables_benchmark tables_benchmark.cc)
target_link_libraries(tables_benchmark PRIVATE avdet::avdet benchmark::benchmark)
