// YOLO prediction files (`yolo predict save_txt save_conf`: one
// `class cx cy w h conf` row per box, normalised by the image's width and
// height) as a PredictionSet against ground truth.
//
// A file `<stem>.txt` belongs to the ground-truth image found by the rules
// of image_keys.h for the key "<stem>"; its rows become pixel boxes with
// that image's width and height (x = (cx - w/2) W, w = w W, ...), which the
// ground truth must know (COCO width/height, VOC <size>, YOLO image
// headers). Rows keep the files' order (files by stem). A class index is
// named through `categories` (its ids are the indices); nullptr: no label.
#pragma once

#include <string>

#include "avdet/core/dataset.h"
#include "avdet/io/categories.h"

namespace avdet {

struct YoloPredictionReadOptions {
  // Drop the files whose image is not in the ground truth (counted).
  bool drop_unknown_images = false;
  // Names of class indices; nullptr: predictions carry no label.
  const CategoryNames* categories = nullptr;
};

PredictionSet ReadYoloPredictions(const std::string& dir, const GroundTruthSet& gt,
                                  const YoloPredictionReadOptions& options = {});

}  // namespace avdet
