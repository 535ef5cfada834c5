// Every baseline with its defaults on slices of real footage
// (tests/data/realdata/): at least the plain OpenCV script a user would
// write, computed here on the same frames (ap_of_run.h): framediff and flow
// at least plain absdiff, bgsub at least plain MOG2. Flow finds the dense
// traffic (NGSIM at about 3 fps, where its field would fuse neighbours)
// itself and gates its flow by the frame difference there.
#include <gtest/gtest.h>

#include <cctype>
#include <iostream>
#include <string>
#include <vector>

#include "avdet/baselines/baseline.h"
#include "avdet/baselines/frame_source.h"
#include "avdet/io/coco_reader.h"
#include "ap_of_run.h"
#include "test_util.h"

namespace avdet::baselines {
namespace {

struct Footage {
  const char* dir;     // under tests/data/realdata
  bool dense;          // flow finds dense traffic here
};

class RealFootage : public ::testing::TestWithParam<Footage> {};

TEST_P(RealFootage, EveryBaselineWithItsDefaultsAtLeastThePlainScript) {
  const std::string dir = testing::DataPath(std::string("realdata/") + GetParam().dir);
  const GroundTruthSet gt = ReadCocoGroundTruth(dir + "/gt_coco.json");
  const FramePlan plan = PlanDirectory(dir + "/frames");
  std::vector<std::string> frames = {plan.pairs.front().previous_ref}, keys = {"first"};
  for (const FramePair& p : plan.pairs) frames.push_back(p.current_ref), keys.push_back(p.key);
  const double absdiff = testing::ApOfRun(gt, keys, testing::PlainAbsdiff(frames));
  const double mog2 = testing::ApOfRun(gt, keys, testing::PlainMog2(frames));
  EXPECT_GT(absdiff, 0.1) << "the plain script works on this footage";
  EXPECT_GT(mog2, 0.5);
  for (const BaselineKind kind : {BaselineKind::kFrameDiff, BaselineKind::kFlow, BaselineKind::kBgSub}) {
    BaselineOptions options;
    options.kind = kind;
    options.threads = 2;
    std::vector<std::string> warnings;
    const BaselineRun run = RunBaseline(plan, options, {}, [&](const std::string& w) { warnings.push_back(w); });
    const double ap = testing::ApOfRun(gt, run.keys, run.boxes);
    const double floor = kind == BaselineKind::kBgSub ? mog2 : absdiff;
    std::cout << GetParam().dir << ": " << BaselineName(kind) << " AP@0.1 " << ap << ", plain "
              << (kind == BaselineKind::kBgSub ? "MOG2 " : "absdiff ") << floor << "\n";
    if (kind == BaselineKind::kFlow) {
      ASSERT_EQ(run.sizes.size(), 1u);
      EXPECT_EQ(run.sizes[0].dense, GetParam().dense);
      EXPECT_EQ(DescribeDense(run.sizes).empty(), !GetParam().dense);
    }
    EXPECT_GE(ap, floor - 1e-12) << BaselineName(kind);
    EXPECT_TRUE(warnings.empty()) << warnings.front();
  }
}

INSTANTIATE_TEST_SUITE_P(Slices, RealFootage,
                         ::testing::Values(Footage{"cdnet_highway_300", false}, Footage{"ngsim_us101_1_40", true},
                                           Footage{"ngsim_us101_2_40", true}),
                         [](const ::testing::TestParamInfo<Footage>& info) {
                           std::string name = info.param.dir;
                           for (char& c : name) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
                           return name;
                         });

}  // namespace
}  // namespace avdet::baselines
