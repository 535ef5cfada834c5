#include "avdet/baselines/components.h"

#include <opencv2/imgproc.hpp>

namespace avdet::baselines {

std::vector<Detection> ComponentsToBoxes(const cv::Mat& mask, const cv::Mat& strength, int min_area,
                                         ComponentScore score, double scale) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<double> sum(static_cast<size_t>(n), 0.0), best(static_cast<size_t>(n), 0.0);
  cv::Mat values;
  strength.convertTo(values, CV_32F);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const float* v = values.ptr<float>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] == 0) continue;
      sum[static_cast<size_t>(l[x])] += v[x];
      best[static_cast<size_t>(l[x])] = std::max(best[static_cast<size_t>(l[x])], static_cast<double>(v[x]));
    }
  }
  std::vector<Detection> out;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area) continue;
    Detection d;
    d.box = Box{stats.at<int>(i, cv::CC_STAT_LEFT) * scale, stats.at<int>(i, cv::CC_STAT_TOP) * scale,
                stats.at<int>(i, cv::CC_STAT_WIDTH) * scale, stats.at<int>(i, cv::CC_STAT_HEIGHT) * scale};
    d.score = score == ComponentScore::kMean  ? sum[static_cast<size_t>(i)] / area
              : score == ComponentScore::kSum ? sum[static_cast<size_t>(i)]
                                              : best[static_cast<size_t>(i)];
    out.push_back(d);
  }
  return out;
}

}  // namespace avdet::baselines
