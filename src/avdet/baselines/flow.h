// The optical-flow baseline (Sec. V-A): dense flow between consecutive
// frames, a threshold on its magnitude, connected components, one box per
// component above a minimum area, scored by the component's mean flow
// magnitude in pixels.
//
// Backends: OpenCV's DIS (presets ultrafast, fast, medium), Farneback, TV-L1
// (opencv-contrib's optflow), and precomputed flow from Middlebury .flo files
// (what RAFT and most learned models write), looked up by the frame's key.
//
// Beyond the paper: with compensate_camera, a homography is fitted to the
// flow by RANSAC (on a grid of samples) and the flow it explains, the camera
// motion, is subtracted before thresholding; the residual is what moves
// against the background.
//
// Score (`mass`, default): the component's summed flow magnitude in
// thousands of pixel-pixels (sum / 1000, magnitudes and areas in
// reference-frame pixels, components.h), so large coherent movers rank
// above small flow errors at any frame size; or (`mass = 0`) its mean flow
// magnitude in reference pixels.
//
// Sizes (magnitude, close, min_area, box_scale, ransac_threshold) are in
// pixels of a frame `ref_height` high and carry over to any frame size
// (FrameUnits in components.h): on 320 x 240 frames the threshold of 1.7
// pixels is 1.02 frame pixels.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avdet/baselines/components.h"
#include "avdet/core/box.h"
#include "avdet/core/parameters.h"

namespace avdet::baselines {

// The most pixels a frame is enlarged to for its flow (four 1200 x 400
// frames' worth).
inline constexpr double kMaxFlowWorkPixels = 4 * 1200 * 400;

enum class FlowBackend { kDisUltrafast, kDisFast, kDisMedium, kFarneback, kTvl1, kFloFiles };
std::string_view FlowBackendName(FlowBackend backend);
std::optional<FlowBackend> FlowBackendFromName(std::string_view name);

struct FlowOptions {
  FlowBackend backend = FlowBackend::kDisMedium;  // chosen by AP on the synthetic dataset
  std::string flo_dir;           // kFloFiles: <flo_dir>/<key>.flo (keys may hold '/')
  // Reference pixels per frame pair. 1.7 was chosen by AP on the synthetic
  // dataset (1.5-2.0 within 0.003 of each other there) and 320 x 240 footage
  // (results/baselines/real-footage.md).
  double magnitude = 1.7;
  int close = 9;                 // closing kernel (reference pixels)
  int min_area = 150;            // reference pixels
  // The magnitude is resized to this share of the reference height
  // (INTER_AREA, never enlarged) before it is thresholded and labelled;
  // boxes fall on a grid of frame pixels per working pixel.
  double box_scale = 0.5;
  bool mass = true;              // score by summed (true) or mean (false) magnitude
  bool compensate_camera = false;
  double ransac_threshold = 1.0; // reference pixels, for the camera-motion homography
  // The frame height the sizes above are stated for (pixels); 0: they are
  // the frame's own pixels.
  double ref_height = kDefaultRefHeight;
  // Sizes that follow the footage (components.h MovingBlobs): each
  // sequence's ref_height from its typical moving blob, which is `blob`
  // reference pixels high; 0: ref_height as it is.
  double blob = 0;
  // The flow is computed on the frames resized to flow_scale * ref_height
  // rows (reduced or enlarged, but never enlarged past kMaxFlowWorkPixels;
  // not with ref_height 0) and carried back to frame pixels: DIS's patches
  // and pyramid are fixed in pixels, so the flow of one scene would
  // otherwise change with the frame size.
  double flow_scale = 1.0;
  // Fused neighbours (components.h SplitAlongValleys): cores at this share
  // of a component's deepest point seed the parts it is cut into; 0: off.
  double split = 0;
  // Dense traffic. DIS fills its flow into the road between bumper-to-bumper
  // vehicles and joins them. A sequence (of a run, RunBaseline) whose frames
  // hold `dense_blobs` moving blobs per measured pair or more
  // (components.h MovingBlobMeter, no labels; 0: never) is run with
  // gate_by_difference set: the flow counts only where the frames differ by
  // more than `difference` grey levels (3 x 3 blurred), with closing
  // `dense_close` and box_scale `dense_box_scale`. Where the camera is
  // compensated, the previous frame is warped onto the current one first
  // (camera_motion.h) and the blobs are those of the compensated
  // differences. Chosen leaving one NGSIM sequence out
  // (results/baselines/real-footage.md).
  double dense_blobs = 60;
  double difference = 30;
  int dense_close = 3;
  double dense_box_scale = 1;
  bool gate_by_difference = false;  // set per sequence by RunBaseline (above)

  // The numeric fields, for --set and `avdet tune` (core/parameters.h).
  static std::span<const Parameter<FlowOptions>> ParameterTable();
  // The table's ranges, and a directory for the flo backend.
  bool IsValid(std::string* error) const;
};

// Dense flow from `previous` to `current` (CV_32FC2), with the backend.
cv::Mat ComputeFlow(const cv::Mat& previous, const cv::Mat& current, const FlowOptions& options);

// A Middlebury .flo file (io/flo_file.h) as CV_32FC2, and back.
cv::Mat ReadFloMat(const std::string& path);
void WriteFloMat(const std::string& path, const cv::Mat& flow);

// The flow minus the camera motion a RANSAC homography explains.
cv::Mat RemoveCameraMotion(const cv::Mat& flow, double ransac_threshold);

// Per-pixel flow magnitude (CV_32F) after the options' compensation.
cv::Mat FlowMagnitude(const cv::Mat& flow, const FlowOptions& options);

std::vector<Detection> FlowBoxes(const cv::Mat& magnitude, const FlowOptions& options);

// `magnitude` (frame pixels) zero where the two frames (BGR) do not differ
// by options.difference (above); itself unless gate_by_difference.
cv::Mat GateByDifference(const cv::Mat& magnitude, const cv::Mat& previous, const cv::Mat& current,
                         const FlowOptions& options);

}  // namespace avdet::baselines
