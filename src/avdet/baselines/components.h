// Binary masks to boxes: one box per 8-connected component of at least
// `min_area` pixels, scored by the mean of `strength` over the component,
// its sum, or its maximum (the heatmap baseline), scaled back by `scale` when the mask was
// computed on a resized image.
#pragma once

#include <opencv2/core.hpp>

#include <utility>
#include <vector>

#include "avdet/core/box.h"
#include "avdet/core/parameters.h"

namespace avdet::baselines {

// The largest morphology kernel a parameter may ask for, in pixels.
inline constexpr int kMaxKernelPixels = 4096;

enum class ComponentScore { kMean, kSum, kMax };

std::vector<Detection> ComponentsToBoxes(const cv::Mat& mask, const cv::Mat& strength, int min_area,
                                         ComponentScore score = ComponentScore::kMean, double scale = 1.0);

// Components that join several blobs (adjacent vehicles fused by the
// closing) cut apart along their valleys: the cores of each component,
// where its distance transform reaches `depth` (in (0, 1)) of its maximum,
// are seeds, every pixel goes to its nearest seed, and a one-pixel cut
// separates the seeds' regions. A component with one core is unchanged;
// depth 0 returns the mask as it is.
cv::Mat SplitAlongValleys(const cv::Mat& mask, double depth);

// `size` scaled by `s`, at least one pixel each way (a frame of a few pixels
// at a small working scale still has one).
cv::Size ScaledSize(cv::Size size, double s);

// Sizes that carry over between frame sizes. A baseline's size parameters
// (kernels, minimum areas, magnitudes in pixels, its working scale) are
// stated for a frame `ref_height` pixels high (400 by default: the paper's
// 1200 x 400 frames); on a frame H pixels high a length of L reference
// pixels is L * H / ref_height frame pixels and an area A is A * (H /
// ref_height)^2. With ref_height 0 they are the frame's own pixels.
//
// A working scale `scale` (the share of the reference height at which the
// baseline works) resizes a frame H high to scale * ref_height rows, never
// up: scale' = min(1, scale * ref_height / H).
struct FrameUnits {
  double frame = 1;  // frame pixels per reference pixel (H / ref_height)
  double resize = 1; // working pixels per frame pixel (scale', <= 1)
  double work = 1;   // working pixels per reference pixel (frame * resize)

  // For a frame `height` pixels high.
  static FrameUnits ForFrame(int height, double ref_height, double scale);

  // An odd kernel at the working scale for `size` reference pixels (0 stays
  // 0, at least 1 otherwise).
  int Kernel(int size) const;
  // An area in working pixels for `area` reference pixels, at least 1.
  int Area(int area) const;
};

// Sizes that follow the footage rather than the frame height. Vehicles of
// one frame height differ in size from one camera to another (CDnet's
// highway: 30 rows of 240; NGSIM US-101: 23 rows of 480), and kernels,
// areas and working scales that fit one fuse or fragment the other. With a
// baseline's `blob` > 0 its sizes are in reference pixels where the
// footage's typical moving blob is `blob` high: each sequence's
// ref_height becomes H * blob / h, h the blob height measured on it by
// MeasureMovingBlobs (no labels: absolute differences of up to
// kBlobSamplePairs of its frame pairs, spread evenly). A sequence where too
// little moves keeps ref_height.
struct MovingBlobs {
  size_t pairs = 0;   // frame pairs measured
  size_t blobs = 0;   // components counted
  double area = 0;    // their pixels, in all
  double height = 0;  // area-weighted median component height, frame pixels; 0: too little moves
};
inline constexpr size_t kBlobSamplePairs = 24;
// Adds the moving components of one pair (8-bit BGR or grey frames of one
// size): 3 x 3 blur, |difference| above 25 grey levels, 8-connected
// components of 4 pixels or more.
class MovingBlobMeter {
 public:
  void Add(const cv::Mat& previous, const cv::Mat& current);
  // The measurement; height 0 when fewer than 8 components or 64 pixels moved.
  MovingBlobs Result() const;

 private:
  size_t pairs_ = 0;
  std::vector<std::pair<int, int>> blobs_;  // (height, area)
};
// The ref_height for a sequence of frames `rows` high whose blobs measure
// `blobs` with a baseline's `blob` (> 0) and `ref_height` (the fallback).
double FootageRefHeight(int rows, const MovingBlobs& blobs, double blob, double ref_height);
// Which of a sequence's `pairs` pairs to measure: up to kBlobSamplePairs, evenly spread.
std::vector<size_t> BlobSampleIndices(size_t pairs);

// The largest ref_height a parameter may ask for, in pixels.
inline constexpr double kMaxRefHeight = 1e5;
inline constexpr double kDefaultRefHeight = 400;

// The parameter-table rows the size-aware baselines share (core/parameters.h).
inline constexpr ParameterSpec kRefHeightSpec = {
    "ref_height", ParameterType::kReal, 0, kMaxRefHeight, false, "pixels",
    "frame height the sizes are stated for (they scale with the frame's; 0: the frame's own pixels)"};
inline constexpr ParameterSpec kBlobSpec = {
    "blob", ParameterType::kReal, 0, kMaxRefHeight, false, "ref. pixels",
    "sizes follow the footage: its typical moving blob, measured without labels, is this many reference pixels high "
    "(0: sizes follow the frame height, ref_height)"};
inline constexpr ParameterSpec kSplitSpec = {
    "split", ParameterType::kReal, 0, 0.95, false, "",
    "cut fused components along their valleys: seeds where the distance transform reaches this share of its peak "
    "(0: off)"};

}  // namespace avdet::baselines
