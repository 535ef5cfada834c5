#include "avdet/baselines/framediff.h"

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "avdet/baselines/components.h"

namespace avdet::baselines {

bool FrameDiffOptions::Set(const std::string& name, double value) {
  if (name == "threshold") threshold = value;
  else if (name == "blur") blur = static_cast<int>(value);
  else if (name == "close") close = static_cast<int>(value);
  else if (name == "open") open = static_cast<int>(value);
  else if (name == "min_area") min_area = static_cast<int>(value);
  else if (name == "mass") mass = value != 0;
  else if (name == "scale") scale = value;
  else return false;
  return true;
}

bool FrameDiffOptions::IsValid(std::string* error) const {
  if (threshold < 0 || threshold > 255) return (*error = "framediff threshold must lie in [0, 255]", false);
  if (blur < 0 || (blur > 0 && blur % 2 == 0)) return (*error = "framediff blur must be 0 or odd", false);
  if (close < 0 || open < 0 || min_area < 1) return (*error = "framediff kernels must be >= 0 and min_area >= 1", false);
  if (!(scale > 0 && scale <= 1)) return (*error = "framediff scale must lie in (0, 1]", false);
  return true;
}

namespace {

// An odd kernel size for `size` pixels at `scale` (0 stays 0).
int Scaled(int size, double scale) {
  if (size <= 0) return 0;
  const int s = std::max(1, static_cast<int>(std::lround(size * scale)));
  return s % 2 ? s : s + 1;
}

cv::Mat Gray(const cv::Mat& bgr, int blur, double scale) {
  cv::Mat gray;
  if (bgr.channels() == 3) cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  else gray = bgr;
  if (scale < 1) cv::resize(gray, gray, ScaledSize(gray.size(), scale), 0, 0, cv::INTER_AREA);
  if (blur > 0) cv::GaussianBlur(gray, gray, cv::Size(blur, blur), 0);
  return gray;
}

}  // namespace

cv::Mat FrameDiffPrepare(const cv::Mat& frame, const FrameDiffOptions& options) {
  const double s = options.scale;
  const int blur = s < 1 ? (Scaled(options.blur, s) > 1 ? Scaled(options.blur, s) : 0) : options.blur;
  return Gray(frame, blur, s);
}

std::vector<Detection> FrameDiffBoxes(const cv::Mat& previous, const cv::Mat& current,
                                      const FrameDiffOptions& options) {
  return FrameDiffBoxesPrepared(FrameDiffPrepare(previous, options), FrameDiffPrepare(current, options), options);
}

std::vector<Detection> FrameDiffBoxesPrepared(const cv::Mat& previous, const cv::Mat& current,
                                              const FrameDiffOptions& options) {
  const double s = options.scale;
  cv::Mat diff, mask;
  cv::absdiff(previous, current, diff);
  cv::threshold(diff, mask, options.threshold, 255, cv::THRESH_BINARY);
  if (const int close = Scaled(options.close, s); close > 0) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(close, close)));
  }
  if (const int open = Scaled(options.open, s); open > 1) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(open, open)));
  }
  const int min_area = std::max(1, static_cast<int>(std::lround(options.min_area * s * s)));
  std::vector<Detection> boxes =
      ComponentsToBoxes(mask, diff, min_area, options.mass ? ComponentScore::kSum : ComponentScore::kMean, 1.0 / s);
  // The summed difference counts full-resolution pixels: 1 / s^2 each.
  for (Detection& d : boxes) d.score /= options.mass ? 255.0 * 1000.0 * s * s : 255.0;
  return boxes;
}

}  // namespace avdet::baselines
