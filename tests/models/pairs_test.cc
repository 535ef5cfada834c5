// The GCC-PHAT input (models/pairs.h AudioFeatures): channel counts, the
// pairs SelectChannels keeps, the model file's record of the features, the
// teacher's refusal.
#include "avdet/models/pairs.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <stdexcept>
#include <string>

#include "avdet/core/error.h"
#include "avdet/models/student.h"
#include "avdet/models/student_net.h"
#include "avdet/models/teacher.h"
#include "avdet/models/torch_util.h"
#include "test_util.h"

namespace avdet::models {
namespace {

constexpr int kSide = 16;
constexpr size_t kPlane = kSide * kSide;

// A GCC set of two inputs whose planes hold (input, plane, row) as values.
PairSet GccSet(const std::vector<int>& channels) {
  PairSet set;
  set.input.channels = channels;
  set.input.audio_features = AudioFeatures::kGccPhat;
  set.input.spec_bins = kSide;
  set.input.spec_frames = kSide;
  for (int i = 0; i < 2; ++i) {
    set.keys.push_back("s/img_" + std::to_string(i));
    set.widths.push_back(1200);
    set.heights.push_back(400);
    for (size_t p = 0; p < set.audio_channels(); ++p) {
      for (int r = 0; r < kSide; ++r) {
        for (int t = 0; t < kSide; ++t) set.spectra.push_back(static_cast<float>(i * 10000 + p * 100 + r));
      }
    }
  }
  return set;
}

float At(const PairSet& s, size_t input, size_t plane, int row) {
  return s.spectra[(input * s.audio_channels() + plane) * kPlane + static_cast<size_t>(row) * kSide];
}

TEST(GccInput, ChannelCountsAndTheValidityOfOneMicrophone) {
  InputOptions in;
  EXPECT_EQ(in.audio_channels(), 6u);
  in.audio_features = AudioFeatures::kGccPhat;
  EXPECT_EQ(in.audio_channels(), 6u + 15u);
  in.channels = {0, 3};
  EXPECT_EQ(in.audio_channels(), 3u);
  EXPECT_TRUE(in.IsValid(nullptr));
  in.channels = {0};
  std::string error;
  EXPECT_FALSE(in.IsValid(&error));
  EXPECT_NE(error.find("at least 2 microphones"), std::string::npos) << error;
  in.channels = {0, 1};
  in.gcc_max_delay_ms = 0;
  EXPECT_FALSE(in.IsValid(nullptr));
  const PairSet set = GccSet({0, 1, 2, 3, 4, 5});
  EXPECT_EQ(set.spec_floats(), 21u * kPlane);
  const GccPhatOptions g = GccOptionsOf(set.input);
  EXPECT_EQ(g.lags, kSide);
  EXPECT_EQ(g.frames, kSide);
  EXPECT_DOUBLE_EQ(g.max_delay_s, 0.4e-3);
}

TEST(GccInput, SelectChannelsKeepsThePairsOfTheChosenMicrophones) {
  const PairSet set = GccSet({0, 1, 2, 3, 4, 5});
  const PairSet two = SelectChannels(set, {0, 3});
  ASSERT_EQ(two.audio_channels(), 3u);
  ASSERT_EQ(two.spectra.size(), 2u * 3 * kPlane);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(At(two, i, 0, 0), At(set, i, 0, 0));
    EXPECT_EQ(At(two, i, 1, 0), At(set, i, 3, 0));
    EXPECT_EQ(At(two, i, 2, 1), At(set, i, 6 + GccPairIndex(0, 3, 6), 1));  // pair (0,3)
  }
  const PairSet four = SelectChannels(set, ChannelsForCount(4));  // 0, 1, 3, 4
  ASSERT_EQ(four.audio_channels(), 4u + 6u);
  EXPECT_EQ(At(four, 1, 4 + GccPairIndex(2, 3, 4), 2), At(set, 1, 6 + GccPairIndex(3, 4, 6), 2));  // pair (3,4)
  // A reversed pair: its lag rows reversed.
  const PairSet reversed = SelectChannels(set, {3, 0});
  for (int r = 0; r < kSide; ++r) {
    EXPECT_EQ(At(reversed, 0, 2, r), At(set, 0, 6 + GccPairIndex(0, 3, 6), kSide - 1 - r));
  }
  EXPECT_EQ(At(reversed, 0, 0, 0), At(set, 0, 3, 0));
  EXPECT_THROW(SelectChannels(set, {2}), std::invalid_argument);  // no pair left
  // A spectrogram set keeps K planes.
  PairSet spec = set;
  spec.input.audio_features = AudioFeatures::kSpectrogram;
  spec.spectra.resize(2 * 6 * kPlane);
  EXPECT_EQ(SelectChannels(spec, {0}).spectra.size(), 2u * kPlane);
}

TEST(GccInput, AModelFileKeepsItsFeaturesAndAnOldFileReadsAsSpectrograms) {
  const PairSet set = GccSet({0, 1, 2});
  Student student(set.input, StudentOptions{}, 1);
  // The network reads K + P planes.
  EXPECT_EQ(student.Predict(set, StudentPredictOptions{}, 1).size(), 2u);
  testing::ScratchDir dir;
  const std::string path = (dir.path() / "gcc.pt").string();
  student.Save(path, "{}");
  const Student loaded = Student::Load(path);
  EXPECT_EQ(loaded.input().audio_features, AudioFeatures::kGccPhat);
  EXPECT_EQ(loaded.input().channels, set.input.channels);
  EXPECT_EQ(loaded.Predict(set, StudentPredictOptions{}, 1).size(), 2u);
  // A spectrogram set is not the GCC student's input.
  PairSet spec = SelectChannels(set, {0, 1, 2});
  spec.input.audio_features = AudioFeatures::kSpectrogram;
  spec.spectra.resize(2 * 3 * kPlane);
  EXPECT_THROW(loaded.Predict(spec, StudentPredictOptions{}, 1), std::invalid_argument);

  // The text of "avdet.input": without the key, spectrograms; an unknown value refused naming the file.
  nlohmann::json j = nlohmann::json::parse(InputJson(set.input, {}));
  EXPECT_EQ(j["audio_features"], "gcc-phat");
  j.erase("audio_features");
  std::map<std::string, int> extra;
  EXPECT_EQ(ParseInputJson(j.dump(), "old.pt", &extra).audio_features, AudioFeatures::kSpectrogram);
  j["audio_features"] = "mfcc";
  try {
    ParseInputJson(j.dump(), "odd.pt", &extra);
    FAIL();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("odd.pt"), std::string::npos) << what;
    EXPECT_NE(what.find("unknown audio features \"mfcc\""), std::string::npos) << what;
  }
}

TEST(GccInput, TheTeacherRefusesIt) {
  InputOptions in;
  in.audio_features = AudioFeatures::kGccPhat;
  try {
    Teacher teacher(in, 4, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("the teacher reads spectrograms only"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace avdet::models
