// COCO ground truth and COCO results (predictions) JSON.
//
// Ground truth (ReadCocoGroundTruth): an object with
//   images:      [{id: int, file_name?: str, width?: int, height?: int}]
//   annotations: [{image_id: int, bbox: [x, y, w, h], iscrowd?: 0|1,
//                  category_id?: int, ...}]
//   categories?: [{id: int, name: str}]
// Image ids must be unique. An image's key is its file_name without
// extension (its id as text when file_name is absent). iscrowd boxes are
// ignored crowd regions. Annotations whose category name is not in
// `class_names` are dropped (an empty list keeps every annotation).
// Boxes need finite numbers within +-1e9 pixels (kMaxCoordinate) and
// w, h >= 0; image width and height are whole pixels from 0 to 1,000,000.
// Images come out sorted by id.
//
// Results (ReadCocoResults): an array of
//   {image_id: int | str, bbox: [x, y, w, h], score: number, category_id?: int}
// An integer image_id names a COCO image id; a string names an image key
// (a VOC key "<scene>/img_<n>_<t>", or a COCO file_name with or without its
// extension). Every prediction counts as the one class "vehicle". A
// prediction for an image the ground truth does not hold is an error, or,
// with drop_unknown_images, dropped and counted.
#pragma once

#include <string>
#include <vector>

#include "avdet/core/dataset.h"
#include "avdet/io/json_input.h"

namespace avdet {

struct CocoReadOptions {
  // Category names that are vehicles; empty: every category is.
  std::vector<std::string> class_names;
};

GroundTruthSet ReadCocoGroundTruth(const std::string& path, const CocoReadOptions& options = {});

struct ResultsReadOptions {
  // Drop predictions whose image is not in the ground truth (counted in
  // PredictionSet::num_dropped_unknown) instead of failing.
  bool drop_unknown_images = false;
};

PredictionSet ReadCocoResults(const std::string& path, const GroundTruthSet& gt,
                              const ResultsReadOptions& options = {});

// A COCO [x, y, w, h] array of four finite numbers with w, h >= 0.
Box ReadCocoBox(JsonInput& input, simdjson::ondemand::value value, const JsonPath& where);

}  // namespace avdet
