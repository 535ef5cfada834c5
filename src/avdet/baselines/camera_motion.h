// The camera's motion between two frames, for the baselines that compare
// frames (framediff; bgsub and flow measure it their own way for now):
// corners of the earlier frame (Shi-Tomasi) tracked into the later one by
// pyramidal Lucas-Kanade, a homography fitted to the tracks by RANSAC with a
// threshold relative to the frame (a share of its diagonal, at least one
// pixel), so that the same setting holds at any working scale.
//
// `moving` says whether the fit is a camera motion worth compensating: at
// least `min_tracks` tracks, at least `min_inlier_fraction` of them agreeing
// with the homography, and the homography moving some corner of the frame
// by more than `min_shift` of its diagonal. A still camera (every track on
// the background agrees with the identity) is never `moving`, so static
// footage keeps its boxes exactly.
#pragma once

#include <opencv2/core.hpp>

namespace avdet::baselines {

struct CameraMotionOptions {
  int max_corners = 400;             // Shi-Tomasi corners tracked
  double corner_quality = 0.01;      // goodFeaturesToTrack's qualityLevel
  double min_corner_distance = 0.01; // share of the frame's diagonal between corners
  int pyramid_levels = 3;            // Lucas-Kanade's maxLevel
  double ransac_threshold = 0.004;   // share of the diagonal (>= 1 pixel)
  int min_tracks = 12;
  double min_inlier_fraction = 0.5;
  double min_shift = 0.002;          // share of the diagonal a frame corner moves
};

struct FrameMotion {
  cv::Matx33d current_to_previous = cv::Matx33d::eye();  // maps the current frame's pixels onto the previous'
  int tracks = 0;          // corners tracked
  int inliers = 0;         // tracks the homography explains
  double shift = 0;        // largest move of a frame corner, pixels
  bool moving = false;     // compensate (above)
};

// `previous` and `current`: 8-bit grey frames of one size.
FrameMotion EstimateFrameMotion(const cv::Mat& previous, const cv::Mat& current,
                                const CameraMotionOptions& options = {});

// `previous` seen from the current frame's view (warped by the motion), and
// the pixels it covers (255) less a margin of `margin` pixels, where a
// difference against `current` means something.
void WarpOntoCurrent(const cv::Mat& previous, const FrameMotion& motion, int margin, cv::Mat* warped, cv::Mat* covered);

}  // namespace avdet::baselines
