# The published figures and the paper's splits, compiled in so that the
# tables and the main job need no data file.
file(READ ${PROJECT_SOURCE_DIR}/results/paper/published-results.json AVDET_PUBLISHED_RESULTS)
file(READ ${PROJECT_SOURCE_DIR}/results/splits/freiburg.json AVDET_FREIBURG_SPLITS)
configure_file(report/published_results.cc.in ${CMAKE_BINARY_DIR}/generated/published_results.cc @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/results/paper/published-results.json
             ${PROJECT_SOURCE_DIR}/results/splits/freiburg.json)

add_library(avdet
  ${CMAKE_BINARY_DIR}/generated/published_results.cc
  core/box.cc
  core/dataset.cc
  core/parameters.cc
  core/split.cc
  io/atomic_file.cc
  io/categories.cc
  io/coco_reader.cc
  io/flo_file.cc
  io/ground_truth_reader.cc
  io/image_keys.cc
  io/image_sequence.cc
  io/image_size.cc
  io/input_file.cc
  io/labels_reader.cc
  io/json_document.cc
  io/json_input.cc
  io/npy_reader.cc
  io/mapped_file.cc
  io/output_files.cc
  io/splits_reader.cc
  io/voc_reader.cc
  io/voc_writer.cc
  io/yolo_predictions.cc
  io/yolo_reader.cc
  metrics/assignment.cc
  metrics/average_precision.cc
  metrics/bootstrap.cc
  metrics/center_distance.cc
  metrics/center_distance_matrix.cc
  metrics/coco_summary.cc
  metrics/evaluation.cc
  metrics/iou.cc
  metrics/matching.cc
  metrics/protocol.cc
  pipelines/score.cc
  report/paper_tables.cc
  report/score_report.cc
)
add_library(avdet::avdet ALIAS avdet)
target_include_directories(avdet PUBLIC ${AVDET_INCLUDE_ROOT})
target_include_directories(avdet SYSTEM PRIVATE ${DLIB_INCLUDE_DIR})
target_link_libraries(avdet PUBLIC nlohmann_json::nlohmann_json simdjson::simdjson
                      PRIVATE pugixml::pugixml yaml-cpp JPEG::JPEG PNG::PNG PkgConfig::EXIF)

# Audio, images and video: OpenCV and libsndfile, kept out of avdet::avdet so
# that scoring never loads them.
add_library(avdet_media
  audio/heuristic.cc
  audio/noise.cc
  audio/snr_sweep.cc
  audio/volume.cc
  baselines/baseline.cc
  baselines/components.cc
  baselines/detector.cc
  baselines/flow.cc
  baselines/frame_source.cc
  baselines/framediff.cc
  baselines/heatmap.cc
  io/audio_file.cc
  io/image_decode.cc
  pipelines/baseline.cc
  pipelines/heuristic.cc
  pipelines/reproduce.cc
  pipelines/snr_sweep.cc
  pipelines/tables.cc
  report/heuristic_report.cc
  report/plot.cc
  synth/audio_synth.cc
  synth/camera.cc
  synth/dataset_writer.cc
  synth/render.cc
  synth/scene.cc
)
add_library(avdet::media ALIAS avdet_media)
target_link_libraries(avdet_media PUBLIC avdet::avdet OpenCV::core OpenCV::imgproc OpenCV::imgcodecs
                      OpenCV::video OpenCV::videoio OpenCV::dnn OpenCV::calib3d OpenCV::optflow
                      PRIVATE SndFile::sndfile PkgConfig::PLPLOT Threads::Threads JPEG::JPEG PNG::PNG)

# The program: built-in commands, and a module with the media commands.
add_executable(avdet_cli
  cli/main.cc
  cli/score_command.cc
)
# Large blocks on transparent huge pages; left out under the sanitizers,
# whose own operator new must see every allocation.
if(NOT AVDET_SANITIZE AND NOT AVDET_FUZZ)
  target_sources(avdet_cli PRIVATE cli/huge_page_new.cc)
endif()
set_target_properties(avdet_cli PROPERTIES OUTPUT_NAME avdet RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(avdet_cli PRIVATE avdet::avdet CLI11::CLI11 Threads::Threads ${CMAKE_DL_LIBS})

add_library(avdet_media_commands MODULE
  cli/audio_commands.cc
  cli/baseline_command.cc
  cli/tables_command.cc
  cli/synth_command.cc
)
set_target_properties(avdet_media_commands PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                      CXX_VISIBILITY_PRESET hidden)
target_link_libraries(avdet_media_commands PRIVATE avdet_media CLI11::CLI11)
add_dependencies(avdet_cli avdet_media_commands)
