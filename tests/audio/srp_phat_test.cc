// SRP-PHAT (audio/srp_phat.h) and its peaks as boxes (baselines/srp_phat.h):
// one broadband source rendered into the synthetic dataset's 7-microphone
// array with exact fractional delays is found at its azimuth and column.
#include "avdet/audio/srp_phat.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "avdet/baselines/srp_phat.h"

namespace avdet {
namespace {

constexpr int kSrpRate = 44100;
constexpr double kSrpSound = 343;

// The synthetic array (synth/scene.h MicrophoneAt at rest): 0-5 on a 45 mm
// circle at 60 degree steps from +X in the horizontal plane, 6 the centre,
// 7 cm below the camera.
std::vector<cv::Vec3d> SyntheticArray() {
  std::vector<cv::Vec3d> mics;
  const cv::Vec3d centre(0, 0.07, 0);
  for (int m = 0; m < 6; ++m) {
    const double a = m * std::numbers::pi / 3;
    mics.push_back(centre + cv::Vec3d(0.045 * std::cos(a), 0, 0.045 * std::sin(a)));
  }
  mics.push_back(centre);
  return mics;
}

// A burst of white noise from a point `distance` m away at `azimuth`
// degrees (from the array's centre, in its plane), reaching microphone m
// after |source - p_m| / c: each channel is the burst delayed exactly (a
// phase ramp on its spectrum), `frames` samples interleaved.
std::vector<float> RenderBurst(const std::vector<cv::Vec3d>& mics, double azimuth, double distance, int frames,
                               unsigned seed) {
  const int n = 16384;
  std::mt19937 random(seed);
  std::normal_distribution<double> gauss(0, 0.1);
  cv::Mat noise(1, n, CV_64F), spectrum;
  for (int i = 0; i < n; ++i) noise.at<double>(0, i) = gauss(random);
  cv::dft(noise, spectrum, cv::DFT_COMPLEX_OUTPUT);
  const double rad = azimuth * std::numbers::pi / 180;
  const cv::Vec3d source = mics.back() + distance * cv::Vec3d(std::sin(rad), 0, std::cos(rad));
  std::vector<float> out(static_cast<size_t>(frames) * mics.size());
  for (size_t m = 0; m < mics.size(); ++m) {
    const double delay = cv::norm(source - mics[m]) / kSrpSound * kSrpRate;  // samples
    cv::Mat shifted = spectrum.clone(), signal;
    for (int k = 0; k < n; ++k) {
      const int f = k <= n / 2 ? k : k - n;  // signed frequency index
      const double phase = -2 * std::numbers::pi * f * delay / n;
      const cv::Vec2d x = spectrum.at<cv::Vec2d>(0, k);
      const double c = std::cos(phase), s = std::sin(phase);
      shifted.at<cv::Vec2d>(0, k) = {x[0] * c - x[1] * s, x[0] * s + x[1] * c};
    }
    // The Nyquist bin of a real signal stays real.
    shifted.at<cv::Vec2d>(0, n / 2)[1] = 0;
    cv::dft(shifted, signal, cv::DFT_INVERSE | cv::DFT_SCALE | cv::DFT_REAL_OUTPUT);
    for (int i = 0; i < frames; ++i) {
      out[static_cast<size_t>(i) * mics.size() + m] = static_cast<float>(signal.at<double>(0, 4000 + i));
    }
  }
  return out;
}

// The synthetic camera (focal 600 px, 1200 x 400), or one of the same focal
// length twice as wide (`wide`), in which 45 degrees is not the image's edge.
baselines::ArrayGeometry SyntheticGeometry(bool wide = false) {
  baselines::ArrayGeometry g;
  g.microphones = SyntheticArray();
  g.focal = 600;
  g.cx = wide ? 1200 : 600;
  g.cy = 200;
  g.width = wide ? 2400 : 1200;
  g.height = 400;
  g.has_road = true;
  g.camera_height = 1.2;
  g.lane_depths = {25, 28.5};
  return g;
}

TEST(SrpPhat, OneBroadbandSourceIsFoundAtItsAzimuthAndColumn) {
  const std::vector<cv::Vec3d> mics = SyntheticArray();
  const baselines::ArrayGeometry geometry = SyntheticGeometry(/*wide=*/true);
  baselines::SrpPhatOptions box_options;
  box_options.max_peaks = 1;
  SteeredPowerOptions options;
  for (const double azimuth : {-40.0, -10.0, 0.0, 25.0, 45.0}) {
    SCOPED_TRACE(azimuth);
    const std::vector<float> snippet = RenderBurst(mics, azimuth, 20, 8820, 7);
    const SteeredPower p = SrpPhat(snippet, kSrpRate, mics, options);
    ASSERT_EQ(p.azimuth.size(), p.power.size());
    ASSERT_EQ(p.azimuth.size(), 1440u);  // 360 degrees in steps of 0.25
    const size_t at = static_cast<size_t>(std::max_element(p.power.begin(), p.power.end()) - p.power.begin());
    const double found = baselines::RefinedPeakAzimuth(p.azimuth, p.power, at);
    EXPECT_NEAR(found, azimuth, 2.0);
    // A lone coherent source: the pairs agree, the power is near its maximum 1.
    EXPECT_GT(p.power[at], 0.9);
    EXPECT_LE(p.power[at], 1.0 + 1e-9);
    const double column = geometry.cx + geometry.focal * std::tan(azimuth * std::numbers::pi / 180);
    EXPECT_NEAR(baselines::AzimuthColumn(found, geometry), column, 4.0);
    const std::vector<Detection> boxes = baselines::SrpPhatBoxes(p.azimuth, p.power, geometry, box_options);
    ASSERT_EQ(boxes.size(), 1u);
    const Box& b = boxes[0].box;
    EXPECT_NEAR(b.x + b.w / 2, column, 4.0);
    EXPECT_DOUBLE_EQ(boxes[0].score, p.power[at]);
    // The road's band: a 2 m vehicle at the near lane (25 m) down to the road.
    EXPECT_NEAR(b.y, 200 + 600 * (1.2 - 2.0) / 25, 1e-9);
    EXPECT_NEAR(b.y + b.h, 200 + 600 * 1.2 / 25, 1e-9);
  }
}

// Sound incoherent between the microphones (independent noise) steers to
// nothing: its power stays far below a source's, and no box passes the
// default threshold.
TEST(SrpPhat, IncoherentNoiseGivesNoBox) {
  const std::vector<cv::Vec3d> mics = SyntheticArray();
  std::mt19937 random(3);
  std::normal_distribution<double> gauss(0, 0.1);
  std::vector<float> snippet(8820 * mics.size());
  for (float& s : snippet) s = static_cast<float>(gauss(random));
  const SteeredPower p = SrpPhat(snippet, kSrpRate, mics, SteeredPowerOptions{});
  EXPECT_LT(*std::max_element(p.power.begin(), p.power.end()), 0.1);
  EXPECT_TRUE(baselines::SrpPhatBoxes(p.azimuth, p.power, SyntheticGeometry(), baselines::SrpPhatOptions{}).empty());
}

// Its sidelobes (up to 0.3 of its power on this array) are dropped by
// `relative`.
TEST(SrpPhat, ASourceBehindTheCameraOrOutsideTheImageGivesNoBox) {
  const std::vector<cv::Vec3d> mics = SyntheticArray();
  for (const double azimuth : {150.0, -120.0, 70.0}) {
    SCOPED_TRACE(azimuth);
    const SteeredPower p = SrpPhat(RenderBurst(mics, azimuth, 20, 8820, 11), kSrpRate, mics, SteeredPowerOptions{});
    const size_t at = static_cast<size_t>(std::max_element(p.power.begin(), p.power.end()) - p.power.begin());
    EXPECT_NEAR(p.azimuth[at], azimuth, 2.0);
    EXPECT_TRUE(baselines::SrpPhatBoxes(p.azimuth, p.power, SyntheticGeometry(), baselines::SrpPhatOptions{}).empty());
  }
}

TEST(SrpPhat, BadArraysAndSnippetsAreRefused) {
  const std::vector<cv::Vec3d> mics = SyntheticArray();
  std::vector<float> snippet(8820 * mics.size(), 0.f);
  EXPECT_THROW(SrpPhat(snippet, kSrpRate, {mics[0]}, SteeredPowerOptions{}), std::invalid_argument);
  EXPECT_THROW(SrpPhat(std::vector<float>(8821 * mics.size() + 1), kSrpRate, mics, SteeredPowerOptions{}),
               std::invalid_argument);
  // 10 m apart: more than a quarter of a 1024-sample frame of delay.
  EXPECT_THROW(SrpPhat(std::vector<float>(8820 * 2), kSrpRate, {cv::Vec3d(0, 0, 0), cv::Vec3d(10, 0, 0)},
                       SteeredPowerOptions{}),
               std::invalid_argument);
  // Silence: no bin has power, the power is 0 everywhere (no NaN).
  const SteeredPower p = SrpPhat(snippet, kSrpRate, mics, SteeredPowerOptions{});
  for (const double v : p.power) ASSERT_EQ(v, 0.0);
}

}  // namespace
}  // namespace avdet
