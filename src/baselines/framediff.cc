#include "avdet/baselines/framediff.h"

#include <opencv2/imgproc.hpp>

#include "avdet/baselines/components.h"

namespace avdet::baselines {

bool FrameDiffOptions::Set(const std::string& name, double value) {
  if (name == "threshold") threshold = value;
  else if (name == "blur") blur = static_cast<int>(value);
  else if (name == "close") close = static_cast<int>(value);
  else if (name == "open") open = static_cast<int>(value);
  else if (name == "min_area") min_area = static_cast<int>(value);
  else if (name == "mass") mass = value != 0;
  else return false;
  return true;
}

bool FrameDiffOptions::IsValid(std::string* error) const {
  if (threshold < 0 || threshold > 255) return (*error = "framediff threshold must lie in [0, 255]", false);
  if (blur < 0 || (blur > 0 && blur % 2 == 0)) return (*error = "framediff blur must be 0 or odd", false);
  if (close < 0 || open < 0 || min_area < 1) return (*error = "framediff kernels must be >= 0 and min_area >= 1", false);
  return true;
}

namespace {

cv::Mat Gray(const cv::Mat& bgr, int blur) {
  cv::Mat gray;
  if (bgr.channels() == 3) cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  else gray = bgr;
  if (blur > 0) cv::GaussianBlur(gray, gray, cv::Size(blur, blur), 0);
  return gray;
}

}  // namespace

std::vector<Detection> FrameDiffBoxes(const cv::Mat& previous, const cv::Mat& current,
                                      const FrameDiffOptions& options) {
  cv::Mat diff, mask;
  cv::absdiff(Gray(previous, options.blur), Gray(current, options.blur), diff);
  cv::threshold(diff, mask, options.threshold, 255, cv::THRESH_BINARY);
  if (options.close > 0) {
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(options.close, options.close)));
  }
  if (options.open > 0) {
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_RECT, cv::Size(options.open, options.open)));
  }
  std::vector<Detection> boxes =
      ComponentsToBoxes(mask, diff, options.min_area, options.mass ? ComponentScore::kSum : ComponentScore::kMean);
  for (Detection& d : boxes) d.score /= options.mass ? 255.0 * 1000.0 : 255.0;
  return boxes;
}

}  // namespace avdet::baselines
