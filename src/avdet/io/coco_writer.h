// COCO results JSON ("detection results" in the COCO format), the file
// pycocotools' COCO.loadRes, `avdet score` and every COCO evaluator read.
//
// One array, one object per detection, members in the order detectron2's
// instances_to_coco_json and Ultralytics' save_json write them:
//   [{"image_id": "street01/000123", "category_id": 3,
//     "bbox": [x, y, w, h], "score": 0.87}, ...]
// image_id is the image's key (a string, as the Freiburg keys are; the
// readers accept strings and integers alike); bbox is in pixels, top-left
// corner, width and height, written with the shortest decimal form that
// reads back to the same double. The array is written in the order given.
//
// Edge cases: an empty list writes "[]"; a non-finite coordinate or score
// (which JSON cannot hold) throws std::invalid_argument naming the detection.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "avdet/core/box.h"

namespace avdet {

struct CocoResult {
  std::string image_id;     // the image's key
  int64_t category_id = 1;  // the class id as the predictions file names it
  Box bbox;                 // x, y, w, h in pixels
  double score = 1.0;
};

// The whole file's text, ending in a newline.
std::string CocoResultsJson(const std::vector<CocoResult>& results);

// Writes CocoResultsJson(results) to `path` atomically (WriteFileAtomically).
void WriteCocoResultsFile(const std::string& path, const std::vector<CocoResult>& results);

}  // namespace avdet
