#include "avdet/baselines/bgsub.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/video/tracking.hpp>

#include <cmath>

#include "avdet/baselines/camera_motion.h"
#include "avdet/baselines/components.h"
#include "avdet/core/error.h"

namespace avdet::baselines {

namespace {

using BgSubParameter = Parameter<BgSubOptions>;
using T = ParameterType;
constexpr BgSubParameter kBgSubParameters[] = {
    {{"knn", T::kBoolean, 0, 1, false, "", "KNN (1) instead of MOG2 (0)"}, &BgSubOptions::knn},
    {{"history", T::kInteger, 1, 1e6, false, "frames", "frames the background model remembers"},
     &BgSubOptions::history},
    {{"model_threshold", T::kReal, 0, 1e6, false, "",
      "MOG2 varThreshold / KNN dist2Threshold (0: OpenCV's 16 / 400)"},
     &BgSubOptions::model_threshold},
    {{"shadows", T::kBoolean, 0, 1, false, "", "detect shadows and drop them from the mask"}, &BgSubOptions::shadows},
    {{"learning_rate", T::kReal, -1, 1, false, "per frame", "model update rate (-1: automatic)"},
     &BgSubOptions::learning_rate},
    {{"open", T::kInteger, 0, kMaxKernelPixels, false, "ref. pixels", "opening kernel, drops specks"}, &BgSubOptions::open},
    {{"close", T::kInteger, 0, kMaxKernelPixels, false, "ref. pixels", "closing kernel, joins a vehicle's parts"},
     &BgSubOptions::close},
    {{"min_area", T::kInteger, 1, 1e9, false, "ref. pixels", "smallest component kept"}, &BgSubOptions::min_area},
    {{"warmup", T::kInteger, 0, 1e6, false, "frames", "frames of a sequence whose boxes are dropped"},
     &BgSubOptions::warmup},
    {{"scale", T::kReal, 0, 1, true, "", "working scale, a share of ref_height (kernels and min_area scale with it)"},
     &BgSubOptions::scale},
    {kRefHeightSpec, &BgSubOptions::ref_height},
    {kBlobSpec, &BgSubOptions::blob},
    {kSplitSpec, &BgSubOptions::split},
};

}  // namespace

std::span<const Parameter<BgSubOptions>> BgSubOptions::ParameterTable() { return kBgSubParameters; }

bool BgSubOptions::IsValid(std::string* error) const {
  for (const BoundParameter& p : Bind(ParameterTable(), *this)) {
    if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "bgsub " + problem);
  }
  if (learning_rate < 0 && learning_rate != -1) {
    return Invalid(error, "bgsub learning_rate: expected -1 (automatic) or a rate in [0, 1]");
  }
  return true;
}

namespace {

cv::Ptr<cv::BackgroundSubtractor> MakeModel(const BgSubOptions& options) {
  if (options.knn) {
    return cv::createBackgroundSubtractorKNN(options.history, options.model_threshold > 0 ? options.model_threshold : 400.0,
                                             options.shadows);
  }
  return cv::createBackgroundSubtractorMOG2(options.history, options.model_threshold > 0 ? options.model_threshold : 16.0,
                                            options.shadows);
}

}  // namespace

BackgroundSubtraction::BackgroundSubtraction(const BgSubOptions& options) : options_(options), model_(MakeModel(options)) {}

namespace {

// The homography from `current` to `previous` (grey frames of one size):
// corners of `previous` tracked into `current` by pyramidal Lucas-Kanade,
// fitted by RANSAC; the identity when too few corners track.
cv::Matx33d CurrentToPrevious(const cv::Mat& previous, const cv::Mat& current) {
  std::vector<cv::Point2f> from, to;
  cv::goodFeaturesToTrack(previous, from, 400, 0.01, 8);
  if (from.size() < 8) return cv::Matx33d::eye();
  std::vector<unsigned char> found;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(previous, current, from, to, found, error);
  std::vector<cv::Point2f> a, b;
  for (size_t i = 0; i < from.size(); ++i) {
    if (found[i]) a.push_back(to[i]), b.push_back(from[i]);
  }
  if (a.size() < 8) return cv::Matx33d::eye();
  const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, 1.5, cv::noArray(), 2000, 0.995);
  if (h.empty()) return cv::Matx33d::eye();
  // A motion below half a pixel at every corner of the frame is taken as
  // none: products of such small errors would drift over a long sequence
  // from a camera that does not move.
  const cv::Matx33d m(h);
  const double largest = LargestCornerShift(m, previous.size());
  // A degenerate fit (a corner sent to infinity) is no motion estimate.
  return !std::isfinite(largest) || largest < 0.5 ? cv::Matx33d::eye() : m;
}

// Where the frame, warped by `to_anchor`, covers the anchor's view (255),
// less a margin: interpolation and the replicated border are not the scene.
cv::Mat Coverage(cv::Size size, const cv::Matx33d& to_anchor) {
  cv::Mat coverage;
  const cv::Mat ones(size, CV_8U, cv::Scalar(255));
  cv::warpPerspective(ones, coverage, cv::Mat(to_anchor), size, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::erode(coverage, coverage, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(9, 9)));
  return coverage;
}

}  // namespace

cv::Mat BackgroundSubtraction::Prepare(const cv::Mat& frame, cv::Mat* coverage) {
  // The units of the sequence's first frame (every frame has its size).
  if (frames_ == 0) units_ = FrameUnits::ForFrame(frame.rows, options_.ref_height, options_.scale);
  cv::Mat small = frame;
  if (units_.resize < 1) cv::resize(frame, small, ScaledSize(frame.size(), units_.resize), 0, 0, cv::INTER_AREA);
  if (!options_.compensate_camera) return small;
  cv::Mat gray;
  if (small.channels() == 3) cv::cvtColor(small, gray, cv::COLOR_BGR2GRAY);
  else gray = small;
  if (frames_ == 0) to_first_ = cv::Matx33d::eye();
  else to_first_ = to_first_ * CurrentToPrevious(previous_gray_, gray);
  previous_gray_ = gray;
  *coverage = Coverage(small.size(), to_first_);
  // A camera that pans on leaves the anchor's view: below kMinAnchorCover
  // of the frame still in it, the model starts afresh from this view.
  if (cv::countNonZero(*coverage) < kMinAnchorCover * static_cast<double>(small.total())) {
    model_ = MakeModel(options_);
    to_first_ = cv::Matx33d::eye();
    *coverage = Coverage(small.size(), to_first_);
    ++anchors_;
  }
  cv::Mat warped;
  cv::warpPerspective(small, warped, cv::Mat(to_first_), small.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  return warped;
}

// The model's foreground of `frame` in the frame's own coordinates (at the
// working scale), after it learnt from it.
cv::Mat BackgroundSubtraction::Foreground(const cv::Mat& frame) {
  cv::Mat coverage, mask;
  // Prepared first: it may start a fresh model (a new anchor).
  const cv::Mat prepared = Prepare(frame, &coverage);
  model_->apply(prepared, mask, options_.learning_rate);
  ++frames_;
  if (!options_.compensate_camera) return mask;
  mask.setTo(0, coverage == 0);
  cv::Mat back;
  cv::warpPerspective(mask, back, cv::Mat(to_first_), mask.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT, cv::Scalar(0));
  return back;
}

void BackgroundSubtraction::Learn(const cv::Mat& frame) { Foreground(frame); }

std::vector<Detection> BackgroundSubtraction::Apply(const cv::Mat& frame) {
  cv::Mat mask = Foreground(frame);
  if (frames_ <= options_.warmup) return {};
  // Shadows are marked 127: background here.
  cv::threshold(mask, mask, 200, 255, cv::THRESH_BINARY);
  const double s = units_.work;
  if (const int open = units_.Kernel(options_.open); open > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(open, open)));
  }
  if (const int close = units_.Kernel(options_.close); close > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(close, close)));
  }
  mask = SplitAlongValleys(mask, options_.split);
  std::vector<Detection> boxes =
      ComponentsToBoxes(mask, mask, units_.Area(options_.min_area), ComponentScore::kSum, 1.0 / units_.resize);
  // The summed mask (255 per pixel) counts working-scale pixels: 1 / s^2
  // reference pixels each.
  for (Detection& d : boxes) d.score /= 255.0 * 1000.0 * s * s;
  return boxes;
}

}  // namespace avdet::baselines
