// COCO ground truth and COCO results (predictions) JSON.
//
// Ground truth (ReadCocoGroundTruth): an object with
//   images:      [{id: int, file_name?: str, width?: int, height?: int}]
//   annotations: [{image_id: int, bbox: [x, y, w, h], iscrowd?: 0|1,
//                  category_id?: int, area?: number, id?: int, ...}]
//   categories?: [{id: int, name: str}]
// Image ids must be unique. An image's key is its file_name without
// extension (its id as text when file_name is absent). iscrowd boxes are
// ignored crowd regions. Every annotation is kept, labelled with its
// category: GroundTruthSet::class_names holds the category names in the
// order of "categories" (ids as text when the file has no categories), and
// an annotation whose category_id is not listed there is an error; one
// without category_id has no label. `area` is kept for COCO's area ranges.
// An annotation id of 0 adds a note (pycocotools never matches such a box).
// Boxes need finite numbers within +-1e9 pixels (kMaxCoordinate) and
// w, h >= 0; image width and height are whole pixels from 0 to 1,000,000.
// Images come out sorted by id.
//
// Results (ReadCocoResults): an array of
//   {image_id: int | str, bbox: [x, y, w, h], score: number,
//    category_id?: int, file_name?: str}
// The image is found by the rules of image_keys.h (id, key, stem, numeric
// stem, Ultralytics' file_name member). A prediction's category_id is named
// through `categories` (categories.h); an id the source does not know is an
// error that lists the ids it knows. Without `categories`, or without a
// category_id, a prediction has no label. A prediction for an image the
// ground truth does not hold is an error, or, with drop_unknown_images,
// dropped and counted.
#pragma once

#include <string>
#include <vector>

#include "avdet/core/dataset.h"
#include "avdet/io/categories.h"

namespace avdet {

class JsonInput;  // io/json_input.h

GroundTruthSet ReadCocoGroundTruth(const std::string& path);

struct ResultsReadOptions {
  // Drop predictions whose image is not in the ground truth (counted in
  // PredictionSet::num_dropped_unknown) instead of failing.
  bool drop_unknown_images = false;
  // Names of category ids; nullptr: predictions carry no label.
  const CategoryNames* categories = nullptr;
};

PredictionSet ReadCocoResults(const std::string& path, const GroundTruthSet& gt,
                              const ResultsReadOptions& options = {});

// The same from a results file already opened (on any thread, with
// JsonInput::kOwnParser): the walk that needs the ground truth. `input` is
// consumed.
PredictionSet ReadCocoResults(JsonInput& input, const GroundTruthSet& gt, const ResultsReadOptions& options = {});

}  // namespace avdet
