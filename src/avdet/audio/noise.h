// White Gaussian noise at a given signal-to-noise ratio.
//
// Global (default): per channel, the signal power P is the mean square over
// the whole recording, and the noise is N(0, P / 10^(SNR/10)). Per window:
// P is measured over consecutive windows of `window_s` seconds instead, so
// quiet and loud stretches get noise in proportion. Seeded: the same input,
// SNR and seed give the same output. The output keeps the input's format;
// integer formats clip, and the clipped samples are counted.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace avdet {

// The SNRs noise is added at: from noise a hundred orders of magnitude
// above the signal to four hundred below.
inline constexpr double kMinSnrDb = -200, kMaxSnrDb = 400;
// The longest window the signal power is measured over, seconds.
inline constexpr double kMaxPowerWindowS = 3600;

// The standard deviation of white noise at `snr_db` dB below a signal of
// mean power `signal_power`: sqrt(P * 10^(-SNR/10)). One formula for
// `avdet noise` and the SNR sweep.
inline double NoiseSigma(double signal_power, double snr_db) {
  return std::sqrt(signal_power * std::pow(10.0, -snr_db / 10.0));
}

struct NoiseOptions {
  double snr_db = 40;   // signal-to-noise ratio in dB, [kMinSnrDb, kMaxSnrDb]
  uint64_t seed = 0;    // of the noise (core/random.h's Gaussian)
  double window_s = 0;  // 0: signal power over the whole recording; else per window, (0, kMaxPowerWindowS] s

  bool IsValid(std::string* error) const;
};

struct NoiseReport {
  std::vector<double> signal_power;  // per channel, global mean square
  std::vector<double> noise_sigma;   // per channel (global mode)
  int64_t clipped_samples = 0;
  int64_t frames = 0;
};

// Throws InputError when `in` cannot be read, or when `out` is `in`.
NoiseReport AddNoiseToFile(const std::string& in, const std::string& out, const NoiseOptions& options);

// Per channel 10 log10(P_signal / P_difference), from two recordings of the
// same length: the measured SNR of `noisy` against `clean`.
std::vector<double> MeasureSnr(const std::string& clean, const std::string& noisy);

}  // namespace avdet
