#include "avdet/baselines/bgsub.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include <cmath>

#include "avdet/baselines/components.h"
#include "avdet/core/error.h"

namespace avdet::baselines {

namespace {

using P = Parameter<BgSubOptions>;
using T = ParameterType;
constexpr P kParameters[] = {
    {{"knn", T::kBoolean, 0, 1, false, "", "KNN (1) instead of MOG2 (0)"}, &BgSubOptions::knn},
    {{"history", T::kInteger, 1, 1e6, false, "frames", "frames the background model remembers"},
     &BgSubOptions::history},
    {{"model_threshold", T::kReal, 0, 1e6, false, "",
      "MOG2 varThreshold / KNN dist2Threshold (0: OpenCV's 16 / 400)"},
     &BgSubOptions::model_threshold},
    {{"shadows", T::kBoolean, 0, 1, false, "", "detect shadows and drop them from the mask"}, &BgSubOptions::shadows},
    {{"learning_rate", T::kReal, -1, 1, false, "per frame", "model update rate (-1: automatic)"},
     &BgSubOptions::learning_rate},
    {{"open", T::kInteger, 0, kMaxKernelPixels, false, "pixels", "opening kernel, drops specks"}, &BgSubOptions::open},
    {{"close", T::kInteger, 0, kMaxKernelPixels, false, "pixels", "closing kernel, joins a vehicle's parts"},
     &BgSubOptions::close},
    {{"min_area", T::kInteger, 1, 1e9, false, "pixels", "smallest component kept"}, &BgSubOptions::min_area},
    {{"warmup", T::kInteger, 0, 1e6, false, "frames", "frames of a sequence whose boxes are dropped"},
     &BgSubOptions::warmup},
    {{"scale", T::kReal, 0, 1, true, "", "working scale of the frames (kernels and min_area scale with it)"},
     &BgSubOptions::scale},
};

// An odd kernel size for `size` pixels at `scale` (0 stays 0).
int Scaled(int size, double scale) {
  if (size <= 0) return 0;
  const int s = std::max(1, static_cast<int>(std::lround(size * scale)));
  return s % 2 ? s : s + 1;
}

}  // namespace

std::span<const Parameter<BgSubOptions>> BgSubOptions::ParameterTable() { return kParameters; }

bool BgSubOptions::IsValid(std::string* error) const {
  for (const BoundParameter& p : Bind(ParameterTable(), *this)) {
    if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "bgsub " + problem);
  }
  if (learning_rate < 0 && learning_rate != -1) {
    return Invalid(error, "bgsub learning_rate: expected -1 (automatic) or a rate in [0, 1]");
  }
  return true;
}

BackgroundSubtraction::BackgroundSubtraction(const BgSubOptions& options) : options_(options) {
  if (options.knn) {
    model_ = cv::createBackgroundSubtractorKNN(options.history,
                                               options.model_threshold > 0 ? options.model_threshold : 400.0,
                                               options.shadows);
  } else {
    model_ = cv::createBackgroundSubtractorMOG2(options.history,
                                                options.model_threshold > 0 ? options.model_threshold : 16.0,
                                                options.shadows);
  }
}

cv::Mat BackgroundSubtraction::Prepare(const cv::Mat& frame) const {
  if (options_.scale >= 1) return frame;
  cv::Mat small;
  cv::resize(frame, small, ScaledSize(frame.size(), options_.scale), 0, 0, cv::INTER_AREA);
  return small;
}

void BackgroundSubtraction::Learn(const cv::Mat& frame) {
  cv::Mat mask;
  model_->apply(Prepare(frame), mask, options_.learning_rate);
  ++frames_;
}

std::vector<Detection> BackgroundSubtraction::Apply(const cv::Mat& frame) {
  cv::Mat mask;
  model_->apply(Prepare(frame), mask, options_.learning_rate);
  ++frames_;
  if (frames_ <= options_.warmup) return {};
  // Shadows are marked 127: background here.
  cv::threshold(mask, mask, 200, 255, cv::THRESH_BINARY);
  const double s = options_.scale;
  if (const int open = Scaled(options_.open, s); open > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(open, open)));
  }
  if (const int close = Scaled(options_.close, s); close > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(close, close)));
  }
  const int min_area = std::max(1, static_cast<int>(std::lround(options_.min_area * s * s)));
  std::vector<Detection> boxes = ComponentsToBoxes(mask, mask, min_area, ComponentScore::kSum, 1.0 / s);
  // The summed mask (255 per pixel) counts working-scale pixels: 1 / s^2 each.
  for (Detection& d : boxes) d.score /= 255.0 * 1000.0 * s * s;
  return boxes;
}

}  // namespace avdet::baselines
