add_library(avdet
  core/box.cc
  core/dataset.cc
  core/split.cc
  io/atomic_file.cc
  io/coco_reader.cc
  io/ground_truth_reader.cc
  io/json_input.cc
  io/mapped_file.cc
  io/splits_reader.cc
  io/voc_reader.cc
  metrics/assignment.cc
  metrics/average_precision.cc
  metrics/center_distance.cc
  metrics/center_distance_matrix.cc
  metrics/evaluation.cc
  metrics/iou.cc
  metrics/matching.cc
  metrics/protocol.cc
  report/score_report.cc
)
add_library(avdet::avdet ALIAS avdet)
target_include_directories(avdet PUBLIC ${AVDET_INCLUDE_ROOT})
target_include_directories(avdet SYSTEM PRIVATE ${DLIB_INCLUDE_DIR})
target_link_libraries(avdet PUBLIC nlohmann_json::nlohmann_json simdjson::simdjson
                      PRIVATE pugixml::pugixml)

add_executable(avdet_cli
  cli/huge_page_new.cc
  cli/main.cc
  cli/score_command.cc
)
set_target_properties(avdet_cli PROPERTIES OUTPUT_NAME avdet RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(avdet_cli PRIVATE avdet::avdet CLI11::CLI11)
