// Ground truth from either source: a directory is read as a tree of Pascal
// VOC XML files (voc_reader.h), a file as COCO ground-truth JSON
// (coco_reader.h).
#pragma once

#include <string>
#include <vector>

#include "avdet/core/dataset.h"

namespace avdet {

GroundTruthSet ReadGroundTruth(const std::string& path,
                               const std::vector<std::string>& class_names = {});

}  // namespace avdet
