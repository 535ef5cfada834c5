// The background-subtraction baseline (beyond the paper: the classical
// method a user would try after frame differencing): OpenCV's
// BackgroundSubtractorMOG2 (default) or KNN fed the frames of a sequence in
// order, its foreground mask (shadows, when detected, counted as
// background), a morphological opening then closing, connected components
// and one box per component above a minimum area.
//
// Score: the component's area in thousands of reference-frame pixels, so
// that across frames and scenes whole vehicles rank above specks of
// swaying leaves (AP pools every image).
//
// Sizes (open, close, min_area, scale) are in pixels of a frame
// `ref_height` high and carry over to any frame size (FrameUnits in
// components.h).
//
// State: the model learns from every frame it is given. A sequence starts
// with a fresh model; the frames before the first scored one warm it up
// (with frames from a directory or video every frame is given in order;
// in the dataset layout the frames between two test images are fed too).
// Boxes of the first `warmup` frames of a sequence may be dropped (none by
// default: measured, MOG2's mask after one frame already scores as well as
// after ten, and footage that annotates every frame scores them).
//
// Camera motion (compensate_camera, `--camera-motion`): each frame is
// warped onto an anchor frame (the sequence's first) by a homography, the
// product of frame-to-frame homographies fitted by RANSAC to corners
// tracked with pyramidal Lucas-Kanade (at the working scale); the model sees the warped
// frames, and the foreground is warped back, cleared where the frame does
// not cover the anchor. A camera that pans on leaves the anchor's view:
// when less than kMinAnchorCover of a frame is still in it, that frame
// becomes the anchor and the model starts afresh.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include <vector>

#include "avdet/baselines/components.h"
#include "avdet/core/box.h"
#include "avdet/core/parameters.h"

namespace avdet::baselines {

struct BgSubOptions {
  bool knn = false;            // KNN instead of MOG2
  int history = 200;           // frames the model remembers (OpenCV's history)
  // MOG2: squared Mahalanobis distance for a pixel to match the model
  // (varThreshold, OpenCV's 16); KNN: squared distance (dist2Threshold, 400).
  // 0: the method's own default.
  double model_threshold = 0;
  bool shadows = false;        // detect shadows (marked, then dropped from the mask)
  double learning_rate = -1;   // per frame in [0, 1]; -1: OpenCV's automatic 1 / min(frames, history)
  int open = 3;                // opening kernel (reference pixels), drops specks
  int close = 5;               // closing kernel (reference pixels), joins a vehicle's parts; chosen with blob (real-footage.md)
  int min_area = 100;          // reference pixels
  // Frames of a sequence whose boxes are dropped; 0: none (the first frame
  // only learns). Chosen on CDnet, NGSIM US-101 and the synthetic scenes
  // (results/baselines/real-footage.md): 10 gave nothing anywhere and took
  // 3 s of scored frames from the 3 fps NGSIM footage.
  int warmup = 0;
  bool compensate_camera = false;  // warp frames onto the sequence's first (above)
  // Work on the frames resized to this share of the reference height
  // (INTER_AREA, never enlarged); kernels and the minimum area scale with
  // it and boxes are scaled back.
  double scale = 1.0;
  // The frame height the sizes above are stated for (pixels); 0: they are
  // the frame's own pixels and `scale` resizes the frame itself.
  double ref_height = kDefaultRefHeight;
  // Sizes that follow the footage (components.h MovingBlobs): each
  // sequence's ref_height from its typical moving blob, which is `blob`
  // reference pixels high; 0: ref_height as it is. 40 was chosen leaving
  // one sequence out at a time over CDnet highway, NGSIM US-101 1 and 2 and
  // the synthetic static scenes (results/baselines/real-footage.md).
  double blob = 40;
  // Fused neighbours (components.h SplitAlongValleys): cores at this share
  // of a component's deepest point seed the parts it is cut into; 0: off.
  double split = 0;

  // Every numeric field above, for --set and `avdet tune` (core/parameters.h).
  static std::span<const Parameter<BgSubOptions>> ParameterTable();
  bool IsValid(std::string* error) const;  // the table's ranges
};

inline constexpr double kMinAnchorCover = 0.4;  // chosen over 0.1-0.8 on the moving sequences (results/baselines/real-footage.md)

// One sequence's background model.
class BackgroundSubtraction {
 public:
  explicit BackgroundSubtraction(const BgSubOptions& options);
  // Feeds a frame (8-bit BGR or grey); the boxes of its foreground, or none
  // during the warm-up.
  std::vector<Detection> Apply(const cv::Mat& frame);
  // Feeds a frame without boxing it (frames between scored ones).
  void Learn(const cv::Mat& frame);
  int FramesSeen() const { return frames_; }
  // Compensating: the times the model started afresh from a new view.
  int Anchors() const { return anchors_; }

 private:
  // The frame at the working scale, warped onto the first when
  // compensating; *coverage (compensating only) is where it covers it.
  cv::Mat Prepare(const cv::Mat& frame, cv::Mat* coverage);
  cv::Mat Foreground(const cv::Mat& frame);

  BgSubOptions options_;
  FrameUnits units_;  // of the sequence's first frame
  cv::Mat previous_gray_;   // compensating: the last frame, unwarped
  cv::Matx33d to_first_ = cv::Matx33d::eye();  // compensating: last frame -> first frame
  cv::Ptr<cv::BackgroundSubtractor> model_;
  int frames_ = 0;
  int anchors_ = 0;
};

}  // namespace avdet::baselines
