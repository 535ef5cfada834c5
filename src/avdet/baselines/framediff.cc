#include "avdet/baselines/framediff.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "avdet/baselines/camera_motion.h"
#include "avdet/baselines/components.h"

namespace avdet::baselines {

namespace {

using FrameDiffParameter = Parameter<FrameDiffOptions>;
using T = ParameterType;
constexpr FrameDiffParameter kFrameDiffParameters[] = {
    {{"threshold", T::kReal, 0, 255, false, "grey levels", "absolute difference a pixel needs to count as moving"},
     &FrameDiffOptions::threshold},
    {{"blur", T::kInteger, 0, 255, false, "ref. pixels", "Gaussian blur kernel before differencing (0 or odd; 0: none)"},
     &FrameDiffOptions::blur},
    {{"close", T::kInteger, 0, kMaxKernelPixels, false, "ref. pixels", "closing kernel, joins a vehicle's parts"},
     &FrameDiffOptions::close},
    {{"open", T::kInteger, 0, kMaxKernelPixels, false, "ref. pixels", "opening kernel, drops specks"},
     &FrameDiffOptions::open},
    {{"min_area", T::kInteger, 1, 1e9, false, "ref. pixels", "smallest component kept"}, &FrameDiffOptions::min_area},
    {{"mass", T::kBoolean, 0, 1, false, "", "score by summed (1) or mean (0) difference"}, &FrameDiffOptions::mass},
    {{"scale", T::kReal, 0, 1, true, "", "working scale, a share of ref_height (kernels and min_area scale with it)"},
     &FrameDiffOptions::scale},
    {kRefHeightSpec, &FrameDiffOptions::ref_height},
    {kBlobSpec, &FrameDiffOptions::blob},
    {kSplitSpec, &FrameDiffOptions::split},
};

}  // namespace

std::span<const Parameter<FrameDiffOptions>> FrameDiffOptions::ParameterTable() { return kFrameDiffParameters; }

bool FrameDiffOptions::IsValid(std::string* error) const {
  for (const BoundParameter& p : Bind(ParameterTable(), *this)) {
    if (std::string problem = CheckParameter(p); !problem.empty()) return Invalid(error, "framediff " + problem);
  }
  if (blur > 0 && blur % 2 == 0) return Invalid(error, "framediff blur: expected 0 or an odd kernel, found " + std::to_string(blur));
  return true;
}

namespace {

cv::Mat Gray(const cv::Mat& bgr, int blur, double scale) {
  cv::Mat gray;
  if (bgr.channels() == 3) cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  else gray = bgr;
  if (scale < 1) cv::resize(gray, gray, ScaledSize(gray.size(), scale), 0, 0, cv::INTER_AREA);
  if (blur > 0) cv::GaussianBlur(gray, gray, cv::Size(blur, blur), 0);
  return gray;
}

}  // namespace

FrameDiffFrame FrameDiffPrepare(const cv::Mat& frame, const FrameDiffOptions& options) {
  const FrameUnits u = FrameUnits::ForFrame(frame.rows, options.ref_height, options.scale);
  const int kernel = u.Kernel(options.blur);
  const int blur = u.work == 1 ? options.blur : (kernel > 1 ? kernel : 0);
  return {Gray(frame, blur, u.resize), u};
}

std::vector<Detection> FrameDiffBoxes(const cv::Mat& previous, const cv::Mat& current,
                                      const FrameDiffOptions& options) {
  return FrameDiffBoxesPrepared(FrameDiffPrepare(previous, options), FrameDiffPrepare(current, options), options);
}

std::vector<Detection> FrameDiffBoxesPrepared(const FrameDiffFrame& previous, const FrameDiffFrame& current,
                                              const FrameDiffOptions& options) {
  const FrameUnits& u = current.units;
  const double s = u.work;
  cv::Mat diff, mask;
  cv::Mat covered;
  if (const FrameMotion motion = options.compensate_camera ? EstimateFrameMotion(previous.gray, current.gray) : FrameMotion();
      motion.moving) {
    cv::Mat warped;
    WarpOntoCurrent(previous.gray, motion, std::max(1, u.Kernel(options.close) / 2), &warped, &covered);
    cv::absdiff(warped, current.gray, diff);
    diff.setTo(0, covered == 0);
  } else {
    cv::absdiff(previous.gray, current.gray, diff);
  }
  cv::threshold(diff, mask, options.threshold, 255, cv::THRESH_BINARY);
  if (const int close = u.Kernel(options.close); close > 0) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(close, close)));
  }
  if (const int open = u.Kernel(options.open); open > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(open, open)));
  }
  mask = SplitAlongValleys(mask, options.split);
  std::vector<Detection> boxes = ComponentsToBoxes(mask, diff, u.Area(options.min_area),
                                                   options.mass ? ComponentScore::kSum : ComponentScore::kMean,
                                                   1.0 / u.resize);
  // The summed difference counts reference-frame pixels: 1 / s^2 each.
  for (Detection& d : boxes) d.score /= options.mass ? 255.0 * 1000.0 * s * s : 255.0;
  return boxes;
}

}  // namespace avdet::baselines
