// The SNR sweep of Fig. 4: the volume heuristic's precision on recordings
// corrupted with white Gaussian noise at each SNR, over several seeds.
// Noise is added to the samples as they are read (audio/noise.h's global
// definition: sigma^2 = P_channel / 10^(SNR/10)); no noisy file is written.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "avdet/audio/heuristic.h"

namespace avdet {

// The most noise seeds per SNR.
inline constexpr int kMaxSweepSeeds = 1000;

struct SweepOptions {
  // The SNRs in dB, each in [kMinSnrDb, kMaxSnrDb] (audio/noise.h); nullopt: no noise.
  std::vector<std::optional<double>> snr_db = {0.0, 20.0, 40.0, 60.0, 80.0, std::nullopt};
  int seeds = 3;      // noise seeds per SNR, 1..kMaxSweepSeeds (one run without noise)
  uint64_t seed = 1;  // the seeds are DeriveSeed(seed, ...) (core/random.h)

  bool IsValid(std::string* error) const;
};

struct SweepPoint {
  std::optional<double> snr_db;             // nullopt: no noise
  std::vector<HeuristicPrecision> per_seed;  // over all recordings
  // Mean and sample standard deviation over seeds of the overall, Positive
  // and Negative precision (nullopt where a class was empty).
  std::optional<double> mean, stddev, positive_mean, negative_mean;
};

std::vector<SweepPoint> RunSnrSweep(const std::vector<RecordingInput>& recordings,
                                    const FrameTimeOptions& times, const VolumeOptions& volume,
                                    const HeuristicOptions& heuristic, const SweepOptions& sweep);

}  // namespace avdet
