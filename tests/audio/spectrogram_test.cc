// Per-image spectrograms (audio/spectrogram.h) and the job that writes them
// in the published layout (pipelines/spectrograms.h).
#include "avdet/audio/spectrogram.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "avdet/core/error.h"
#include "avdet/io/audio_file.h"
#include "avdet/pipelines/spectrograms.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr int kRate = 44100;

// A full-scale sine at the centre of DFT bin `bin` (1024-point frames) is
// about -6 dB in that bin's row for every frame, and far below in the
// bins a decade away; silence is the floor.
TEST(Spectrogram, ASineLightsItsBinAndSilenceIsTheFloor) {
  const SpectrogramOptions options;
  ASSERT_TRUE(options.IsValid(nullptr));
  const int bin = 93;  // about 4 kHz
  std::vector<float> sine(SnippetFrames(options, kRate));
  for (size_t i = 0; i < sine.size(); ++i) {
    sine[i] = static_cast<float>(std::sin(2 * std::numbers::pi * bin * static_cast<double>(i) / options.fft_size));
  }
  const cv::Mat image = SpectrogramImage(sine, options);
  ASSERT_EQ(image.type(), CV_16U);
  ASSERT_EQ(image.rows, 512);
  ASSERT_EQ(image.cols, 128);
  const int row = options.frequency_bins - 1 - bin;  // low frequencies at the bottom
  for (int j = 4; j < 124; ++j) {
    EXPECT_NEAR(SpectrogramLevelDb(image.at<uint16_t>(row, j), options), -6.02, 0.1) << j;
    EXPECT_LT(SpectrogramLevelDb(image.at<uint16_t>(row - 200, j), options), -60) << j;  // the Hann window's leakage
  }
  const cv::Mat silence = SpectrogramImage(std::vector<float>(sine.size(), 0.f), options);
  EXPECT_EQ(cv::countNonZero(silence), 0);
  SpectrogramOptions bad = options;
  bad.frequency_bins = 513;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_THAT(error, HasSubstr("fft_size / 2"));
}

// A recording of two channels (a tone on channel 1 only) with four images:
// one spectrogram and one snippet per image and channel, in the published
// folder names; a folder avdet did not write is refused before anything is
// written.
TEST(SpectrogramJob, WritesThePublishedLayoutAndRefusesForeignFolders) {
  testing::ScratchDir dir;
  const fs::path eval = dir.path() / "s1" / "eval";
  fs::create_directories(eval / "cam0_rectified");
  const int seconds = 3;
  {
    AudioWriter writer((dir.path() / "s1.wav").string(), AudioFormat{kRate, 2, SampleEncoding::kFloat32});
    std::vector<float> samples(2 * kRate * seconds);
    for (int i = 0; i < kRate * seconds; ++i) samples[2 * i + 1] = 0.5f * std::sin(2 * std::numbers::pi * 1000.0 * i / kRate);
    writer.Write(samples.data(), kRate * seconds);
    writer.Close();
  }
  const cv::Mat pixel(4, 4, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int n = 0; n < 4; ++n) {
    cv::imwrite((eval / "cam0_rectified" / ("img_0000" + std::to_string(n) + "_" + std::to_string(1600000000000LL + 500 * n) + ".png"))
                    .string(),
                pixel);
  }
  SpectrogramJobOptions options;
  options.dataset = dir.path().string();
  options.times.offset_s = 0.5;  // the first image half a second in (millisecond timestamps)
  const SpectrogramJobResult r = RunSpectrogramJob(options);
  EXPECT_EQ(r.recordings, 1u);
  EXPECT_EQ(r.images, 4u);
  EXPECT_EQ(r.files, 16u);  // 4 images x 2 channels x (png + wav)
  const cv::Mat quiet = cv::imread((eval / "spec0-1.0" / "img_00001_1600000000500.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat tone = cv::imread((eval / "spec1-1.0" / "img_00001_1600000000500.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(tone.type(), CV_16U);
  EXPECT_EQ(tone.size(), cv::Size(128, 512));
  EXPECT_EQ(cv::countNonZero(quiet), 0);
  double peak = 0;
  cv::Point where;
  cv::minMaxLoc(tone.col(64), nullptr, &peak, nullptr, &where);
  EXPECT_EQ(511 - where.y, static_cast<int>(std::lround(1000.0 * 1024 / kRate)));  // the 1 kHz bin
  AudioReader snippet((eval / "wav1-1.0" / "img_00001_1600000000500.wav").string());
  EXPECT_EQ(snippet.channels(), 1);
  EXPECT_EQ(snippet.frames(), kRate);

  // Written again over its own folders; a foreign one stops the job first.
  EXPECT_EQ(RunSpectrogramJob(options).files, 16u);
  fs::remove_all(eval / "wav1-1.0");
  fs::create_directories(eval / "wav1-1.0");
  testing::ScratchDir scratch;
  const std::string keep = (eval / "wav1-1.0" / "mine.txt").string();
  { std::ofstream(keep) << "a user's file\n"; }
  const auto before = fs::last_write_time(eval / "spec0-1.0" / "img_00000_1600000000000.png");
  try {
    RunSpectrogramJob(options);
    ADD_FAILURE() << "a foreign folder was replaced";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("wav1-1.0"));
  }
  EXPECT_TRUE(fs::exists(keep));
  EXPECT_EQ(fs::last_write_time(eval / "spec0-1.0" / "img_00000_1600000000000.png"), before);
  options.channels = {2};
  try {
    RunSpectrogramJob(options);
    ADD_FAILURE() << "a channel the recording lacks went through";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("channel 2"));
  }
}

// `avdet synth --spectrograms`: the dataset arrives with its snippets, one
// per image, channel and kind, or not at all.
TEST(SpectrogramJob, TheSyntheticDatasetCanCarryItsSnippets) {
  testing::ScratchDir dir;
  synth::DatasetOptions d;
  d.out_dir = (dir.path() / "ds").string();
  d.scenes = 1;
  d.dynamic_scenes = 0;
  d.minutes = 0.1;
  SpectrogramJobOptions snippets;
  snippets.wav = false;
  snippets.channels = {0, 5};
  std::vector<std::string> lines;
  const auto scenes = WriteSyntheticDatasetWithSnippets(d, snippets, [&](const std::string& l) { lines.push_back(l); });
  ASSERT_EQ(scenes.size(), 1u);
  const fs::path eval = fs::path(d.out_dir) / "train" / scenes[0].name / "eval";
  size_t frames = 0;
  for (const auto& e : fs::directory_iterator(eval / "cam0_rectified")) frames += e.is_regular_file();
  EXPECT_EQ(static_cast<int>(frames), scenes[0].frames);
  for (const char* folder : {"spec0-1.0", "spec5-1.0"}) {
    size_t pngs = 0;
    for (const auto& e : fs::directory_iterator(eval / folder)) pngs += e.path().extension() == ".png";
    EXPECT_EQ(pngs, frames) << folder;
  }
  EXPECT_FALSE(fs::exists(eval / "spec1-1.0"));
  EXPECT_FALSE(fs::exists(eval / "wav0-1.0"));
  EXPECT_NE(lines.back().find("spectrogram snippets written"), std::string::npos);
  // Invalid snippet options are refused before anything is written.
  snippets.channels = {-1};
  d.out_dir = (dir.path() / "other").string();
  EXPECT_THROW(WriteSyntheticDatasetWithSnippets(d, snippets), std::invalid_argument);
  EXPECT_FALSE(fs::exists(d.out_dir));
}

}  // namespace
}  // namespace avdet
