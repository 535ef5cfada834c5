# libFuzzer targets, one per parser (scripts/fuzz.sh builds and runs them).
# Configured only with AVDET_FUZZ=ON and clang, which also compiles the
# library with -fsanitize=fuzzer-no-link,address,undefined.
add_library(avdet_fuzz_input STATIC fuzz_input.cc)
target_link_libraries(avdet_fuzz_input PUBLIC avdet::avdet)

set(AVDET_FUZZERS)
function(avdet_add_fuzzer name)
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_link_libraries(${name}_fuzzer PRIVATE avdet_fuzz_input ${ARGN})
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(AVDET_FUZZERS ${AVDET_FUZZERS} ${name}_fuzzer PARENT_SCOPE)
endfunction()

avdet_add_fuzzer(voc_xml)
avdet_add_fuzzer(coco_gt)
avdet_add_fuzzer(coco_results)
avdet_add_fuzzer(splits)
avdet_add_fuzzer(manifest)
avdet_add_fuzzer(published)
avdet_add_fuzzer(labels)
avdet_add_fuzzer(frame_name)
avdet_add_fuzzer(image_size)
avdet_add_fuzzer(yolo)
avdet_add_fuzzer(categories)
avdet_add_fuzzer(flo avdet::media)
avdet_add_fuzzer(npy avdet::media)
avdet_add_fuzzer(audio avdet::media)
avdet_add_fuzzer(detections avdet::media)
avdet_add_fuzzer(frame avdet::media)
avdet_add_fuzzer(manifest_paths avdet::media)
avdet_add_fuzzer(heuristic_labels avdet::media)
avdet_add_fuzzer(preset avdet::media)
# The subcommands themselves, compiled in (no module to load).
avdet_add_fuzzer(cli_options avdet::media CLI11::CLI11)
target_sources(cli_options_fuzzer PRIVATE
  ${PROJECT_SOURCE_DIR}/src/avdet/cli/score_command.cc
  ${PROJECT_SOURCE_DIR}/src/avdet/cli/synth_command.cc
  ${PROJECT_SOURCE_DIR}/src/avdet/cli/audio_commands.cc
  ${PROJECT_SOURCE_DIR}/src/avdet/cli/baseline_command.cc
  ${PROJECT_SOURCE_DIR}/src/avdet/cli/tables_command.cc
  ${PROJECT_SOURCE_DIR}/src/avdet/cli/draw_command.cc)
foreach(target manifest_paths_fuzzer cli_options_fuzzer)
  target_compile_definitions(${target} PRIVATE AVDET_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/tests/data/samples"
                             AVDET_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

add_custom_target(avdet_fuzzers DEPENDS ${AVDET_FUZZERS})
