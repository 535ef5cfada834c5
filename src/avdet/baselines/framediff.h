// The frame-differencing baseline (Sec. V-A): grayscale, absolute
// difference of consecutive frames, a threshold, morphological closing and
// opening, connected components, one box per component above a minimum
// area. Score (`mass`, default): the component's summed absolute
// difference in thousands of fully changed reference-frame pixels (sum /
// 255 / 1000, each pixel counted at the reference height, components.h), so
// large moving regions rank above small flickers at any frame size; or
// (`mass = 0`) its mean absolute difference divided by 255, in [0, 1].
//
// Sizes (blur, close, open, min_area, scale) are in pixels of a frame
// `ref_height` high and carry over to any frame size (FrameUnits in
// components.h): on 320 x 240 frames the 25-pixel closing is 15 pixels.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

#include "avdet/baselines/components.h"
#include "avdet/core/box.h"
#include "avdet/core/parameters.h"

namespace avdet::baselines {

struct FrameDiffOptions {
  double threshold = 25;  // grey levels (0-255) of absolute difference; tuned on the synthetic static scenes
  int blur = 5;           // Gaussian blur kernel before differencing (odd; 0: none), against sensor noise
  int close = 25;         // closing kernel (reference pixels), joins a vehicle's parts
  int open = 3;           // opening kernel (reference pixels), drops specks
  int min_area = 150;     // reference pixels
  bool mass = true;       // score by summed (true) or mean (false) difference
  // Work on the frames resized to this share of the reference height
  // (INTER_AREA; never enlarged); kernels and the minimum area scale with it
  // and boxes are scaled back, so their corners fall on a grid of frame
  // pixels per working pixel. The default, 0.25 (100 rows), scores the same
  // AP on the synthetic static scenes as full resolution (0.9835 at IoU 0.1,
  // 0.2 and 0.3) at four times the speed (results/baselines/).
  double scale = 0.25;
  // The frame height the sizes above are stated for (pixels); 0: they are
  // the frame's own pixels and `scale` resizes the frame itself.
  double ref_height = kDefaultRefHeight;
  // Sizes that follow the footage (components.h MovingBlobs): each
  // sequence's ref_height from its typical moving blob, which is `blob`
  // reference pixels high; 0: ref_height as it is. 190 was chosen leaving
  // one sequence out at a time over CDnet highway, NGSIM US-101 1 and 2 and
  // the synthetic static scenes (results/baselines/real-footage.md).
  double blob = 190;
  // Fused neighbours (components.h SplitAlongValleys): cores at this share
  // of a component's deepest point seed the parts it is cut into; 0: off.
  double split = 0;
  // Camera motion (camera_motion.h): the previous frame warped onto the
  // current one by the homography its tracked corners fit (at the working
  // scale), the difference taken only where both frames see the scene,
  // `close` working pixels in from the edge of the overlap. A pair the
  // estimate finds still is differenced as without it.
  bool compensate_camera = false;

  // Every numeric field above, for --set and `avdet tune` (core/parameters.h).
  static std::span<const Parameter<FrameDiffOptions>> ParameterTable();
  // The table's ranges, and blur 0 or odd.
  bool IsValid(std::string* error) const;
};

std::vector<Detection> FrameDiffBoxes(const cv::Mat& previous, const cv::Mat& current,
                                      const FrameDiffOptions& options);

// The same in two steps, so that a sequence prepares each frame once:
// grayscale, resized to the working scale, blurred, with its units. The
// two frames of a pair must be of one size.
struct FrameDiffFrame {
  cv::Mat gray;
  FrameUnits units;
};
FrameDiffFrame FrameDiffPrepare(const cv::Mat& frame, const FrameDiffOptions& options);
std::vector<Detection> FrameDiffBoxesPrepared(const FrameDiffFrame& previous, const FrameDiffFrame& current,
                                              const FrameDiffOptions& options);

}  // namespace avdet::baselines
