// GCC-PHAT maps (audio/gcc_phat.h): a known delay between two channels
// peaks at its lag row, identical channels at lag 0, the edge cases give
// R = 0 (0.5 stored), and bad options are refused.
#include "avdet/audio/gcc_phat.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace avdet {
namespace {

constexpr int kGccRate = 44100;

// White noise, `length` samples, with channel 1 = channel 0 delayed by
// `delay` whole samples (interleaved, two channels).
std::vector<float> DelayedPair(int length, int delay, unsigned seed) {
  std::mt19937 random(seed);
  std::normal_distribution<float> gauss(0, 0.1f);
  std::vector<float> x(static_cast<size_t>(length + std::abs(delay)));
  for (float& v : x) v = gauss(random);
  std::vector<float> out(2 * static_cast<size_t>(length));
  const int lead = std::max(0, -delay), lag = std::max(0, delay);
  for (int s = 0; s < length; ++s) {
    out[2 * static_cast<size_t>(s)] = x[static_cast<size_t>(s + lag)];
    out[2 * static_cast<size_t>(s) + 1] = x[static_cast<size_t>(s + lead)];  // channel 0 at s - delay
  }
  return out;
}

// The lag row of each column's largest value.
std::vector<int> PeakRows(const std::vector<float>& map, int lags, int columns) {
  std::vector<int> rows;
  for (int t = 0; t < columns; ++t) {
    int best = 0;
    for (int r = 1; r < lags; ++r) {
      if (map[static_cast<size_t>(r) * columns + t] > map[static_cast<size_t>(best) * columns + t]) best = r;
    }
    rows.push_back(best);
  }
  return rows;
}

TEST(GccPhat, AKnownDelayPeaksAtItsLagRow) {
  GccPhatOptions o;  // 64 lags over +-0.4 ms, 32 columns
  for (const int d : {-12, -5, 3, 9, 15}) {
    const std::vector<float> snippet = DelayedPair(kGccRate, d, 7 + static_cast<unsigned>(d + 20));
    const std::vector<float> map = GccPhatMaps(snippet, 2, {0, 1}, kGccRate, o);
    ASSERT_EQ(map.size(), static_cast<size_t>(o.lags * o.frames));
    const double tau = static_cast<double>(d) / kGccRate;
    const double want = (tau + o.max_delay_s) / (2 * o.max_delay_s) * (o.lags - 1);
    for (const int r : PeakRows(map, o.lags, o.frames)) EXPECT_LE(std::abs(r - want), 1.0) << "delay " << d;
    for (const float v : map) {
      EXPECT_GE(v, 0.f);
      EXPECT_LE(v, 1.f);
    }
    // Swapping the channels mirrors the rows: the delay's sign flips.
    const std::vector<float> swapped = GccPhatMaps(snippet, 2, {1, 0}, kGccRate, o);
    for (int r = 0; r < o.lags; ++r) {
      for (int t = 0; t < o.frames; ++t) {
        EXPECT_NEAR(swapped[static_cast<size_t>(r) * o.frames + t],
                    map[static_cast<size_t>(o.lags - 1 - r) * o.frames + t], 1e-5);
      }
    }
  }
}

TEST(GccPhat, IdenticalChannelsPeakAtLagZeroWithOneThere) {
  GccPhatOptions o;
  o.lags = 65;  // a row at tau = 0 exactly
  const std::vector<float> snippet = DelayedPair(kGccRate, 0, 3);  // 85 frames, in every one of 32 spans
  const std::vector<float> map = GccPhatMaps(snippet, 2, {0, 1}, kGccRate, o);
  for (int t = 0; t < o.frames; ++t) EXPECT_NEAR(map[32 * static_cast<size_t>(o.frames) + t], 1.0, 1e-6);
  for (const int r : PeakRows(map, o.lags, o.frames)) EXPECT_EQ(r, 32);
}

TEST(GccPhat, PairsInOrderAndTheEdgeCasesStoreZeroCorrelation) {
  GccPhatOptions o;
  o.lags = 8;
  o.frames = 4;
  // Three channels: (0,1), (0,2), (1,2); channel 2 silent.
  const std::vector<float> two = DelayedPair(8192, 4, 1);
  std::vector<float> three(3 * 8192);
  for (size_t s = 0; s < 8192; ++s) {
    three[3 * s] = two[2 * s];
    three[3 * s + 1] = two[2 * s + 1];
  }
  const std::vector<float> maps = GccPhatMaps(three, 3, {0, 1, 2}, kGccRate, o);
  ASSERT_EQ(maps.size(), 3u * 8 * 4);
  const std::vector<float> first = GccPhatMaps(two, 2, {0, 1}, kGccRate, o);
  for (size_t i = 0; i < first.size(); ++i) EXPECT_NEAR(maps[i], first[i], 1e-6);
  for (size_t i = first.size(); i < maps.size(); ++i) EXPECT_EQ(maps[i], 0.5f);  // a channel of zeros
  EXPECT_EQ(GccPairIndex(0, 1, 3), 0u);
  EXPECT_EQ(GccPairIndex(0, 2, 3), 1u);
  EXPECT_EQ(GccPairIndex(1, 2, 3), 2u);
  EXPECT_EQ(GccPairIndex(4, 5, 6), 14u);
  // One microphone: no pair, no map.
  EXPECT_TRUE(GccPhatMaps(two, 2, {1}, kGccRate, o).empty());
  // A snippet shorter than a frame: one zero-padded frame, in column 0.
  GccPhatOptions odd = o;
  odd.lags = 9;  // row 4: lag 0
  const std::vector<float> short_one = GccPhatMaps(DelayedPair(300, 0, 2), 2, {0, 1}, kGccRate, odd);
  EXPECT_NEAR(short_one[4 * 4], 1.0f, 1e-6);
  for (int r = 0; r < 9; ++r) {
    for (int t = 1; t < 4; ++t) EXPECT_EQ(short_one[static_cast<size_t>(r) * 4 + t], 0.5f);
  }
  // More columns than frames: the spans without a frame's start hold 0.5.
  GccPhatOptions many = o;
  many.frames = 64;
  const std::vector<float> sparse = GccPhatMaps(DelayedPair(4096, 0, 5), 2, {0, 1}, kGccRate, many);
  int empty = 0;
  for (int t = 0; t < 64; ++t) empty += sparse[static_cast<size_t>(t)] == 0.5f;
  EXPECT_EQ(empty, 64 - 7);  // 7 frames of 1024 at hop 512 in 4096 samples
  // No bin in the band: 0.5 everywhere.
  GccPhatOptions narrow = o;
  narrow.min_hz = 10;
  narrow.max_hz = 20;
  for (const float v : GccPhatMaps(two, 2, {0, 1}, kGccRate, narrow)) EXPECT_EQ(v, 0.5f);
  // An empty snippet.
  for (const float v : GccPhatMaps({}, 2, {0, 1}, kGccRate, o)) EXPECT_EQ(v, 0.5f);
}

TEST(GccPhat, RefusesBadOptionsAndInputs) {
  const auto bad = [](auto change) {
    GccPhatOptions o;
    change(o);
    std::string error;
    EXPECT_FALSE(o.IsValid(&error));
    EXPECT_FALSE(error.empty());
    EXPECT_THROW(GccPhatMaps(std::vector<float>(2048), 2, {0, 1}, kGccRate, o), std::invalid_argument);
  };
  bad([](GccPhatOptions& o) { o.fft_size = 1023; });
  bad([](GccPhatOptions& o) { o.fft_size = 8; });
  bad([](GccPhatOptions& o) { o.min_hz = 7000; });
  bad([](GccPhatOptions& o) { o.max_hz = std::nan(""); });
  bad([](GccPhatOptions& o) { o.max_delay_s = 0; });
  bad([](GccPhatOptions& o) { o.max_delay_s = 0.5; });
  bad([](GccPhatOptions& o) { o.lags = 1; });
  bad([](GccPhatOptions& o) { o.lags = kMaxGccSide + 1; });
  bad([](GccPhatOptions& o) { o.frames = 0; });
  EXPECT_TRUE(GccPhatOptions{}.IsValid(nullptr));
  const GccPhatOptions o;
  EXPECT_THROW(GccPhatMaps(std::vector<float>(2047), 2, {0, 1}, kGccRate, o), std::invalid_argument);  // not whole frames
  EXPECT_THROW(GccPhatMaps(std::vector<float>(2048), 2, {0, 2}, kGccRate, o), std::invalid_argument);  // no channel 2
  EXPECT_THROW(GccPhatMaps(std::vector<float>(2048), 2, {1, 1}, kGccRate, o), std::invalid_argument);  // twice
  EXPECT_THROW(GccPhatMaps(std::vector<float>(2048), 2, {0, 1}, 0, o), std::invalid_argument);
  EXPECT_THROW(GccPhatMaps(std::vector<float>(2048), 0, {}, kGccRate, o), std::invalid_argument);
}

TEST(GccPhat, SixChannelSnippetsTakeAFewMillisecondsEach) {
  // 1 s of six channels at 44.1 kHz, the models' 64 x 32 maps: 15 pairs.
  std::mt19937 random(9);
  std::normal_distribution<float> gauss(0, 0.1f);
  std::vector<float> snippet(6 * static_cast<size_t>(kGccRate));
  for (float& v : snippet) v = gauss(random);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(GccPhatMaps(snippet, 6, {0, 1, 2, 3, 4, 5}, kGccRate, GccPhatOptions{}).size(), 15u * 64 * 32);
  }
  const double each = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / 20;
  RecordProperty("ms_per_snippet", std::to_string(each * 1000));
  EXPECT_LT(each, 0.2) << "2,700 snippets must take seconds, not many minutes";  // measured: 11-16 ms here
}

}  // namespace
}  // namespace avdet
