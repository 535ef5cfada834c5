#include "avdet/baselines/camera_motion.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace avdet::baselines {

FrameMotion EstimateFrameMotion(const cv::Mat& previous, const cv::Mat& current, const CameraMotionOptions& o) {
  FrameMotion out;
  if (previous.empty() || previous.size() != current.size()) return out;
  const double diagonal = std::hypot(previous.cols, previous.rows);
  std::vector<cv::Point2f> from, to;
  cv::goodFeaturesToTrack(previous, from, o.max_corners, o.corner_quality, std::max(1.0, o.min_corner_distance * diagonal));
  if (static_cast<int>(from.size()) < o.min_tracks) return out;
  std::vector<unsigned char> found;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(previous, current, from, to, found, error, cv::Size(21, 21), o.pyramid_levels);
  std::vector<cv::Point2f> a, b;  // current, previous
  for (size_t i = 0; i < from.size(); ++i) {
    if (found[i]) a.push_back(to[i]), b.push_back(from[i]);
  }
  out.tracks = static_cast<int>(a.size());
  if (out.tracks < o.min_tracks) return out;
  std::vector<unsigned char> inlier;
  const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, std::max(1.0, o.ransac_threshold * diagonal), inlier, 2000, 0.995);
  if (h.empty()) return out;
  out.inliers = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
  const cv::Matx33d m(h);
  double largest = 0;
  for (const cv::Point2d c : {cv::Point2d(0, 0), cv::Point2d(previous.cols, 0), cv::Point2d(0, previous.rows),
                              cv::Point2d(previous.cols, previous.rows)}) {
    const cv::Vec3d p = m * cv::Vec3d(c.x, c.y, 1);
    largest = std::max(largest, std::hypot(p[0] / p[2] - c.x, p[1] / p[2] - c.y));
  }
  if (!std::isfinite(largest)) return out;  // a degenerate fit: no estimate
  out.shift = largest;
  out.current_to_previous = m;
  out.moving = out.inliers >= o.min_tracks && out.inliers >= o.min_inlier_fraction * out.tracks &&
               largest > o.min_shift * diagonal;
  return out;
}

void WarpOntoCurrent(const cv::Mat& previous, const FrameMotion& motion, int margin, cv::Mat* warped, cv::Mat* covered) {
  const cv::Mat m(motion.current_to_previous);
  cv::warpPerspective(previous, *warped, m, previous.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  const cv::Mat ones(previous.size(), CV_8U, cv::Scalar(255));
  cv::warpPerspective(ones, *covered, m, previous.size(), cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                      cv::Scalar(0));
  if (margin > 0) {
    cv::erode(*covered, *covered, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * margin + 1, 2 * margin + 1)),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  }
}

}  // namespace avdet::baselines
