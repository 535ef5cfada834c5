include(GoogleTest)

# One test program per source concern; tests mirror src/.
function(avdet_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE avdet::avdet GTest::gmock GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    AVDET_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    AVDET_BINARY="$<TARGET_FILE:avdet_cli>"
    AVDET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

avdet_add_test(core_test
  core/box_test.cc
  core/parameters_test.cc
  core/split_test.cc)
avdet_add_test(io_test
  io/coco_reader_test.cc
  io/categories_test.cc
  io/image_keys_test.cc
  io/voc_reader_test.cc
  io/splits_reader_test.cc
  io/atomic_file_test.cc
  io/yolo_reader_test.cc
  test_util.cc)
avdet_add_test(metrics_test
  metrics/iou_test.cc
  metrics/matching_test.cc
  metrics/assignment_test.cc
  metrics/average_precision_test.cc
  metrics/center_distance_test.cc
  metrics/bootstrap_test.cc
  metrics/evaluation_test.cc
  metrics/conformance_test.cc
  metrics/multiclass_conformance_test.cc
  test_util.cc)
avdet_add_test(report_test
  report/paper_tables_test.cc
  report/score_report_test.cc
  test_util.cc)
avdet_add_test(cli_test
  cli/audio_commands_test.cc
  cli/bad_input_test.cc
  cli/score_command_test.cc
  cli/score_classes_test.cc
  cli/output_safety_test.cc
  test_util.cc)
add_dependencies(cli_test avdet_cli)
avdet_add_test(synth_test
  synth/synth_test.cc
  test_util.cc)
target_link_libraries(synth_test PRIVATE avdet::media)
avdet_add_test(audio_test
  audio/audio_test.cc
  test_util.cc)
target_link_libraries(audio_test PRIVATE avdet::media)
avdet_add_test(media_pipelines_test
  pipelines/media_pipelines_test.cc
  test_util.cc)
target_link_libraries(media_pipelines_test PRIVATE avdet::media)
avdet_add_test(media_io_test
  io/image_decode_test.cc
  test_util.cc)
target_link_libraries(media_io_test PRIVATE avdet::media PNG::PNG)
avdet_add_test(baselines_test
  baselines/baseline_test.cc
  test_util.cc)
target_link_libraries(baselines_test PRIVATE avdet::media)
# bench/compare_benchmarks, the comparison scripts/bench.sh prints.
if(AVDET_BUILD_BENCHMARKS)
  avdet_add_test(bench_test
    bench/compare_benchmarks_test.cc
    test_util.cc)
  target_compile_definitions(bench_test PRIVATE COMPARE_BENCHMARKS="$<TARGET_FILE:compare_benchmarks>")
  add_dependencies(bench_test compare_benchmarks)
endif()

# The layer rules of ARCHITECTURE.md, over every #include of src/.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME Architecture.IncludesFollowTheLayerRules
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-includes.py ${PROJECT_SOURCE_DIR}/src)
endif()
