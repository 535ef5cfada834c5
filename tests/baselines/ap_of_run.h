// AP of a baseline's per-frame boxes against a ground truth keyed like its
// frames (frames the ground truth does not list are not scored).
#pragma once

#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/dataset.h"

namespace avdet::testing {

double ApOfRun(const GroundTruthSet& gt, const std::vector<std::string>& keys,
               const std::vector<std::vector<Detection>>& boxes, double iou = 0.1);

}  // namespace avdet::testing
