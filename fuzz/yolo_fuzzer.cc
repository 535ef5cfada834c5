// YOLO text inputs (io/yolo_reader.h): a names file (data.yaml or
// classes.txt, by the first byte) and a prediction file in a directory.
#include <filesystem>

#include "avdet/io/yolo_reader.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool yaml = size > 0 && (data[0] & 1);
  const std::string names = avdet::fuzz::WriteInput(data, size, yaml ? "data.yaml" : "classes.names");
  avdet::fuzz::Accept([&] { avdet::ReadYoloNames(names); });
  // The same bytes as the one prediction file of a directory of its own.
  std::filesystem::create_directories(std::filesystem::path(names).parent_path() / "pred");
  const std::string file = avdet::fuzz::WriteInput(data, size, "pred/a.txt");
  return avdet::fuzz::Accept([&] { avdet::ReadYoloPredictionDirectory(std::filesystem::path(file).parent_path().string()); });
}
