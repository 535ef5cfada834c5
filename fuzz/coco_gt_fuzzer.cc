// COCO ground truth JSON (io/coco_reader.h), then scored with its own boxes
// as predictions: every box the reader accepts must be one the metrics take.
#include "avdet/core/split.h"
#include "avdet/io/coco_reader.h"
#include "avdet/metrics/evaluation.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = avdet::fuzz::WriteInput(data, size, "gt_coco.json");
  return avdet::fuzz::Accept([&] {
    const avdet::GroundTruthSet gt = avdet::ReadCocoGroundTruth(path);
    std::vector<avdet::Detection> boxes;
    std::vector<uint32_t> image_of;
    for (size_t i = 0; i < gt.NumImages(); ++i) {
      for (const avdet::Detection& d : gt.BoxesOf(i)) {
        boxes.push_back(d);
        image_of.push_back(static_cast<uint32_t>(i));
      }
    }
    avdet::PredictionSet preds;
    preds.Assign(gt.NumImages(), boxes, image_of);
    avdet::EvaluationOptions options;
    options.num_threads = 1;
    avdet::Evaluate(preds, gt, {avdet::FullSplit()}, options);
  });
}
