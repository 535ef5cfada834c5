#include "ap_of_run.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>

#include <optional>

#include "avdet/core/split.h"
#include "avdet/metrics/evaluation.h"

namespace avdet::testing {
namespace {

std::vector<Detection> PlainBoxes(cv::Mat mask) {
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {9, 9}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8);
  std::vector<Detection> boxes;
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area < 100) continue;
    boxes.push_back(Detection{Box{double(stats.at<int>(k, cv::CC_STAT_LEFT)), double(stats.at<int>(k, cv::CC_STAT_TOP)),
                                  double(stats.at<int>(k, cv::CC_STAT_WIDTH)), double(stats.at<int>(k, cv::CC_STAT_HEIGHT))},
                              double(area)});
  }
  return boxes;
}

}  // namespace

std::vector<std::vector<Detection>> PlainAbsdiff(const std::vector<std::string>& frames) {
  std::vector<std::vector<Detection>> out;
  cv::Mat previous;
  for (const std::string& path : frames) {
    cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (previous.empty()) {
      out.emplace_back();
    } else {
      cv::Mat diff, mask;
      cv::absdiff(previous, gray, diff);
      cv::threshold(diff, mask, 25, 255, cv::THRESH_BINARY);
      out.push_back(PlainBoxes(mask));
    }
    previous = gray;
  }
  return out;
}

std::vector<std::vector<Detection>> PlainMog2(const std::vector<std::string>& frames) {
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2(200, 16, false);
  std::vector<std::vector<Detection>> out;
  for (const std::string& path : frames) {
    cv::Mat mask;
    mog2->apply(cv::imread(path), mask);
    out.push_back(PlainBoxes(mask));
  }
  return out;
}

double ApOfRun(const GroundTruthSet& gt, const std::vector<std::string>& keys,
               const std::vector<std::vector<Detection>>& boxes, double iou) {
  std::vector<Detection> flat;
  std::vector<uint32_t> image_of;
  for (size_t i = 0; i < keys.size(); ++i) {
    const std::optional<size_t> image = gt.FindByKey(keys[i]);
    if (!image) continue;
    for (const Detection& d : boxes[i]) {
      flat.push_back(d);
      image_of.push_back(static_cast<uint32_t>(*image));
    }
  }
  PredictionSet preds;
  preds.Assign(gt.NumImages(), flat, image_of);
  EvaluationOptions options;
  options.iou_thresholds = {iou};
  return *Evaluate(preds, gt, {FullSplit()}, options).splits[0].ap[0].ap;
}

}  // namespace avdet::testing
