// Volume, heuristic, noise and the SNR sweep, on signals of known content.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "avdet/audio/heuristic.h"
#include "avdet/audio/noise.h"
#include "avdet/audio/snr_sweep.h"
#include "avdet/audio/volume.h"
#include "avdet/core/error.h"
#include <nlohmann/json.hpp>
#include "avdet/io/audio_file.h"
#include "avdet/io/image_sequence.h"
#include "avdet/io/labels_reader.h"
#include "avdet/synth/dataset_writer.h"
#include "test_util.h"

namespace avdet {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;

// A recording whose channel c is a sine of amplitude amp[c] at 440 Hz.
std::string WriteSines(const testing::ScratchDir& dir, const std::string& name,
                       const std::vector<double>& amp, double seconds, SampleEncoding encoding) {
  const std::string path = (dir.path() / name).string();
  const int channels = static_cast<int>(amp.size());
  AudioWriter w(path, AudioFormat{44100, channels, encoding});
  const int64_t n = static_cast<int64_t>(seconds * 44100);
  std::vector<float> buf(static_cast<size_t>(n * channels));
  for (int64_t i = 0; i < n; ++i) {
    for (int c = 0; c < channels; ++c) {
      buf[static_cast<size_t>(i * channels + c)] =
          static_cast<float>(amp[static_cast<size_t>(c)] * std::sin(2 * kPi * 440.0 * static_cast<double>(i) / 44100.0));
    }
  }
  w.Write(buf.data(), n);
  w.Close();
  return path;
}

TEST(Volume, SineRmsIsExact) {
  testing::ScratchDir dir;
  // 440 Hz at 44.1 kHz: a 1 s window holds exactly 440 periods, so the RMS
  // of amplitude A is A / sqrt(2), and the mean absolute value 2 A / pi.
  const std::string path = WriteSines(dir, "sine.wav", {0.5, 0.25}, 3.0, SampleEncoding::kFloat32);
  AudioReader reader(path);
  VolumeOptions options;
  const VolumeResult r = WindowVolumes(reader, {1.0, 1.5, 2.0}, options);
  const double expected = (0.5 + 0.25) / 2 / std::sqrt(2.0);  // channel average
  for (double v : r.volume) EXPECT_NEAR(v, expected, 1e-6);
  EXPECT_NEAR(r.max_magnitude, 0.5, 1e-4);
  options.channels = {1};
  EXPECT_NEAR(WindowVolumes(reader, {1.5}, options).volume[0], 0.25 / std::sqrt(2.0), 1e-6);
  options.measure = VolumeMeasure::kMeanAbsolute;
  options.channels = {0};
  EXPECT_NEAR(WindowVolumes(reader, {1.5}, options).volume[0], 2 * 0.5 / kPi, 1e-6);
  options.measure = VolumeMeasure::kPeak;
  EXPECT_NEAR(WindowVolumes(reader, {1.5}, options).volume[0], 0.5, 1e-4);  // float sine peak
  options.measure = VolumeMeasure::kMeanAbsolute;
  // A small block size reads the same windows the same way.
  options.block_frames = 1000;
  EXPECT_NEAR(WindowVolumes(reader, {1.5}, options).volume[0], 2 * 0.5 / kPi, 1e-6);
}

TEST(Volume, BadInputNamesTheFile) {
  testing::ScratchDir dir;
  const std::string path = WriteSines(dir, "short.wav", {0.5}, 0.5, SampleEncoding::kPcm16);
  AudioReader reader(path);
  auto expect_error = [&](const std::vector<double>& centres, VolumeOptions o, const std::string& what) {
    try {
      WindowVolumes(reader, centres, o);
      ADD_FAILURE() << "no error for " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("short.wav"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error({0.25}, VolumeOptions{}, "shorter than");
  VolumeOptions small;
  small.window_s = 0.1;
  expect_error({0.9}, small, "outside the recording");
  small.channels = {1};
  expect_error({0.25}, small, "channel 1 is out of range");
  const std::string text = dir.Write("not_audio.wav", "this is not audio");
  EXPECT_THROW(AudioReader{text}, InputError);
}

TEST(Heuristic, LoudestAndQuietestWithTiesToTheEarlierImage) {
  // 10 images: floor(0.15 * 10) = 1 Positive and 1 Negative.
  // Ties: the two loudest (0.9) go to the earlier image, index 2.
  const std::vector<double> ratio = {0.1, 0.5, 0.9, 0.9, 0.3, 0.05, 0.05, 0.6, 0.4, 0.2};
  const Classification c = ClassifyByVolume(ratio, HeuristicOptions{});
  EXPECT_EQ(c.num_positive, 1);
  EXPECT_EQ(c.num_negative, 1);
  EXPECT_EQ(c.labels[2], HeuristicLabel::kPositive);
  EXPECT_EQ(c.labels[3], HeuristicLabel::kInconclusive);
  EXPECT_EQ(c.labels[5], HeuristicLabel::kNegative);
  EXPECT_EQ(c.labels[6], HeuristicLabel::kInconclusive);
  EXPECT_EQ(*c.positive_threshold, 0.9);
  EXPECT_EQ(*c.negative_threshold, 0.05);
  // 30% and 30% of 10: three each.
  const Classification d = ClassifyByVolume(ratio, HeuristicOptions{0.3, 0.3});
  EXPECT_EQ(d.num_positive, 3);
  EXPECT_EQ(d.num_negative, 3);
  EXPECT_EQ(d.labels[7], HeuristicLabel::kPositive);  // 0.6
  EXPECT_EQ(d.labels[0], HeuristicLabel::kNegative);  // 0.1
}

TEST(Heuristic, PrecisionCountsBothClasses) {
  using L = HeuristicLabel;
  const std::vector<L> labels = {L::kPositive, L::kPositive, L::kNegative, L::kNegative, L::kInconclusive};
  const std::vector<bool> truth = {true, false, false, false, true};
  const HeuristicPrecision p = MeasurePrecision(labels, truth);
  EXPECT_DOUBLE_EQ(*p.positive, 0.5);
  EXPECT_DOUBLE_EQ(*p.negative, 1.0);
  EXPECT_DOUBLE_EQ(*p.overall, 0.75);
  const HeuristicPrecision all = Combine({p, MeasurePrecision({L::kPositive}, {true})});
  EXPECT_DOUBLE_EQ(*all.positive, 2.0 / 3.0);
  EXPECT_FALSE(MeasurePrecision({L::kInconclusive}, {true}).positive.has_value());
  std::string error;
  EXPECT_FALSE((HeuristicOptions{0.6, 0.5}).IsValid(&error));
}

TEST(Noise, MeasuredSnrMatchesWithinATenthOfADecibel) {
  testing::ScratchDir dir;
  const std::string clean = WriteSines(dir, "clean.wav", {0.3, 0.1}, 4.0, SampleEncoding::kFloat32);
  for (double snr : {0.0, 20.0, 40.0, 80.0}) {
    const std::string noisy = (dir.path() / ("noisy" + std::to_string(static_cast<int>(snr)) + ".wav")).string();
    const NoiseReport r = AddNoiseToFile(clean, noisy, NoiseOptions{snr, 5, 0});
    EXPECT_EQ(r.clipped_samples, 0);
    for (double measured : MeasureSnr(clean, noisy)) EXPECT_NEAR(measured, snr, 0.1) << snr;
    AudioReader out(noisy);
    EXPECT_EQ(out.sndfile_format(), AudioReader(clean).sndfile_format());  // the input's format
  }
  // Seeded: the same seed gives the same file, another seed another.
  const std::string a = (dir.path() / "a.wav").string(), b = (dir.path() / "b.wav").string(),
                    c = (dir.path() / "c.wav").string();
  AddNoiseToFile(clean, a, NoiseOptions{10, 1, 0});
  AddNoiseToFile(clean, b, NoiseOptions{10, 1, 0});
  AddNoiseToFile(clean, c, NoiseOptions{10, 2, 0});
  auto bytes = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(a), bytes(b));
  EXPECT_NE(bytes(a), bytes(c));
  // Nothing in the file depends on when it was written (libsndfile's PEAK
  // chunk holds a timestamp).
  EXPECT_EQ(bytes(a).find("PEAK"), std::string::npos);
}

TEST(Noise, IntegerFormatsClipAndCountAndTheInputIsNeverOverwritten) {
  testing::ScratchDir dir;
  const std::string clean = WriteSines(dir, "loud.wav", {0.99}, 1.0, SampleEncoding::kPcm16);
  const std::string noisy = (dir.path() / "loud_noisy.wav").string();
  const NoiseReport r = AddNoiseToFile(clean, noisy, NoiseOptions{0, 3, 0});  // as loud as the signal
  EXPECT_GT(r.clipped_samples, 0);
  EXPECT_THROW(AddNoiseToFile(clean, clean, NoiseOptions{}), InputError);
  // Per-window power: a recording with a loud and a quiet half gets noise
  // in proportion in each half, so the measured SNR still holds.
  const std::string halves = (dir.path() / "halves.wav").string();
  {
    AudioWriter w(halves, AudioFormat{44100, 1, SampleEncoding::kFloat32});
    std::vector<float> buf(88200);
    for (size_t i = 0; i < buf.size(); ++i) {
      buf[i] = static_cast<float>((i < 44100 ? 0.5 : 0.005) * std::sin(2 * kPi * 440.0 * static_cast<double>(i) / 44100.0));
    }
    w.Write(buf.data(), 88200);
    w.Close();
  }
  const std::string out = (dir.path() / "halves_noisy.wav").string();
  AddNoiseToFile(halves, out, NoiseOptions{20, 4, 1.0});
  EXPECT_NEAR(MeasureSnr(halves, out)[0], 20.0, 0.2);
}

TEST(SnrSweep, HeuristicDegradesWithNoiseOnTheSyntheticDataset) {
  testing::ScratchDir dir;
  synth::DatasetOptions d;
  d.out_dir = (dir.path() / "ds").string();
  d.scenes = 2;
  d.dynamic_scenes = 0;
  d.minutes = 1;
  d.seed = 1;
  synth::WriteSyntheticDataset(d);
  const std::vector<RecordingInput> recordings = FindRecordings(d.out_dir + "/train");
  ASSERT_EQ(recordings.size(), 2u);
  // The loud sources outside the camera's view are what the heuristic gets
  // wrong: (nearly) every false Positive is heard while one of them sounds.
  int false_positives = 0, during_offscreen = 0;
  for (const RecordingInput& r : recordings) {
    const RecordingHeuristic h = RunHeuristic(r, FrameTimeOptions{}, VolumeOptions{}, HeuristicOptions{});
    const std::vector<bool> truth = ReadLabels(r.labels_path, h.ratio.size());
    std::ifstream in(fs::path(d.out_dir) / "train" / r.name / "scene.json");
    const nlohmann::json scene = nlohmann::json::parse(in);
    for (size_t i = 0; i < h.ratio.size(); ++i) {
      if (h.classification.labels[i] != HeuristicLabel::kPositive || truth[i]) continue;
      ++false_positives;
      for (const auto& s : scene["offscreen_sources"]) {
        const double t0 = s["start_time_s"].get<double>(), t1 = t0 + s["duration_s"].get<double>();
        if (h.times_s[i] >= t0 - 0.5 && h.times_s[i] <= t1 + 0.5) {
          ++during_offscreen;
          break;
        }
      }
    }
  }
  EXPECT_GT(false_positives, 0);
  EXPECT_GE(during_offscreen, 0.8 * false_positives) << during_offscreen << " of " << false_positives;
  SweepOptions sweep;
  sweep.snr_db = {0.0, -20.0, std::nullopt};
  sweep.seeds = 2;
  const auto points = RunSnrSweep(recordings, FrameTimeOptions{}, VolumeOptions{}, HeuristicOptions{}, sweep);
  ASSERT_EQ(points.size(), 3u);
  ASSERT_TRUE(points[2].mean);
  // Without noise the heuristic is far better than chance; at 0 dB and
  // below it degrades, and does not crash.
  EXPECT_GT(*points[2].mean, 0.7);
  ASSERT_TRUE(points[0].mean);
  EXPECT_LT(*points[1].mean, *points[2].mean);
  EXPECT_EQ(points[0].per_seed.size(), 2u);
  EXPECT_EQ(points[2].per_seed.size(), 1u);  // no noise: one seed is enough
}

}  // namespace
}  // namespace avdet
