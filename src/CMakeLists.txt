# The published figures and the paper's splits, compiled in so that the
# tables and the main job need no data file.
file(READ ${PROJECT_SOURCE_DIR}/results/paper/published-results.json AVDET_PUBLISHED_RESULTS)
file(READ ${PROJECT_SOURCE_DIR}/results/splits/freiburg.json AVDET_FREIBURG_SPLITS)
configure_file(avdet/report/published_results.cc.in ${CMAKE_BINARY_DIR}/generated/published_results.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/results/paper/published-results.json
             ${PROJECT_SOURCE_DIR}/results/splits/freiburg.json)

add_library(avdet
  ${CMAKE_BINARY_DIR}/generated/published_results.cc
  avdet/core/box.cc
  avdet/core/dataset.cc
  avdet/core/parallel.cc
  avdet/core/parameters.cc
  avdet/core/split.cc
  avdet/io/atomic_file.cc
  avdet/io/baseline_preset.cc
  avdet/io/categories.cc
  avdet/io/coco_ground_truth.cc
  avdet/io/coco_json.cc
  avdet/io/coco_reader.cc
  avdet/io/coco_writer.cc
  avdet/io/data_yaml.cc
  avdet/io/flo_file.cc
  avdet/io/ground_truth_reader.cc
  avdet/io/image_keys.cc
  avdet/io/image_sequence.cc
  avdet/io/image_size.cc
  avdet/io/input_file.cc
  avdet/io/labels_reader.cc
  avdet/io/json_document.cc
  avdet/io/json_input.cc
  avdet/io/npy_reader.cc
  avdet/io/npy_writer.cc
  avdet/io/manifest_reader.cc
  avdet/io/mapped_file.cc
  avdet/io/process_memory.cc
  avdet/io/output_files.cc
  avdet/io/published_results_reader.cc
  avdet/io/splits_reader.cc
  avdet/io/text_file.cc
  avdet/io/voc_reader.cc
  avdet/io/voc_writer.cc
  avdet/io/yolo_predictions.cc
  avdet/io/yaml11_resolver.cc
  avdet/io/yaml_compose.cc
  avdet/io/yolo_names.cc
  avdet/io/yolo_prediction_files.cc
  avdet/io/yolo_reader.cc
  avdet/io/yolo_text.cc
  avdet/metrics/assignment.cc
  avdet/metrics/average_precision.cc
  avdet/metrics/bootstrap.cc
  avdet/metrics/center_distance.cc
  avdet/metrics/center_distance_matrix.cc
  avdet/metrics/coco_summary.cc
  avdet/metrics/errors.cc
  avdet/metrics/evaluation.cc
  avdet/metrics/iou.cc
  avdet/metrics/matching.cc
  avdet/metrics/protocol.cc
  avdet/pipelines/score.cc
  avdet/report/paper_tables.cc
  avdet/report/score_report.cc
  avdet/report/html_report.cc
)
add_library(avdet::avdet ALIAS avdet)
target_compile_features(avdet PUBLIC cxx_std_20)
target_include_directories(avdet PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                        $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(avdet SYSTEM PRIVATE ${DLIB_INCLUDE_DIR})
target_link_libraries(avdet PUBLIC nlohmann_json::nlohmann_json simdjson::simdjson
                      PRIVATE pugixml::pugixml PkgConfig::LIBYAML JPEG::JPEG PNG::PNG PkgConfig::EXIF Threads::Threads)

# Audio, images and video: OpenCV and libsndfile, kept out of avdet::avdet so
# that scoring never loads them.
add_library(avdet_media
  avdet/audio/gcc_phat.cc
  avdet/audio/heuristic.cc
  avdet/audio/noise.cc
  avdet/audio/snr_sweep.cc
  avdet/audio/snippets.cc
  avdet/audio/spectrogram.cc
  avdet/audio/srp_phat.cc
  avdet/audio/volume.cc
  avdet/baselines/baseline.cc
  avdet/baselines/bgsub.cc
  avdet/baselines/components.cc
  avdet/baselines/detector.cc
  avdet/baselines/flow.cc
  avdet/baselines/frame_source.cc
  avdet/baselines/camera_motion.cc
  avdet/baselines/framediff.cc
  avdet/baselines/heatmap.cc
  avdet/baselines/srp_phat.cc
  avdet/io/audio_file.cc
  avdet/io/image_decode.cc
  avdet/pipelines/baseline.cc
  avdet/pipelines/draw.cc
  avdet/pipelines/report_page.cc
  avdet/pipelines/heuristic.cc
  avdet/pipelines/spectrograms.cc
  avdet/pipelines/reproduce.cc
  avdet/pipelines/snr_sweep.cc
  avdet/pipelines/tables.cc
  avdet/report/heuristic_report.cc
  avdet/report/plot.cc
  avdet/synth/audio_synth.cc
  avdet/synth/camera.cc
  avdet/synth/dataset_writer.cc
  avdet/synth/render.cc
  avdet/synth/scene.cc
)
add_library(avdet::media ALIAS avdet_media)
set_target_properties(avdet_media PROPERTIES EXPORT_NAME media)
# Its headers use OpenCV's core types only; the other modules are the .cc files' own.
target_link_libraries(avdet_media PUBLIC avdet::avdet OpenCV::core
                      PRIVATE OpenCV::imgproc OpenCV::imgcodecs OpenCV::video OpenCV::videoio OpenCV::dnn
                              OpenCV::calib3d OpenCV::optflow PkgConfig::SNDFILE PkgConfig::PLPLOT Threads::Threads JPEG::JPEG PNG::PNG)

# The program: built-in commands, and a module with the media commands.
add_executable(avdet_cli
  avdet/cli/main.cc
  avdet/cli/score_command.cc
)
# The program's allocator: jemalloc (Debian's libjemalloc-dev) with its
# arenas on transparent huge pages (cli/allocator.cc), measured against
# glibc's malloc, mimalloc and a hand-written huge-page operator new in
# results/bench/README.md. Left out under the sanitizers, whose own
# allocator must see every allocation, and with -DAVDET_JEMALLOC=OFF.
option(AVDET_JEMALLOC "link the program with jemalloc" ON)
if(AVDET_JEMALLOC AND NOT AVDET_SANITIZE AND NOT AVDET_FUZZ)
  pkg_check_modules(JEMALLOC REQUIRED IMPORTED_TARGET jemalloc)
  target_sources(avdet_cli PRIVATE avdet/cli/allocator.cc)
  target_link_libraries(avdet_cli PRIVATE PkgConfig::JEMALLOC)
endif()
set_target_properties(avdet_cli PROPERTIES OUTPUT_NAME avdet RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# Where an installed program finds its media module, relative to itself.
target_compile_definitions(avdet_cli PRIVATE AVDET_INSTALLED_MODULE_DIR="../${CMAKE_INSTALL_LIBDIR}/avdet")
target_link_libraries(avdet_cli PRIVATE avdet::avdet CLI11::CLI11 Threads::Threads ${CMAKE_DL_LIBS})
# CLI11 is header-only: its headers are compiled once per target, and the
# command-line code (parsing, no hot loop) at -O1, which halves its compile
# time; allocator.cc and the library keep the build type's optimization.
target_precompile_headers(avdet_cli PRIVATE <CLI/CLI.hpp>)
set_source_files_properties(avdet/cli/main.cc avdet/cli/score_command.cc avdet/cli/audio_commands.cc
                            avdet/cli/baseline_command.cc avdet/cli/tables_command.cc avdet/cli/synth_command.cc
                            avdet/cli/draw_command.cc
                            PROPERTIES COMPILE_OPTIONS -O1)

add_library(avdet_media_commands MODULE
  avdet/cli/audio_commands.cc
  avdet/cli/baseline_command.cc
  avdet/cli/draw_command.cc
  avdet/cli/tables_command.cc
  avdet/cli/synth_command.cc
)
set_target_properties(avdet_media_commands PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden)
target_link_libraries(avdet_media_commands PRIVATE avdet_media CLI11::CLI11)
target_precompile_headers(avdet_media_commands PRIVATE <CLI/CLI.hpp>)
add_dependencies(avdet_cli avdet_media_commands)

# The reference models (libtorch), their jobs and their commands' module,
# loaded only for `avdet train` and `avdet predict`.
if(AVDET_MODELS)
  add_library(avdet_models
    avdet/models/pairs.cc
    avdet/models/student.cc
    avdet/models/teacher.cc
    avdet/models/torch_util.cc
    avdet/pipelines/models.cc
    avdet/pipelines/reproduce_models.cc
  )
  add_library(avdet::models ALIAS avdet_models)
  set_target_properties(avdet_models PROPERTIES EXPORT_NAME models)
  target_link_libraries(avdet_models PUBLIC avdet_media PRIVATE torch OpenCV::imgproc OpenCV::imgcodecs OpenCV::dnn
                        Threads::Threads)
  target_include_directories(avdet_models SYSTEM PRIVATE ${AVDET_TORCH_INCLUDES})
  # The three files that include libtorch's headers are compiled as one unit
  # (35 s, where the precompiled header and the three files took 90 s), in a
  # unity build or not; the others never see them (a precompiled
  # <torch/torch.h> made each of them 2-3 times slower).
  set_target_properties(avdet_models PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  set_source_files_properties(avdet/models/student.cc avdet/models/teacher.cc avdet/models/torch_util.cc
                              TARGET_DIRECTORY avdet_models PROPERTIES UNITY_GROUP torch)

  add_library(avdet_model_commands MODULE avdet/cli/model_commands.cc)
  set_target_properties(avdet_model_commands PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                        CXX_VISIBILITY_PRESET hidden)
  set_source_files_properties(avdet/cli/model_commands.cc PROPERTIES COMPILE_OPTIONS -O1)
  target_link_libraries(avdet_model_commands PRIVATE avdet_models CLI11::CLI11)
  target_precompile_headers(avdet_model_commands PRIVATE <CLI/CLI.hpp>)
  add_dependencies(avdet_cli avdet_model_commands)
  install(TARGETS avdet_model_commands LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/avdet)
endif()
