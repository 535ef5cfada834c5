include(GoogleTest)

# The shared synthetic dataset's options (see below).
set(AVDET_SHARED_DATASET_ARGS --scenes 2 --dynamic 1 --minutes 0.5 --seed 3)
list(JOIN AVDET_SHARED_DATASET_ARGS " " AVDET_SHARED_DATASET_ARGS_TEXT)

# What the test programs share: fixtures' paths, scratch folders, running
# the avdet program.
add_library(avdet_test_util STATIC test_util.cc)
target_link_libraries(avdet_test_util PUBLIC avdet::avdet nlohmann_json::nlohmann_json GTest::gmock GTest::gtest)
target_include_directories(avdet_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(avdet_test_util PUBLIC
  AVDET_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  AVDET_BINARY="$<TARGET_FILE:avdet_cli>"
  AVDET_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  AVDET_SHARED_DATASET_ARGS="${AVDET_SHARED_DATASET_ARGS_TEXT}")
add_dependencies(avdet_test_util avdet_cli)
# GoogleTest's headers, compiled once and reused by every test program (the
# programs and this library share one set of flags: no -fPIC/-fPIE of
# CMake's own, the compiler's default, so that the header is valid for all).
target_precompile_headers(avdet_test_util PRIVATE <gtest/gtest.h> <gmock/gmock.h> <string> <vector>)
set_target_properties(avdet_test_util PROPERTIES POSITION_INDEPENDENT_CODE OFF)
# Test code is compiled for compile time (-O1, after the build type's -O3);
# the library it tests keeps the build type's optimization.
target_compile_options(avdet_test_util PUBLIC -O1)

# The synthetic dataset the end-to-end tests share, written once per ctest
# run (the fixture's setup) and removed at its end (its cleanup); a test
# program run by hand writes its own (testing::SharedSyntheticDataset).
set(AVDET_TEST_DATASET ${CMAKE_BINARY_DIR}/test-fixtures/synthetic)
add_test(NAME Fixture.SyntheticDataset.Setup
         COMMAND $<TARGET_FILE:avdet_cli> synth --out ${AVDET_TEST_DATASET} ${AVDET_SHARED_DATASET_ARGS} --quiet)
set_tests_properties(Fixture.SyntheticDataset.Setup PROPERTIES FIXTURES_SETUP synthetic_dataset LABELS end-to-end)
add_test(NAME Fixture.SyntheticDataset.Cleanup COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_BINARY_DIR}/test-fixtures)
set_tests_properties(Fixture.SyntheticDataset.Cleanup PROPERTIES FIXTURES_CLEANUP synthetic_dataset LABELS end-to-end)

# One test program per source concern; tests mirror src/.
#   avdet_add_test(NAME LABEL unit|end-to-end [DATASET] [NO_PCH] [ENV VAR=VALUE]
#                  [SLOW "Suite.Test:Suite.*"] SOURCES ...)
# unit: no process, no dataset (ctest -L unit); end-to-end: runs the
# program or the media jobs. DATASET: needs the shared synthetic dataset.
# NO_PCH: without the shared GoogleTest header (libtorch's flags differ).
# SLOW: the tests (a GoogleTest filter) labelled "slow" instead (end-to-end,
# minutes long: `ctest -LE slow` leaves them out of a quick loop).
function(avdet_add_test name)
  cmake_parse_arguments(ARG "DATASET;NO_PCH" "LABEL;ENV;SLOW" "SOURCES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE avdet_test_util GTest::gtest_main)
  if(NOT ARG_NO_PCH)
    target_precompile_headers(${name} REUSE_FROM avdet_test_util)
  endif()
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE OFF)
  set(properties LABELS ${ARG_LABEL})
  if(ARG_DATASET)
    list(APPEND properties FIXTURES_REQUIRED synthetic_dataset ENVIRONMENT AVDET_TEST_DATASET=${AVDET_TEST_DATASET})
  endif()
  if(ARG_ENV)  # one variable (a list would be split by the discovery's own list handling)
    string(REPLACE "=" "=set:" modification "${ARG_ENV}")
    list(APPEND properties ENVIRONMENT_MODIFICATION "${modification}")
  endif()
  if(ARG_SLOW)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_SLOW}" PROPERTIES ${properties})
    list(REMOVE_AT properties 0 1)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_SLOW}"
                         PROPERTIES LABELS slow ${properties})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  endif()
endfunction()

avdet_add_test(core_test LABEL unit SOURCES
  core/box_test.cc
  core/parallel_test.cc
  core/enum_names_test.cc
  core/parameters_test.cc
  core/split_test.cc)
avdet_add_test(io_test LABEL unit SOURCES
  io/coco_reader_test.cc
  io/results_parse_test.cc
  io/coco_ground_truth_parse_test.cc
  io/mapped_file_test.cc
  io/coco_writer_test.cc
  io/baseline_preset_test.cc
  io/categories_test.cc
  io/image_keys_test.cc
  io/voc_reader_test.cc
  io/splits_reader_test.cc
  io/atomic_file_test.cc
  io/output_files_test.cc
  io/yolo_reader_test.cc
  io/image_sequence_test.cc
  io/labels_reader_test.cc
  io/manifest_reader_test.cc)
avdet_add_test(metrics_test LABEL unit SOURCES
  metrics/iou_test.cc
  metrics/matching_test.cc
  metrics/assignment_test.cc
  metrics/average_precision_test.cc
  metrics/center_distance_test.cc
  metrics/bootstrap_test.cc
  metrics/evaluation_test.cc
  metrics/conformance_test.cc
  metrics/multiclass_conformance_test.cc
  metrics/errors_test.cc)
avdet_add_test(pipelines_test LABEL unit SOURCES
  pipelines/score_test.cc)
avdet_add_test(report_test LABEL unit SOURCES
  report/paper_tables_test.cc
  report/score_report_test.cc)
avdet_add_test(cli_test LABEL end-to-end DATASET SLOW "ReproduceCommand.WritesTheWholeMainJobIntoOneFolder:ReproduceCommand.SeedsReportEveryModelRowOverItsSeeds" SOURCES
  cli/audio_commands_test.cc
  cli/baseline_command_test.cc
  cli/tables_command_test.cc
  cli/bad_input_test.cc
  cli/score_command_test.cc
  cli/score_classes_test.cc
  cli/output_safety_test.cc
  cli/threads_test.cc)
# The bad-input cases of the reference models run where they are built.
if(AVDET_MODELS)
  target_compile_definitions(cli_test PRIVATE AVDET_WITH_MODELS=1)
else()
  target_compile_definitions(cli_test PRIVATE AVDET_WITH_MODELS=0)
endif()
# Every option of every subcommand, on the program's own CLI::App: the
# score command compiled in, the others from the modules beside the program.
avdet_add_test(cli_options_test LABEL unit SOURCES
  cli/option_repeats_test.cc
  ${PROJECT_SOURCE_DIR}/src/avdet/cli/score_command.cc)
target_link_libraries(cli_options_test PRIVATE CLI11::CLI11 ${CMAKE_DL_LIBS})
if(AVDET_MODELS)
  target_compile_definitions(cli_options_test PRIVATE AVDET_WITH_MODELS=1)
else()
  target_compile_definitions(cli_options_test PRIVATE AVDET_WITH_MODELS=0)
endif()
avdet_add_test(synth_test LABEL end-to-end SOURCES
  synth/synth_test.cc)
target_link_libraries(synth_test PRIVATE avdet::media)
avdet_add_test(audio_test LABEL end-to-end SOURCES
  audio/audio_test.cc
  audio/gcc_phat_test.cc
  audio/spectrogram_test.cc
  audio/srp_phat_test.cc)
target_link_libraries(audio_test PRIVATE avdet::media)
avdet_add_test(media_pipelines_test LABEL end-to-end DATASET SOURCES
  pipelines/media_pipelines_test.cc)
target_link_libraries(media_pipelines_test PRIVATE avdet::media)
avdet_add_test(draw_test LABEL end-to-end DATASET SOURCES
  pipelines/draw_test.cc)
target_link_libraries(draw_test PRIVATE avdet::media pugixml::pugixml)
avdet_add_test(report_page_test LABEL end-to-end DATASET SOURCES
  pipelines/report_page_test.cc)
target_link_libraries(report_page_test PRIVATE avdet::media)
avdet_add_test(media_io_test LABEL unit SOURCES
  io/image_decode_test.cc
  report/plot_test.cc)
target_link_libraries(media_io_test PRIVATE avdet::media PNG::PNG)
avdet_add_test(baselines_test LABEL end-to-end SOURCES
  baselines/ap_of_run.cc
  baselines/baseline_test.cc
  baselines/bgsub_test.cc
  baselines/camera_motion_test.cc
  baselines/real_footage_test.cc)
target_link_libraries(baselines_test PRIVATE avdet::media)
# Figures on five renderings of one sequence (about a minute of baselines);
# its code paths run under the sanitizers in baselines_test, so the
# instrumented suite leaves it out.
if(NOT AVDET_SANITIZE)
  avdet_add_test(baselines_resample_test LABEL end-to-end SLOW "Resampled.*" SOURCES
    baselines/ap_of_run.cc
    baselines/resample_test.cc)
  target_link_libraries(baselines_resample_test PRIVATE avdet::media)
endif()
# The reference models (libtorch), where they are built.
if(AVDET_MODELS)
  # OpenBLAS's own threads off, as the program sets them (cli/main.cc).
  avdet_add_test(models_unit_test LABEL unit NO_PCH ENV OPENBLAS_NUM_THREADS=1 SOURCES
    models/pairs_test.cc
    models/student_test.cc
    models/teacher_test.cc)
  avdet_add_test(models_test LABEL end-to-end DATASET NO_PCH ENV OPENBLAS_NUM_THREADS=1
                 SLOW "TeacherJobs.AHandheldCameraStillLightsTheMovingVehicles:StudentControls.*" SOURCES
    models/models_pipeline_test.cc
    pipelines/reproduce_models_test.cc)
  # One translation unit: libtorch's headers parsed once for both files.
  set_target_properties(models_unit_test PROPERTIES UNITY_BUILD ON)
  foreach(t models_unit_test models_test)
    target_link_libraries(${t} PRIVATE avdet::models torch)
    target_include_directories(${t} SYSTEM PRIVATE ${AVDET_TORCH_INCLUDES})
  endforeach()
endif()
# bench/compare_benchmarks, the comparison scripts/bench.sh prints.
if(AVDET_BUILD_BENCHMARKS)
  avdet_add_test(bench_test LABEL unit SOURCES
    bench/compare_benchmarks_test.cc)
  target_compile_definitions(bench_test PRIVATE COMPARE_BENCHMARKS="$<TARGET_FILE:compare_benchmarks>")
  add_dependencies(bench_test compare_benchmarks)
endif()

# The layer rules of ARCHITECTURE.md, over every #include of src/avdet/.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME Architecture.IncludesFollowTheLayerRules
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-includes.py ${PROJECT_SOURCE_DIR}/src/avdet)
  # In a unity build a name private to one file must not repeat in another
  # file of its target (it would fail to compile or, worse, overload).
  add_test(NAME Architecture.UnityBuildPrivateNamesAreDistinct
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-unity-names.py ${CMAKE_BINARY_DIR})
endif()

# The data.yaml names avdet reads against PyYAML's (Ultralytics'), over seeded
# variants; skipped (77) where Debian's python3-yaml is not installed.
add_executable(yolo_names_driver io/yolo_names_driver.cc)
target_link_libraries(yolo_names_driver PRIVATE avdet::avdet)
if(Python3_Interpreter_FOUND)
  add_test(NAME YoloNames.DataYamlReadAsPyYAMLReadsIt
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-yaml-names.py
                   $<TARGET_FILE:yolo_names_driver> --variants 3000 --seed 26)
  set_tests_properties(YoloNames.DataYamlReadAsPyYAMLReadsIt PROPERTIES LABELS end-to-end SKIP_RETURN_CODE 77)
endif()

# cmake --install and find_package(avdet) from another project (not under
# the sanitizers: the installed static libraries would need the consumer to
# link the sanitizer runtimes too).
if(NOT AVDET_SANITIZE AND NOT AVDET_FUZZ)
  add_test(NAME Install.FindPackageFromAnotherProject
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-install.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(Install.FindPackageFromAnotherProject PROPERTIES LABELS end-to-end)
endif()
