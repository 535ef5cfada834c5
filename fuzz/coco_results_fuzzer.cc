// COCO results JSON (io/coco_reader.h) against a fixed ground truth of
// three images (ids 1-3, file names a.jpg, b.jpg, scene/img_3_300.jpg),
// then scored under every protocol.
#include <string_view>

#include "avdet/core/split.h"
#include "avdet/io/coco_reader.h"
#include "avdet/metrics/evaluation.h"
#include "fuzz_input.h"

namespace {

const avdet::GroundTruthSet& GroundTruth() {
  static const avdet::GroundTruthSet gt = [] {
    constexpr std::string_view kGt = R"({"images": [{"id": 1, "file_name": "a.jpg"}, {"id": 2, "file_name": "b.jpg"},
      {"id": 3, "file_name": "scene/img_3_300.jpg"}],
      "annotations": [{"id": 1, "image_id": 1, "bbox": [10, 10, 20, 20], "category_id": 1},
                      {"id": 2, "image_id": 1, "bbox": [15, 12, 20, 18], "category_id": 1},
                      {"id": 3, "image_id": 3, "bbox": [0, 0, 0, 0], "category_id": 1},
                      {"id": 4, "image_id": 2, "bbox": [5, 5, 1, 1], "iscrowd": 1, "category_id": 1}],
      "categories": [{"id": 1, "name": "car"}]})";
    const std::string path =
        avdet::fuzz::WriteInput(reinterpret_cast<const uint8_t*>(kGt.data()), kGt.size(), "gt.json");
    return avdet::ReadCocoGroundTruth(path);
  }();
  return gt;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const avdet::GroundTruthSet& gt = GroundTruth();
  const std::string path = avdet::fuzz::WriteInput(data, size, "pred.json");
  return avdet::fuzz::Accept([&] {
    avdet::ResultsReadOptions read;
    read.drop_unknown_images = size > 0 && (data[0] & 1);
    const avdet::PredictionSet preds = avdet::ReadCocoResults(path, gt, read);
    for (avdet::Protocol protocol : {avdet::Protocol::kCoco, avdet::Protocol::kVoc, avdet::Protocol::kVoc11}) {
      avdet::EvaluationOptions options;
      options.protocol = protocol;
      options.num_threads = 1;
      avdet::Evaluate(preds, gt, {avdet::FullSplit()}, options);
    }
  });
}
