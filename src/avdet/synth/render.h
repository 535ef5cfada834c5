// Rendering the synthetic scene's frames (OpenCV drawing), and the boxes of
// the moving vehicles in them, which are the ground truth.
#pragma once

#include <opencv2/core.hpp>

#include <vector>

#include "avdet/core/box.h"
#include "avdet/synth/scene.h"

namespace avdet::synth {

// A moving vehicle as it appears in one frame.
struct FrameObject {
  int vehicle_id = 0;
  Box box;                       // clipped to the image
  double visible_fraction = 1;   // share of its width inside the image
  bool truncated = false;        // cut by the image border
};

// Ground truth counts a moving vehicle when at least this share of it is in
// view and its box is at least 8 x 6 pixels.
inline constexpr double kMinVisibleFraction = 0.3;

// The moving vehicles of `frame` that count as ground truth, far to near.
std::vector<FrameObject> MovingVehiclesInFrame(const Scene& scene, int frame);

// The boxes of the parked vehicles in view in `frame` (no ground truth:
// they do not move), for the ideal detector's output the dataset ships.
std::vector<Box> ParkedVehiclesInFrame(const Scene& scene, int frame);

class FrameRenderer {
 public:
  explicit FrameRenderer(const Scene& scene);
  // The frame as an 8-bit BGR image of the camera's size.
  cv::Mat Render(int frame) const;

 private:
  const Scene& scene_;
  cv::Mat canvas_;   // the static background, seen from the rest pose, with margins
  int margin_ = 160;
};

// A contact sheet: the given frames, ground-truth boxes drawn, tiled in
// two columns at half size.
cv::Mat ContactSheet(const Scene& scene, const FrameRenderer& renderer,
                     const std::vector<int>& frames);

}  // namespace avdet::synth
