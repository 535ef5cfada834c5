#include "avdet/baselines/camera_motion.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <vector>

namespace avdet::baselines {

std::string_view CameraMotionModeName(CameraMotionMode mode) {
  switch (mode) {
    case CameraMotionMode::kAuto: return "auto";
    case CameraMotionMode::kOn: return "on";
    case CameraMotionMode::kOff: return "off";
  }
  return "auto";
}

std::optional<CameraMotionMode> CameraMotionModeFromName(std::string_view name) {
  for (const CameraMotionMode m : {CameraMotionMode::kAuto, CameraMotionMode::kOn, CameraMotionMode::kOff}) {
    if (name == CameraMotionModeName(m)) return m;
  }
  return std::nullopt;
}

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

cv::Mat WorkingGray(const cv::Mat& frame, double scale) {
  cv::Mat gray = GrayFrame(frame);
  if (scale < 1) cv::resize(gray, gray, cv::Size(), scale, scale, cv::INTER_AREA);
  return gray;
}

// Corners of `previous` spread over a kGrid x kGrid grid (so that a dense
// stream of vehicles cannot hold them all), tracked into `current` by
// pyramidal Lucas-Kanade and back; a track that does not return within a
// pixel is dropped. Appends the pairs to *at_current, *at_previous.
void TrackCorners(const cv::Mat& previous, const cv::Mat& current, int per_cell, int levels, int window_side,
                  std::vector<cv::Point2f>* at_current, std::vector<cv::Point2f>* at_previous) {
  constexpr int kGrid = 4;
  const double diagonal = std::hypot(previous.cols, previous.rows);
  std::vector<cv::Point2f> from;
  for (int gy = 0; gy < kGrid; ++gy) {
    for (int gx = 0; gx < kGrid; ++gx) {
      const cv::Rect cell(gx * previous.cols / kGrid, gy * previous.rows / kGrid,
                          (gx + 1) * previous.cols / kGrid - gx * previous.cols / kGrid,
                          (gy + 1) * previous.rows / kGrid - gy * previous.rows / kGrid);
      if (cell.width < 3 || cell.height < 3) continue;
      std::vector<cv::Point2f> found;
      cv::goodFeaturesToTrack(previous(cell), found, per_cell, 0.01, std::max(2.0, 0.01 * diagonal));
      for (const cv::Point2f& p : found) from.emplace_back(p.x + cell.x, p.y + cell.y);
    }
  }
  if (from.empty()) return;
  std::vector<cv::Point2f> to, back;
  std::vector<unsigned char> found, returned;
  std::vector<float> error;
  // Pyramids built once for both directions, no level smaller than the
  // window (LK on a few rows only adds wrong tracks).
  const cv::Size window(window_side, window_side);
  const double coarsest = std::min(previous.cols, previous.rows) / static_cast<double>(window_side);
  levels = std::clamp(static_cast<int>(std::floor(std::log2(std::max(1.0, coarsest)))), 0, levels);
  std::vector<cv::Mat> previous_pyramid, current_pyramid;
  cv::buildOpticalFlowPyramid(previous, previous_pyramid, window, levels);
  cv::buildOpticalFlowPyramid(current, current_pyramid, window, levels);
  cv::calcOpticalFlowPyrLK(previous_pyramid, current_pyramid, from, to, found, error, window, levels);
  cv::calcOpticalFlowPyrLK(current_pyramid, previous_pyramid, to, back, returned, error, window, levels);
  for (size_t i = 0; i < from.size(); ++i) {
    if (!found[i] || !returned[i] || std::hypot(back[i].x - from[i].x, back[i].y - from[i].y) > 1.0) continue;
    at_current->push_back(to[i]);
    at_previous->push_back(from[i]);
  }
}

}  // namespace

cv::Mat GrayFrame(const cv::Mat& frame) {
  cv::Mat gray;
  if (frame.channels() == 3) {
    cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
  } else if (frame.channels() == 4) {
    cv::cvtColor(frame, gray, cv::COLOR_BGRA2GRAY);
  } else {
    gray = frame;
  }
  if (gray.depth() != CV_8U) gray.convertTo(gray, CV_8U);
  return gray;
}

double LargestCornerShift(const cv::Matx33d& m, cv::Size size) {
  double largest = 0;
  for (const cv::Point2d c : {cv::Point2d(0, 0), cv::Point2d(size.width, 0), cv::Point2d(0, size.height),
                              cv::Point2d(size.width, size.height)}) {
    const cv::Vec3d p = m * cv::Vec3d(c.x, c.y, 1);
    largest = std::max(largest, std::hypot(p[0] / p[2] - c.x, p[1] / p[2] - c.y));
  }
  return largest;
}

void CameraMotionMeter::Add(const cv::Mat& previous_frame, const cv::Mat& current_frame) {
  if (previous_frame.empty() || previous_frame.size() != current_frame.size()) return;
  const double scale = std::min(1.0, static_cast<double>(kMotionWorkSide) / std::max(previous_frame.cols, previous_frame.rows));
  const cv::Mat previous = WorkingGray(previous_frame, scale);
  const cv::Mat current = WorkingGray(current_frame, scale);
  if (previous.cols < 16 || previous.rows < 16) return;
  const double diagonal = std::hypot(previous.cols, previous.rows);
  // Three levels of a 15 x 15 window follow about 50 working pixels a frame.
  std::vector<cv::Point2f> a, b;  // current, previous
  TrackCorners(previous, current, 12, 3, 15, &a, &b);
  int still = 0;
  const double still_shift = std::max(0.5, options_.still_shift * diagonal);
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::hypot(a[i].x - b[i].x, a[i].y - b[i].y) < still_shift) ++still;
  }
  if (static_cast<int>(a.size()) < options_.min_tracks) return;
  Pair pair;
  pair.still = static_cast<double>(still) / static_cast<double>(a.size());
  std::vector<unsigned char> inlier;
  const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, std::max(1.0, options_.ransac_threshold * diagonal), inlier, 500, 0.995);
  if (!h.empty()) {
    std::vector<double> moved;
    unsigned cells = 0;  // the 4 x 4 grid's cells holding an explained track
    for (size_t i = 0; i < a.size(); ++i) {
      if (!inlier[i]) continue;
      moved.push_back(std::hypot(a[i].x - b[i].x, a[i].y - b[i].y));
      const int gx = std::clamp(static_cast<int>(4 * b[i].x / previous.cols), 0, 3);
      const int gy = std::clamp(static_cast<int>(4 * b[i].y / previous.rows), 0, 3);
      cells |= 1u << (4 * gy + gx);
    }
    pair.cells = std::popcount(cells);
    pair.inliers = static_cast<double>(moved.size()) / static_cast<double>(a.size());
    pair.shift = Median(moved) / diagonal;
  }
  pairs_.push_back(pair);
}

CameraMotionDecision CameraMotionMeter::Result() const {
  CameraMotionDecision out;
  out.pairs = static_cast<int>(pairs_.size());
  std::vector<double> still, shift;
  for (const Pair& p : pairs_) {
    still.push_back(p.still);
    const bool moving = p.inliers >= options_.min_inlier_fraction && p.cells >= options_.min_cells && p.shift > options_.min_shift &&
                        p.still < options_.max_still_share * p.inliers;
    if (moving) {
      ++out.moving_pairs;
      shift.push_back(p.shift);
    }
  }
  out.median_still = Median(still);
  out.median_shift = Median(shift);
  out.moving = out.pairs > 0 && out.moving_pairs >= std::max(1.0, options_.min_moving_pairs * out.pairs);
  return out;
}

std::string CameraMotionDecision::Describe() const {
  char text[200];
  if (pairs == 0) {
    std::snprintf(text, sizeof text, "camera motion not measured: no frame pair with enough texture to track");
  } else if (moving) {
    std::snprintf(text, sizeof text, "camera moves in %d of %d measured pairs (median shift %.1f%% of the frame's diagonal)",
                  moving_pairs, pairs, 100 * median_shift);
  } else {
    std::snprintf(text, sizeof text, "camera still: %d of %d measured pairs move (median %.0f%% of tracked corners still)",
                  moving_pairs, pairs, 100 * median_still);
  }
  return text;
}

FrameMotion EstimateFrameMotion(const cv::Mat& previous, const cv::Mat& current, const CameraMotionOptions& o) {
  FrameMotion out;
  if (previous.empty() || previous.size() != current.size()) return out;
  const double diagonal = std::hypot(previous.cols, previous.rows);
  std::vector<cv::Point2f> a, b;  // current, previous
  TrackCorners(previous, current, std::max(1, o.max_corners / 16), o.pyramid_levels, 21, &a, &b);
  out.tracks = static_cast<int>(a.size());
  if (out.tracks < o.min_tracks) return out;
  std::vector<unsigned char> inlier;
  const cv::Mat h = cv::findHomography(a, b, cv::RANSAC, std::max(1.0, o.ransac_threshold * diagonal), inlier, 2000, 0.995);
  if (h.empty()) return out;
  out.inliers = static_cast<int>(std::count(inlier.begin(), inlier.end(), 1));
  const cv::Matx33d m(h);
  const double largest = LargestCornerShift(m, previous.size());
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
