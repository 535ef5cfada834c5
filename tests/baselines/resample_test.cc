// Defaults that carry over: one synthetic static sequence rendered at 10 Hz,
// resampled to 5 Hz (the paper's rate, the reference), 2.5 Hz and 10 Hz and
// resized to half and double size; each baseline, with its defaults and the
// frame rate stated, must score AP@0.1 within 0.05 of the reference on the
// same instants (every 0.4 s after a 6 s warm-up).
//
// The street carries a vehicle a second (about 60 scored boxes, so that one
// box moves AP by less than the bound). Sizes are bounded at the defaults.
// Rates are bounded where the pairs can span the same time: at 10 Hz with
// --frame-gap 0.2 (the 5 Hz pairs' 0.2 s). At 10 Hz with the default gap
// (0.1 s, one frame) and at 2.5 Hz (0.4 s, no frame lies 0.2 s back) the
// frame-pair baselines see other displacements, and their figures are
// printed, not bounded (results/baselines/real-footage.md, "Sizes and rates").
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "ap_of_run.h"
#include "avdet/baselines/baseline.h"
#include "avdet/baselines/frame_source.h"
#include "avdet/synth/render.h"
#include "avdet/synth/scene.h"
#include "test_util.h"

namespace avdet::baselines {
namespace {

constexpr double kRenderRate = 10;  // Hz
constexpr double kDuration = 40;    // s
constexpr double kScoredFrom = 6;   // s: bgsub's model and every partner exist by then
constexpr int kScoredEvery = 4;     // rendered frames: every 0.4 s, an instant of every rate

std::string Key(int frame) {
  char name[16];
  std::snprintf(name, sizeof name, "f%04d", frame);
  return name;
}

// A version of the sequence: every `step`-th rendered frame, resized by
// `size`, its pairs `gap_s` apart (0: the default gap); `bounded`: its AP
// must lie within 0.05 of the reference's.
struct Version {
  std::string name;
  int step;
  double size;
  double gap_s = 0;
  bool bounded = true;
};

class Resampled : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    synth::SceneOptions options;
    options.name = "street";
    options.duration_s = kDuration;
    options.frame_rate = kRenderRate;
    options.vehicle_rate = 1.0;
    options.seed = 11;
    scene_ = new synth::Scene(synth::GenerateScene(options));
    const synth::FrameRenderer renderer(*scene_);
    frames_ = new std::vector<cv::Mat>();
    for (int i = 0; i < static_cast<int>(kDuration * kRenderRate); ++i) frames_->push_back(renderer.Render(i));
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete scene_;
  }

  // AP@0.1 of `kind` with defaults on `version`.
  double Ap(BaselineKind kind, const Version& version) {
    const testing::ScratchDir dir;
    for (size_t i = 0; i < frames_->size(); i += version.step) {
      cv::Mat frame = (*frames_)[i];
      if (version.size != 1) {
        cv::resize(frame, frame, cv::Size(), version.size, version.size,
                   version.size < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
      }
      cv::imwrite((dir.path() / (Key(static_cast<int>(i)) + ".jpg")).string(), frame, {cv::IMWRITE_JPEG_QUALITY, 95});
    }
    std::vector<ImageInfo> images;
    std::vector<std::vector<Detection>> boxes;
    for (int i = static_cast<int>(kScoredFrom * kRenderRate); i < static_cast<int>(frames_->size()); i += kScoredEvery) {
      images.push_back(ImageInfo{Key(i), "", std::nullopt, 0, 0});
      std::vector<Detection> in_frame;
      for (const synth::FrameObject& o : synth::MovingVehiclesInFrame(*scene_, i)) {
        in_frame.push_back(Detection{Box{o.box.x * version.size, o.box.y * version.size, o.box.w * version.size,
                                         o.box.h * version.size},
                                     1.0});
      }
      boxes.push_back(in_frame);
    }
    GroundTruthSet gt;
    gt.Assign(images, boxes);
    FrameSource source;
    source.frames = dir.path().string();
    source.fps = kRenderRate / version.step;
    if (version.gap_s > 0) source.gap_s = version.gap_s;
    BaselineOptions options;
    options.kind = kind;
    options.threads = 2;
    const BaselineRun run = RunBaseline(PlanFrames(source, false), options);
    return testing::ApOfRun(gt, run.keys, run.boxes);
  }

  static synth::Scene* scene_;
  static std::vector<cv::Mat>* frames_;
};

synth::Scene* Resampled::scene_ = nullptr;
std::vector<cv::Mat>* Resampled::frames_ = nullptr;

TEST_F(Resampled, EachBaselineKeepsItsApAtOtherSizesAndRates) {
  const Version reference{"5 Hz, 1200 x 400", 2, 1.0};
  const std::vector<Version> versions = {{"half size (600 x 200)", 2, 0.5},
                                         {"double size (2400 x 800)", 2, 2.0},
                                         {"10 Hz, pairs 0.2 s apart", 1, 1.0, 0.2},
                                         {"10 Hz, default gap (0.1 s)", 1, 1.0, 0, false},
                                         {"2.5 Hz (pairs 0.4 s apart)", 4, 1.0, 0, false}};
  for (const BaselineKind kind : {BaselineKind::kFrameDiff, BaselineKind::kFlow, BaselineKind::kBgSub}) {
    const double base = Ap(kind, reference);
    std::cout << BaselineName(kind) << ": AP@0.1 " << base << " at " << reference.name;
    EXPECT_GT(base, 0.5) << BaselineName(kind) << " does not work on the reference sequence";
    for (const Version& v : versions) {
      const double ap = Ap(kind, v);
      std::cout << ", " << ap << " at " << v.name;
      if (v.bounded) {
        EXPECT_LT(std::abs(ap - base), 0.05) << BaselineName(kind) << " at " << v.name << ": " << ap << " against "
                                             << base;
      }
    }
    std::cout << "\n";
  }
}

}  // namespace
}  // namespace avdet::baselines
