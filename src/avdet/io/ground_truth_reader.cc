#include "avdet/io/ground_truth_reader.h"

#include <filesystem>
#include <stdexcept>

#include "avdet/core/error.h"
#include "avdet/io/coco_reader.h"
#include "avdet/io/voc_reader.h"
#include "avdet/io/yolo_reader.h"

namespace avdet {

bool IsYoloLabelDirectory(const std::string& path, const GroundTruthReadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return false;
  if (!options.yolo_names.empty() || !options.images_dir.empty()) return true;
  bool txt = false;
  for (auto it = fs::directory_iterator(path, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const fs::path extension = it->path().extension();
    if (extension == ".xml") return false;
    if (extension == ".txt" && it->path().filename() != "classes.txt") txt = true;
  }
  if (!txt) return false;
  // A VOC tree keeps its XML files in scene folders and may hold a stray
  // text file at its root: any XML file below makes it VOC.
  for (auto it = fs::recursive_directory_iterator(path, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->path().extension() == ".xml") return false;
  }
  return true;
}

namespace {

// Throws for a path that is neither a directory nor a file to read as COCO.
bool IsCocoFile(const std::string& path, const GroundTruthReadOptions& options) {
  if (path.empty()) throw std::invalid_argument("no ground-truth path given");
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return false;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "", "no such file or directory");
  if (!options.yolo_names.empty() || !options.images_dir.empty()) {
    throw InputError(path, "", "--yolo-names and --images apply to a YOLO labels directory, not a file");
  }
  return true;
}

}  // namespace

GroundTruthSet ReadGroundTruth(const std::string& path, const GroundTruthReadOptions& options) {
  if (IsCocoFile(path, options)) return ReadCocoGroundTruth(path);
  if (IsYoloLabelDirectory(path, options)) {
    return ReadYoloLabels(path, YoloReadOptions{options.images_dir, options.yolo_names});
  }
  return ReadVocDirectory(path);
}

std::unique_ptr<CocoGroundTruthParse> StartCocoGroundTruthParse(const std::string& path,
                                                                const GroundTruthReadOptions& options) {
  if (!IsCocoFile(path, options)) return nullptr;
  return std::make_unique<CocoGroundTruthParse>(path);
}

}  // namespace avdet
