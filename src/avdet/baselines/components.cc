#include "avdet/baselines/components.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace avdet::baselines {
namespace {

// Sum and maximum of `strength` over each kept component, visiting only the
// component's bounding box (the labels image is mostly background).
template <typename T>
void Accumulate(const cv::Mat& labels, const cv::Mat& strength, const cv::Mat& stats, int label,
                double* sum, double* best) {
  const int x0 = stats.at<int>(label, cv::CC_STAT_LEFT), y0 = stats.at<int>(label, cv::CC_STAT_TOP);
  const int w = stats.at<int>(label, cv::CC_STAT_WIDTH), h = stats.at<int>(label, cv::CC_STAT_HEIGHT);
  double s = 0, m = 0;
  for (int y = y0; y < y0 + h; ++y) {
    const int* l = labels.ptr<int>(y);
    const T* v = strength.ptr<T>(y);
    for (int x = x0; x < x0 + w; ++x) {
      if (l[x] != label) continue;
      const double value = static_cast<double>(v[x]);
      s += value;
      m = std::max(m, value);
    }
  }
  *sum = s;
  *best = m;
}

}  // namespace

std::vector<Detection> ComponentsToBoxes(const cv::Mat& mask, const cv::Mat& strength, int min_area,
                                         ComponentScore score, double scale) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Detection> out;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area) continue;
    double sum = 0, best = 0;
    switch (strength.depth()) {
      case CV_8U: Accumulate<uchar>(labels, strength, stats, i, &sum, &best); break;
      case CV_32F: Accumulate<float>(labels, strength, stats, i, &sum, &best); break;
      default: {
        cv::Mat f;
        strength.convertTo(f, CV_32F);
        Accumulate<float>(labels, f, stats, i, &sum, &best);
      }
    }
    Detection d;
    d.box = Box{stats.at<int>(i, cv::CC_STAT_LEFT) * scale, stats.at<int>(i, cv::CC_STAT_TOP) * scale,
                stats.at<int>(i, cv::CC_STAT_WIDTH) * scale, stats.at<int>(i, cv::CC_STAT_HEIGHT) * scale};
    d.score = score == ComponentScore::kMean ? sum / area : score == ComponentScore::kSum ? sum : best;
    out.push_back(d);
  }
  return out;
}

cv::Mat SplitAlongValleys(const cv::Mat& mask, double depth) {
  if (depth <= 0) return mask;
  cv::Mat binary = mask != 0;
  cv::Mat dist;
  cv::distanceTransform(binary, dist, cv::DIST_L2, 3);
  cv::Mat labels;
  const int n = cv::connectedComponents(binary, labels, 8, CV_32S);
  std::vector<float> peak(n, 0);
  for (int y = 0; y < dist.rows; ++y) {
    const float* d = dist.ptr<float>(y);
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < dist.cols; ++x) peak[l[x]] = std::max(peak[l[x]], d[x]);
  }
  // Markers (zero in `seeds`): the cores of each component, deeper than
  // `depth` of its deepest point; every pixel goes to its nearest core.
  cv::Mat seeds(mask.size(), CV_8U, cv::Scalar(255));
  for (int y = 0; y < dist.rows; ++y) {
    const float* d = dist.ptr<float>(y);
    const int* l = labels.ptr<int>(y);
    uchar* s = seeds.ptr<uchar>(y);
    for (int x = 0; x < dist.cols; ++x) {
      if (l[x] > 0 && d[x] >= depth * peak[l[x]]) s[x] = 0;
    }
  }
  cv::Mat unused, nearest;
  cv::distanceTransform(seeds, unused, nearest, cv::DIST_L2, 5, cv::DIST_LABEL_CCOMP);
  // A cut where two cores' regions meet inside the mask: a pixel whose
  // right, lower or diagonal neighbour belongs to another core is cleared,
  // so that no 8-connected path crosses.
  cv::Mat out = binary.clone();
  for (int y = 0; y < out.rows; ++y) {
    const int* c = nearest.ptr<int>(y);
    const int* below = y + 1 < out.rows ? nearest.ptr<int>(y + 1) : nullptr;
    const uchar* b = binary.ptr<uchar>(y);
    const uchar* b_below = y + 1 < out.rows ? binary.ptr<uchar>(y + 1) : nullptr;
    uchar* o = out.ptr<uchar>(y);
    for (int x = 0; x < out.cols; ++x) {
      if (!b[x]) continue;
      bool cut = x + 1 < out.cols && b[x + 1] && c[x + 1] != c[x];
      if (below) {
        for (int dx = -1; dx <= 1 && !cut; ++dx) {
          const int xx = x + dx;
          cut = xx >= 0 && xx < out.cols && b_below[xx] && below[xx] != c[x];
        }
      }
      if (cut) o[x] = 0;
    }
  }
  return out;
}

cv::Size ScaledSize(cv::Size size, double s) {
  return {std::max(1, static_cast<int>(std::lround(size.width * s))),
          std::max(1, static_cast<int>(std::lround(size.height * s)))};
}

FrameUnits FrameUnits::ForFrame(int height, double ref_height, double scale) {
  FrameUnits u;
  u.frame = ref_height > 0 ? height / ref_height : 1.0;
  u.resize = std::min(1.0, scale / u.frame);
  u.work = u.frame * u.resize;
  return u;
}

int FrameUnits::Kernel(int size) const {
  if (size <= 0) return 0;
  const int s = std::max(1, static_cast<int>(std::lround(size * work)));
  return s % 2 ? s : s + 1;
}

int FrameUnits::Area(int area) const { return std::max(1, static_cast<int>(std::lround(area * work * work))); }

void MovingBlobMeter::Add(const cv::Mat& previous, const cv::Mat& current) {
  auto gray = [](const cv::Mat& frame) {
    cv::Mat g;
    if (frame.channels() == 3) cv::cvtColor(frame, g, cv::COLOR_BGR2GRAY);
    else if (frame.channels() == 4) cv::cvtColor(frame, g, cv::COLOR_BGRA2GRAY);
    else g = frame;
    if (g.depth() != CV_8U) g.convertTo(g, CV_8U);
    cv::GaussianBlur(g, g, cv::Size(3, 3), 0);
    return g;
  };
  cv::Mat diff, mask, labels, stats, centroids;
  cv::absdiff(gray(previous), gray(current), diff);
  cv::threshold(diff, mask, 25, 255, cv::THRESH_BINARY);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area >= 4) blobs_.emplace_back(stats.at<int>(i, cv::CC_STAT_HEIGHT), area);
  }
  ++pairs_;
}

MovingBlobs MovingBlobMeter::Result() const {
  MovingBlobs out;
  out.pairs = pairs_;
  out.blobs = blobs_.size();
  for (const auto& [h, a] : blobs_) out.area += a;
  if (out.blobs < 8 || out.area < 64) return out;
  std::vector<std::pair<int, int>> sorted = blobs_;
  std::sort(sorted.begin(), sorted.end());
  double seen = 0;
  for (const auto& [h, a] : sorted) {
    seen += a;
    if (seen >= out.area / 2) {
      out.height = h;
      break;
    }
  }
  return out;
}

double FootageRefHeight(int rows, const MovingBlobs& blobs, double blob, double ref_height) {
  if (blob <= 0 || blobs.height <= 0) return ref_height;
  return std::clamp(rows * blob / blobs.height, 1.0, kMaxRefHeight);
}

std::vector<size_t> BlobSampleIndices(size_t pairs) {
  std::vector<size_t> out;
  if (pairs == 0) return out;
  const size_t k = std::min(pairs, kBlobSamplePairs);
  for (size_t i = 0; i < k; ++i) out.push_back(k == 1 ? 0 : i * (pairs - 1) / (k - 1));
  return out;
}

}  // namespace avdet::baselines
