#include "avdet/io/ground_truth_reader.h"

#include <filesystem>

#include "avdet/core/error.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/voc_reader.h"

namespace avdet {

GroundTruthSet ReadGroundTruth(const std::string& path,
                               const std::vector<std::string>& class_names) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return ReadVocDirectory(path, VocReadOptions{class_names});
  }
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "", "no such file or directory");
  return ReadCocoGroundTruth(path, CocoReadOptions{class_names});
}

}  // namespace avdet
