#include "ap_of_run.h"

#include <optional>

#include "avdet/core/split.h"
#include "avdet/metrics/evaluation.h"

namespace avdet::testing {

double ApOfRun(const GroundTruthSet& gt, const std::vector<std::string>& keys,
               const std::vector<std::vector<Detection>>& boxes, double iou) {
  std::vector<Detection> flat;
  std::vector<uint32_t> image_of;
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::optional<size_t> image = gt.FindByKey(keys[i]);
    if (!image) continue;
    for (const Detection& d : boxes[i]) {
      flat.push_back(d);
      image_of.push_back(static_cast<uint32_t>(*image));
    }
  }
  PredictionSet preds;
  preds.Assign(gt.NumImages(), flat, image_of);
  EvaluationOptions options;
  options.iou_thresholds = {iou};
  return *Evaluate(preds, gt, {FullSplit()}, options).splits[0].ap[0].ap;
}

}  // namespace avdet::testing
