// The camera's motion between two frames, for the baselines that compare
// frames (framediff; bgsub and flow measure it their own way for now):
// corners of the earlier frame (Shi-Tomasi) tracked into the later one by
// pyramidal Lucas-Kanade (corners spread over a 4 x 4 grid, each track
// checked backwards as CameraMotionMeter's), a homography fitted to the tracks by RANSAC with a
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

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace avdet::baselines {

// Whether a baseline compensates the camera's motion: `on` and `off` force
// it; `auto` (the default) measures each sequence first (CameraMotionMeter)
// and compensates only the sequences where the camera moves, so that a
// still camera's boxes are exactly those of `off`.
enum class CameraMotionMode { kAuto, kOn, kOff };
std::string_view CameraMotionModeName(CameraMotionMode mode);
std::optional<CameraMotionMode> CameraMotionModeFromName(std::string_view name);

struct CameraMotionOptions {
  int max_corners = 400;             // Shi-Tomasi corners tracked
  double corner_quality = 0.01;      // goodFeaturesToTrack's qualityLevel
  double min_corner_distance = 0.01; // share of the frame's diagonal between corners
  int pyramid_levels = 4;            // Lucas-Kanade's maxLevel (21 x 21 window: about 160 pixels a frame)
  double ransac_threshold = 0.001;   // share of the diagonal (>= 1 pixel); chosen leaving one sequence out
  int min_tracks = 12;
  double min_inlier_fraction = 0.2;  // dense traffic may hold most tracks
  double min_shift = 0.002;          // share of the diagonal a frame corner moves
};

struct FrameMotion {
  cv::Matx33d current_to_previous = cv::Matx33d::eye();  // maps the current frame's pixels onto the previous'
  int tracks = 0;          // corners tracked
  int inliers = 0;         // tracks the homography explains
  double shift = 0;        // largest move of a frame corner, pixels
  bool moving = false;     // compensate (above)
};

// Whether a sequence's camera moves, measured without labels on a few of its
// frame pairs (Add each, then Result). Each pair is measured at a working
// scale of at most kMotionWorkSide pixels on the longer side: corners spread
// over a 4 x 4 grid of the frame (so that a dense stream of vehicles cannot
// hold them all), tracked by pyramidal Lucas-Kanade forwards and back (a
// track that does not return within a pixel is dropped), then
//   - still: the share of tracks that moved less than `still_shift` of the
//     diagonal: on a fixed camera the background, whatever the traffic;
//   - a RANSAC homography (threshold `ransac_threshold` of the diagonal),
//     the share of tracks it explains and their median move.
// A pair is moving when the homography explains at least
// `min_inlier_fraction` of the tracks, spread over at least `min_cells` of
// the grid's 16 cells (a camera moves the whole view; a row of vehicles on a
// blank background is not a camera motion), its tracks moved by more than
// `min_shift` of the diagonal (median) and the still tracks are fewer than
// `max_still_share` of the ones it explains: on a fixed camera the identity
// explains about as many tracks as any homography (the background), on a
// moving one only the few on a vehicle the camera follows. The sequence is moving when at least
// `min_moving_pairs` of its measured pairs are. A pair with fewer than
// `min_tracks` tracks (a blank frame) is not counted.
inline constexpr int kMotionWorkSide = 320;

struct CameraMotionDecision {
  int pairs = 0;               // pairs measured (enough tracks)
  int moving_pairs = 0;
  double median_still = 0;     // median share of still tracks
  double median_shift = 0;     // median move of the moving pairs' explained tracks, share of the diagonal
  bool moving = false;
  // "camera moves in 14 of 16 pairs (median frame-corner shift 2.1% of the diagonal)" or
  // "camera still: 0 of 16 pairs move (median 93% of tracked corners still)".
  std::string Describe() const;
};

struct CameraMotionMeterOptions {
  double still_shift = 0.001;        // share of the diagonal (>= 0.5 working pixels)
  double ransac_threshold = 0.004;   // share of the diagonal
  double min_inlier_fraction = 0.25;
  double min_shift = 0.002;          // share of the diagonal (median move of the explained tracks)
  double max_still_share = 0.5;      // of the explained tracks
  int min_cells = 6;                 // of the 16 grid cells, holding an explained track
  double min_moving_pairs = 0.3;     // share of the measured pairs
  int min_tracks = 12;
};

class CameraMotionMeter {
 public:
  explicit CameraMotionMeter(const CameraMotionMeterOptions& options = {}) : options_(options) {}
  // Two frames of one size, 8-bit grey or BGR; pairs of other sizes or
  // without texture are skipped.
  void Add(const cv::Mat& previous, const cv::Mat& current);
  CameraMotionDecision Result() const;

 private:
  struct Pair {
    double still = 0, inliers = 0, shift = 0;  // shares of the tracks; of the diagonal
    int cells = 0;                             // grid cells holding an explained track
  };
  CameraMotionMeterOptions options_;
  std::vector<Pair> pairs_;
};

// An 8-bit grey frame of a grey, BGR or BGRA one (the same Mat when it is one).
cv::Mat GrayFrame(const cv::Mat& frame);

// The largest move the homography `m` gives a corner of a frame of `size`
// (pixels; infinite or NaN for a degenerate fit).
double LargestCornerShift(const cv::Matx33d& m, cv::Size size);

// `previous` and `current`: 8-bit grey frames of one size.
FrameMotion EstimateFrameMotion(const cv::Mat& previous, const cv::Mat& current,
                                const CameraMotionOptions& options = {});

// `previous` seen from the current frame's view (warped by the motion), and
// the pixels it covers (255) less a margin of `margin` pixels, where a
// difference against `current` means something.
void WarpOntoCurrent(const cv::Mat& previous, const FrameMotion& motion, int margin, cv::Mat* warped, cv::Mat* covered);

}  // namespace avdet::baselines
