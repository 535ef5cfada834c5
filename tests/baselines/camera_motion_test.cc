// The camera's motion between frames (baselines/camera_motion.h) and frame
// differencing with it compensated, on a real frame moved by known
// homographies: a shift, a rotation, a zoom; a still pair is never moving.
#include "avdet/baselines/camera_motion.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>

#include "avdet/baselines/framediff.h"
#include "test_util.h"

namespace avdet::baselines {
namespace {

namespace fs = std::filesystem;

cv::Mat FirstFrame() {
  const fs::path dir = fs::path(testing::DataPath("realdata/cdnet_highway_300")) / "frames";
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(dir)) frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  return cv::imread(frames.front().string(), cv::IMREAD_GRAYSCALE);
}

// `frame` as a camera moved by `m` (current -> previous) sees it.
cv::Mat Moved(const cv::Mat& frame, const cv::Matx33d& m) {
  cv::Mat out;
  cv::warpPerspective(frame, out, cv::Mat(m), frame.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return out;
}

TEST(CameraMotion, FindsAShiftARotationAndAZoomAndNoMotionInAStillPair) {
  const cv::Mat frame = FirstFrame();
  ASSERT_FALSE(frame.empty());
  const cv::Point2d c(frame.cols / 2.0, frame.rows / 2.0);
  const auto about_centre = [&](double angle, double zoom) {
    const cv::Mat r = cv::getRotationMatrix2D(c, angle, zoom);
    return cv::Matx33d(r.at<double>(0, 0), r.at<double>(0, 1), r.at<double>(0, 2), r.at<double>(1, 0),
                       r.at<double>(1, 1), r.at<double>(1, 2), 0, 0, 1);
  };
  const std::vector<cv::Matx33d> motions = {cv::Matx33d(1, 0, 7, 0, 1, -4, 0, 0, 1), about_centre(2.0, 1.0),
                                            about_centre(0.0, 1.04)};
  for (const cv::Matx33d& m : motions) {
    const FrameMotion found = EstimateFrameMotion(frame, Moved(frame, m));
    EXPECT_TRUE(found.moving);
    // Every frame corner lands within a pixel of where the true motion sends it.
    for (const cv::Point2d p : {cv::Point2d(0, 0), cv::Point2d(frame.cols, 0), cv::Point2d(0, frame.rows),
                                cv::Point2d(frame.cols, frame.rows)}) {
      const cv::Vec3d want = m * cv::Vec3d(p.x, p.y, 1), got = found.current_to_previous * cv::Vec3d(p.x, p.y, 1);
      EXPECT_NEAR(got[0] / got[2], want[0] / want[2], 1.0);
      EXPECT_NEAR(got[1] / got[2], want[1] / want[2], 1.0);
    }
  }
  EXPECT_FALSE(EstimateFrameMotion(frame, frame).moving);
}

// A moved view of a still scene: plain differencing finds the whole scene
// moving, compensated differencing almost nothing; a still pair gives the
// same boxes either way.
TEST(CameraMotion, CompensatedFrameDifferencingSeesAStillSceneStill) {
  const cv::Mat frame = FirstFrame();
  cv::Mat bgr, moved_bgr;
  cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(Moved(frame, cv::Matx33d(1, 0, 9, 0, 1, 5, 0, 0, 1)), moved_bgr, cv::COLOR_GRAY2BGR);
  FrameDiffOptions plain;
  plain.scale = 1;  // the clip is small
  FrameDiffOptions compensated = plain;
  compensated.compensate_camera = true;
  const auto area = [](const std::vector<Detection>& boxes) {
    double a = 0;
    for (const Detection& d : boxes) a += d.box.Area();
    return a;
  };
  const double frame_area = static_cast<double>(frame.total());
  EXPECT_GT(area(FrameDiffBoxes(bgr, moved_bgr, plain)), 0.05 * frame_area);
  EXPECT_LT(area(FrameDiffBoxes(bgr, moved_bgr, compensated)), 0.01 * frame_area);
  const std::vector<Detection> still = FrameDiffBoxes(bgr, bgr, compensated);
  EXPECT_EQ(still, FrameDiffBoxes(bgr, bgr, plain));
}

}  // namespace
}  // namespace avdet::baselines
