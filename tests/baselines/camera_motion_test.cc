// The camera's motion between frames (baselines/camera_motion.h) and frame
// differencing with it compensated, on a real frame moved by known
// homographies: a shift, a rotation, a zoom; a still pair is never moving.
#include "avdet/baselines/camera_motion.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <functional>

#include "avdet/baselines/baseline.h"
#include "avdet/baselines/framediff.h"
#include "avdet/core/box.h"
#include "avdet/metrics/iou.h"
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

namespace avdet::baselines {
namespace {

// A still frame of real footage with a textured "vehicle" (48 x 20 px)
// crossing it, seen by a camera that moves by `camera(i)` (current ->
// previous of the first frame) in frame i; the vehicle's box in each frame.
struct MovedSequence {
  std::string dir;
  std::vector<Box> truth;
};
MovedSequence WriteSequence(const fs::path& dir, int frames, const std::function<cv::Matx33d(int)>& camera) {
  // The scene is larger than the view, so that no view leaves it.
  cv::Mat base;
  cv::resize(FirstFrame(), base, {}, 1.5, 1.5, cv::INTER_LINEAR);
  const cv::Size view(base.cols * 2 / 3, base.rows * 2 / 3);
  const cv::Matx33d into_scene(1, 0, (base.cols - view.width) / 2.0, 0, 1, (base.rows - view.height) / 2.0, 0, 0, 1);
  cv::Mat texture(20, 48, CV_8U);
  cv::RNG(3).fill(texture, cv::RNG::UNIFORM, 120, 255);
  MovedSequence out;
  out.dir = dir.string();
  fs::create_directories(dir);
  for (int i = 0; i < frames; ++i) {
    cv::Mat scene = base.clone();
    const cv::Rect vehicle(120 + 12 * i, 220, 48, 20);
    texture.copyTo(scene(vehicle));
    const cv::Matx33d m = into_scene * camera(i);
    const cv::Matx33d inverse = m.inv();  // scene -> frame
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const cv::Point2d p : {cv::Point2d(vehicle.x, vehicle.y), cv::Point2d(vehicle.br().x, vehicle.y),
                                cv::Point2d(vehicle.x, vehicle.br().y), cv::Point2d(vehicle.br().x, vehicle.br().y)}) {
      const cv::Vec3d q = inverse * cv::Vec3d(p.x, p.y, 1);
      x0 = std::min(x0, q[0] / q[2]), x1 = std::max(x1, q[0] / q[2]);
      y0 = std::min(y0, q[1] / q[2]), y1 = std::max(y1, q[1] / q[2]);
    }
    out.truth.push_back(Box{x0, y0, x1 - x0, y1 - y0});
    char name[32];
    std::snprintf(name, sizeof name, "frame%03d.png", i);
    cv::Mat frame;
    cv::warpPerspective(scene, frame, cv::Mat(m), view, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
    cv::imwrite((dir / name).string(), frame);
  }
  return out;
}

// The share of frames (after the first) with a box that overlaps the
// vehicle by IoU >= 0.3 and at most two other boxes.
double HitShare(const BaselineRun& run, const MovedSequence& seq) {
  int hits = 0;
  for (size_t i = 0; i < run.keys.size(); ++i) {
    const Box& truth = seq.truth[static_cast<size_t>(std::stoi(run.keys[i].substr(5)))];
    const bool hit = std::any_of(run.boxes[i].begin(), run.boxes[i].end(), [&](const Detection& d) {
      return Iou(d.box, truth, IouConvention::kContinuous) >= 0.3;
    });
    if (hit && run.boxes[i].size() <= 3) ++hits;
  }
  return run.keys.empty() ? 0 : static_cast<double>(hits) / static_cast<double>(run.keys.size());
}

BaselineRun RunWith(const std::string& dir, BaselineKind kind, CameraMotionMode mode) {
  BaselineOptions options;
  options.kind = kind;
  options.camera_motion = mode;
  return RunBaseline(PlanDirectory(dir), options);
}

TEST(CameraMotionAuto, FindsAShakingPanningZoomingCameraAndItsBoxesHitTheVehicle) {
  testing::ScratchDir scratch;
  cv::RNG rng(7);
  std::vector<cv::Matx33d> shake;
  for (int i = 0; i < 16; ++i) shake.push_back(cv::Matx33d(1, 0, rng.uniform(-8.0, 8.0), 0, 1, rng.uniform(-6.0, 6.0), 0, 0, 1));
  const cv::Point2d c(160, 120);
  const std::vector<std::pair<std::string, std::function<cv::Matx33d(int)>>> cameras = {
      {"shake", [&](int i) { return shake[static_cast<size_t>(i)]; }},
      {"pan", [](int i) { return cv::Matx33d(1, 0, -30 + 4.0 * i, 0, 1, 0, 0, 0, 1); }},
      {"rotate-zoom", [&](int i) {
         const cv::Mat r = cv::getRotationMatrix2D(c, 0.4 * i, 1.0 / (1.0 + 0.01 * i));
         return cv::Matx33d(r.at<double>(0, 0), r.at<double>(0, 1), r.at<double>(0, 2), r.at<double>(1, 0),
                            r.at<double>(1, 1), r.at<double>(1, 2), 0, 0, 1);
       }}};
  for (const auto& [name, camera] : cameras) {
    SCOPED_TRACE(name);
    const MovedSequence seq = WriteSequence(scratch.path() / name, 16, camera);
    for (const BaselineKind kind : {BaselineKind::kFrameDiff, BaselineKind::kFlow}) {
      SCOPED_TRACE(std::string(BaselineName(kind)));
      const BaselineRun found = RunWith(seq.dir, kind, CameraMotionMode::kAuto);
      ASSERT_EQ(found.motion.size(), 1u);
      EXPECT_TRUE(found.motion[0].decision.moving) << found.motion[0].decision.Describe();
      EXPECT_TRUE(found.motion[0].compensated);
      EXPECT_GE(HitShare(found, seq), 0.8);
      EXPECT_LT(HitShare(RunWith(seq.dir, kind, CameraMotionMode::kOff), seq), 0.5) << "the frames as they are";
      EXPECT_EQ(ResultsJson(found), ResultsJson(RunWith(seq.dir, kind, CameraMotionMode::kOn)));
    }
  }
}

TEST(CameraMotionAuto, FindsNoMotionOnStillFootageAndChangesNoBox) {
  const std::string dir = (fs::path(testing::DataPath("realdata/cdnet_highway_300")) / "frames").string();
  for (const BaselineKind kind : {BaselineKind::kFrameDiff, BaselineKind::kBgSub}) {
    SCOPED_TRACE(std::string(BaselineName(kind)));
    const BaselineRun found = RunWith(dir, kind, CameraMotionMode::kAuto);
    ASSERT_EQ(found.motion.size(), 1u);
    EXPECT_FALSE(found.motion[0].decision.moving) << found.motion[0].decision.Describe();
    EXPECT_GT(found.motion[0].decision.pairs, 0);
    EXPECT_EQ(ResultsJson(found), ResultsJson(RunWith(dir, kind, CameraMotionMode::kOff)));
    EXPECT_NE(DescribeMotion(found.motion, CameraMotionMode::kAuto).find("frames kept as they are"), std::string::npos);
  }
}

TEST(CameraMotionAuto, ModesByName) {
  for (const CameraMotionMode m : {CameraMotionMode::kAuto, CameraMotionMode::kOn, CameraMotionMode::kOff}) {
    EXPECT_EQ(CameraMotionModeFromName(CameraMotionModeName(m)), m);
  }
  EXPECT_FALSE(CameraMotionModeFromName("yes"));
  EXPECT_TRUE(ComparesFrames(BaselineKind::kDetectorFlow));
  EXPECT_FALSE(ComparesFrames(BaselineKind::kDetector));
}

}  // namespace
}  // namespace avdet::baselines
