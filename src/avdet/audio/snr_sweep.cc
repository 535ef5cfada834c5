#include "avdet/audio/snr_sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "avdet/audio/noise.h"
#include "avdet/core/error.h"
#include "avdet/core/random.h"

namespace avdet {

bool SweepOptions::IsValid(std::string* error) const {
  if (snr_db.empty()) return Invalid(error, "the sweep needs at least one SNR");
  for (size_t i = 0; i < snr_db.size(); ++i) {
    const std::optional<double>& snr = snr_db[i];
    if (std::find(snr_db.begin(), snr_db.begin() + static_cast<std::ptrdiff_t>(i), snr) !=
        snr_db.begin() + static_cast<std::ptrdiff_t>(i)) {
      char text[32] = "\"none\"";
      if (snr) std::snprintf(text, sizeof text, "%g dB", *snr);
      return Invalid(error, "--snr: " + std::string(text) + " is given twice");
    }
    if (snr && !(*snr >= kMinSnrDb && *snr <= kMaxSnrDb)) {
      return Invalid(error, "an SNR must lie in [" + std::to_string(static_cast<int>(kMinSnrDb)) + ", " +
                                std::to_string(static_cast<int>(kMaxSnrDb)) + "] dB, found " + std::to_string(*snr));
    }
  }
  if (seeds < 1 || seeds > kMaxSweepSeeds) {
    return Invalid(error, "--seeds must lie in [1, " + std::to_string(kMaxSweepSeeds) + "]");
  }
  return true;
}
namespace {

void Summarise(SweepPoint* p) {
  auto stats = [&](auto get, std::optional<double>* mean, std::optional<double>* sd) {
    std::vector<double> v;
    for (const HeuristicPrecision& h : p->per_seed) {
      if (const std::optional<double> x = get(h)) v.push_back(*x);
    }
    if (v.empty()) return;
    double m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    *mean = m;
    if (sd) {
      double s = 0;
      for (double x : v) s += (x - m) * (x - m);
      *sd = v.size() > 1 ? std::sqrt(s / static_cast<double>(v.size() - 1)) : 0.0;
    }
  };
  stats([](const HeuristicPrecision& h) { return h.overall; }, &p->mean, &p->stddev);
  stats([](const HeuristicPrecision& h) { return h.positive; }, &p->positive_mean, nullptr);
  stats([](const HeuristicPrecision& h) { return h.negative; }, &p->negative_mean, nullptr);
}

}  // namespace

std::vector<SweepPoint> RunSnrSweep(const std::vector<RecordingInput>& recordings,
                                    const FrameTimeOptions& times, const VolumeOptions& volume,
                                    const HeuristicOptions& heuristic, const SweepOptions& sweep) {
  // Signal power per recording and channel, once.
  std::vector<std::vector<double>> power;
  for (const RecordingInput& r : recordings) {
    AudioReader reader(r.audio_path);
    power.push_back(ChannelPower(reader));
  }
  std::vector<SweepPoint> points;
  for (const std::optional<double>& snr : sweep.snr_db) {
    SweepPoint point;
    point.snr_db = snr;
    const int seeds = snr ? sweep.seeds : 1;  // without noise every seed is the same
    for (int s = 0; s < seeds; ++s) {
      std::vector<HeuristicPrecision> parts;
      for (size_t k = 0; k < recordings.size(); ++k) {
        NoiseSpec noise;
        if (snr) {
          for (double p : power[k]) noise.sigma.push_back(NoiseSigma(p, *snr));
          noise.seed = DeriveSeed(sweep.seed, static_cast<uint64_t>(s) * 7919ULL + k);
        }
        const RecordingHeuristic r = RunHeuristic(recordings[k], times, volume, heuristic, snr ? &noise : nullptr);
        if (r.precision) parts.push_back(*r.precision);
      }
      point.per_seed.push_back(Combine(parts));
    }
    Summarise(&point);
    points.push_back(std::move(point));
  }
  return points;
}

}  // namespace avdet
