// AP of a baseline's per-frame boxes against a ground truth keyed like its
// frames (frames the ground truth does not list are not scored), and the
// plain OpenCV scripts of the real footage's reference figures
// (tests/data/realdata/README.md), which set the floors of the baselines.
#pragma once

#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/dataset.h"

namespace avdet::testing {

// The plain scripts on frames in order, one box list per frame: a 3 x 3
// opening, a 9 x 9 closing, 8-connected components of at least 100 pixels
// scored by their area, on the mask of
//   - PlainAbsdiff: the absolute difference of consecutive grey frames
//     above 25 (the first frame has no boxes);
//   - PlainMog2: BackgroundSubtractorMOG2 (history 200, shadows off) fed
//     the colour frames.
std::vector<std::vector<Detection>> PlainAbsdiff(const std::vector<std::string>& frames);
std::vector<std::vector<Detection>> PlainMog2(const std::vector<std::string>& frames);

double ApOfRun(const GroundTruthSet& gt, const std::vector<std::string>& keys,
               const std::vector<std::vector<Detection>>& boxes, double iou = 0.1);

}  // namespace avdet::testing
