// The background-subtraction baseline: a moving block on a static scene,
// its warm-up, its parameters (real footage: real_footage_test.cc).
#include "avdet/baselines/bgsub.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <iostream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "avdet/baselines/baseline.h"
#include "avdet/baselines/frame_source.h"
#include "avdet/core/error.h"
#include "test_util.h"

namespace avdet::baselines {
namespace {

using ::testing::HasSubstr;

// A static textured scene with a bright 60 x 30 block at x.
cv::Mat Frame(int x) {
  cv::Mat img(120, 320, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(img, cv::RNG::UNIFORM, 60, 110);
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.5);
  if (x >= 0) cv::rectangle(img, cv::Rect(x, 40, 60, 30), cv::Scalar(230, 230, 230), cv::FILLED);
  return img;
}

TEST(BgSub, BoxesTheMovingBlockAfterTheWarmUp) {
  for (const bool knn : {false, true}) {
    BgSubOptions options;
    options.knn = knn;
    options.warmup = 5;
    BackgroundSubtraction model(options);
    for (int i = 0; i < 5; ++i) EXPECT_TRUE(model.Apply(Frame(-1)).empty()) << "warm-up frame " << i;
    for (int i = 0; i < 20; ++i) model.Learn(Frame(-1));
    const std::vector<Detection> boxes = model.Apply(Frame(150));
    ASSERT_EQ(boxes.size(), 1u) << (knn ? "KNN" : "MOG2");
    EXPECT_NEAR(boxes[0].box.x, 150, 2);
    EXPECT_NEAR(boxes[0].box.y, 40, 2);
    EXPECT_NEAR(boxes[0].box.w, 60, 3);
    EXPECT_NEAR(boxes[0].box.h, 30, 3);
    // Area in thousands of reference pixels: the 120-row frame is 0.3 of the
    // 400-row reference height.
    EXPECT_NEAR(boxes[0].score, 60 * 30 / (0.3 * 0.3) / 1000.0, 2);
  }
}

// A shaking camera: a textured scene shifted by a few pixels each frame
// (frame 40 jolts further than the model has seen), the block at x in
// scene coordinates.
double ShakeX(int i) { return i == 40 ? 34 : 20 + 6 * std::sin(0.9 * i); }
double ShakeY(int i) { return i == 40 ? 10 : 20 + 4 * std::cos(1.3 * i); }
cv::Mat ShakenFrame(int i, int x) {
  cv::Mat scene(160, 360, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(scene, cv::RNG::UNIFORM, 40, 200);
  cv::GaussianBlur(scene, scene, cv::Size(7, 7), 2);
  // Strong edges, which a shift turns into foreground.
  for (int k = 0; k < 24; ++k) {
    cv::rectangle(scene, cv::Rect(rng.uniform(0, 340), rng.uniform(0, 140), 16, 16),
                  cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), cv::FILLED);
  }
  if (x >= 0) cv::rectangle(scene, cv::Rect(x + 20, 60, 60, 30), cv::Scalar(240, 240, 240), cv::FILLED);
  const double dx = ShakeX(i), dy = ShakeY(i);
  const cv::Matx23d shift(1, 0, -dx, 0, 1, -dy);
  cv::Mat frame;
  cv::warpAffine(scene, frame, shift, cv::Size(320, 120), cv::INTER_LINEAR);
  return frame;
}

TEST(BgSub, CameraMotionCompensationKeepsTheBackgroundStill) {
  auto boxes_after_shaking = [](bool compensate) {
    BgSubOptions options;
    options.compensate_camera = compensate;
    options.warmup = 0;
    BackgroundSubtraction model(options);
    for (int i = 0; i < 40; ++i) model.Learn(ShakenFrame(i, -1));
    const std::vector<Detection> boxes = model.Apply(ShakenFrame(40, 150));
    EXPECT_EQ(model.Anchors(), 0) << "a shake about one view keeps its anchor";
    return boxes;
  };
  const std::vector<Detection> shaken = boxes_after_shaking(false);
  const std::vector<Detection> compensated = boxes_after_shaking(true);
  // Uncompensated, the shifted texture's edges are foreground: the block
  // is lost among them or merged with them. Compensated, it is the one box
  // but for slivers of a pixel or two along edges (sub-pixel registration).
  const auto only_the_block = [](const std::vector<Detection>& boxes) {
    int blocks = 0;
    for (const Detection& d : boxes) {
      if (d.box.w * d.box.h > 40) ++blocks;
    }
    return blocks == 1 && boxes[0].box.w < 80 && boxes[0].box.h < 45;
  };
  EXPECT_FALSE(only_the_block(shaken)) << shaken.size() << " boxes, the first " << shaken[0].box.w << " x "
                                       << shaken[0].box.h;
  std::string listed;
  for (const Detection& d : compensated) {
    listed += " (" + std::to_string(d.box.x) + ", " + std::to_string(d.box.y) + ", " + std::to_string(d.box.w) + " x " +
              std::to_string(d.box.h) + ")";
  }
  ASSERT_TRUE(only_the_block(compensated)) << compensated.size() << " boxes:" << listed;
  // Where the block is in this frame: scene x + 20 - dx.
  EXPECT_NEAR(compensated[0].box.x, 170 - ShakeX(40), 3);
  EXPECT_NEAR(compensated[0].box.y, 60 - ShakeY(40), 3);
}

// A camera that pans on along a wide textured scene, 8 px a frame: the
// first view is left behind, the model starts afresh from a later one, and
// a block that appears in the last frame is still the one box.
TEST(BgSub, APanThatLeavesTheFirstViewStartsANewAnchor) {
  cv::Mat scene(160, 900, CV_8UC3);
  cv::RNG rng(9);
  rng.fill(scene, cv::RNG::UNIFORM, 40, 200);
  cv::GaussianBlur(scene, scene, cv::Size(7, 7), 2);
  for (int k = 0; k < 60; ++k) {
    cv::rectangle(scene, cv::Rect(rng.uniform(0, 880), rng.uniform(0, 140), 16, 16),
                  cv::Scalar(rng.uniform(0, 255), rng.uniform(0, 255), rng.uniform(0, 255)), cv::FILLED);
  }
  auto view = [&](int i, bool block) {
    cv::Mat s = scene.clone();
    const int x = 8 * i;
    if (block) cv::rectangle(s, cv::Rect(x + 150, 60, 60, 30), cv::Scalar(240, 240, 240), cv::FILLED);
    return s(cv::Rect(x, 20, 320, 120)).clone();
  };
  BgSubOptions options;
  options.compensate_camera = true;
  BackgroundSubtraction model(options);
  for (int i = 0; i < 60; ++i) model.Learn(view(i, false));
  const std::vector<Detection> boxes = model.Apply(view(60, true));
  EXPECT_GE(model.Anchors(), 2) << "480 px of pan over a 320 px view";
  int blocks = 0;
  for (const Detection& d : boxes) {
    if (d.box.w * d.box.h > 40) ++blocks;
  }
  ASSERT_EQ(blocks, 1);
  EXPECT_NEAR(boxes[0].box.x, 150, 4);
  EXPECT_NEAR(boxes[0].box.y, 40, 4);
}

TEST(BgSub, ParametersAreCheckedAndAFrameOfAnotherSizeIsNamed) {
  BaselineOptions options;
  options.kind = BaselineKind::kBgSub;
  std::string error;
  EXPECT_TRUE(options.Set("knn", 1, &error)) << error;
  EXPECT_TRUE(options.bgsub.knn);
  EXPECT_FALSE(options.Set("history", 0, &error));
  EXPECT_THAT(error, HasSubstr("bgsub history"));
  options.bgsub.learning_rate = -0.5;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("learning_rate"));
  options.bgsub.learning_rate = -1;

  const testing::ScratchDir dir;
  for (int i = 0; i < 4; ++i) cv::imwrite((dir.path() / ("f" + std::to_string(i) + ".png")).string(), Frame(10 * i));
  cv::Mat small;
  cv::resize(Frame(50), small, cv::Size(160, 60));
  cv::imwrite((dir.path() / "f4.png").string(), small);
  try {
    RunBaseline(PlanDirectory(dir.path().string()), options);
    FAIL() << "a frame of another size went through";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("f4.png"));
  }
}

}  // namespace
}  // namespace avdet::baselines
