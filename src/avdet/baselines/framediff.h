// The frame-differencing baseline (Sec. V-A): grayscale, absolute
// difference of consecutive frames, a threshold, morphological closing and
// opening, connected components, one box per component above a minimum
// area. Score (`mass`, default): the component's summed absolute
// difference in thousands of fully changed pixels (sum / 255 / 1000), so
// large moving regions rank above small flickers; or (`mass = 0`) its mean
// absolute difference divided by 255, in [0, 1].
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/parameters.h"

namespace avdet::baselines {

struct FrameDiffOptions {
  double threshold = 25;  // grey levels (0-255) of absolute difference; tuned on the synthetic static scenes
  int blur = 5;           // Gaussian blur kernel before differencing (odd; 0: none), against sensor noise
  int close = 25;         // closing kernel (pixels), joins a vehicle's parts
  int open = 3;           // opening kernel (pixels), drops specks
  int min_area = 150;     // pixels
  bool mass = true;       // score by summed (true) or mean (false) difference
  // Work on the frames resized by this factor (INTER_AREA); kernels and the
  // minimum area scale with it and boxes are scaled back, so their corners
  // fall on a grid of 1 / scale pixels. The default, 0.25, scores the same
  // AP on the synthetic static scenes as full resolution (0.9835 at IoU 0.1,
  // 0.2 and 0.3) at four times the speed (results/baselines/).
  double scale = 0.25;

  // Every numeric field above, for --set and `avdet tune` (core/parameters.h).
  static std::span<const Parameter<FrameDiffOptions>> ParameterTable();
  // The table's ranges, and blur 0 or odd.
  bool IsValid(std::string* error) const;
};

std::vector<Detection> FrameDiffBoxes(const cv::Mat& previous, const cv::Mat& current,
                                      const FrameDiffOptions& options);

// The same in two steps, so that a sequence prepares each frame once:
// grayscale, resized by `scale`, blurred.
cv::Mat FrameDiffPrepare(const cv::Mat& frame, const FrameDiffOptions& options);
std::vector<Detection> FrameDiffBoxesPrepared(const cv::Mat& previous, const cv::Mat& current,
                                              const FrameDiffOptions& options);

}  // namespace avdet::baselines
