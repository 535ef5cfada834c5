#include "avdet/audio/volume.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <numeric>

#include "avdet/core/enum_names.h"
#include "avdet/core/random.h"
#include "avdet/core/error.h"

namespace avdet {

bool VolumeOptions::IsValid(std::string* error) const {
  if (!(window_s > 0 && window_s <= kMaxAudioWindowS)) return Invalid(error, "the audio window must lie in (0, 3600] s");
  for (size_t i = 0; i < channels.size(); ++i) {
    const int c = channels[i];
    if (c < 0) return Invalid(error, "channel " + std::to_string(c) + ": channels are numbered from 0");
    // A channel twice would weigh it twice in the average.
    for (size_t j = 0; j < i; ++j) {
      if (channels[j] == c) return Invalid(error, "--channels: channel " + std::to_string(c) + " is given twice");
    }
  }
  if (block_frames < 1 || block_frames > kMaxBlockFrames) {
    return Invalid(error, "the read block must hold 1 to " + std::to_string(kMaxBlockFrames) + " frames");
  }
  return true;
}

namespace {

constexpr EnumName<VolumeMeasure> kVolumeMeasureNames[] = {
    {VolumeMeasure::kRms, "rms"}, {VolumeMeasure::kMeanAbsolute, "mean-abs"}, {VolumeMeasure::kPeak, "peak"}};

}  // namespace

std::string_view VolumeMeasureName(VolumeMeasure measure) { return NameOf(kVolumeMeasureNames, measure); }

std::optional<VolumeMeasure> VolumeMeasureFromName(std::string_view name) { return ValueOf(kVolumeMeasureNames, name); }

namespace {

// Adds the run of `frames` interleaved frames to acc[u] (the measure's sum,
// or its maximum for kPeak) for every used channel u, and raises *peak to
// the run's largest |sample| over the used channels; acc may be null.
// When every channel is used, the frames are walked as one flat array in
// chunks of 8 frames, so the loop vectorises.
void AccumulateRun(const float* x, int64_t frames, int channels, const std::vector<int>& used,
                   bool all_channels, VolumeMeasure measure, double* acc, double* peak,
                   std::vector<double>& lane_sum, std::vector<double>& lane_max) {
  if (all_channels) {
    const size_t width = static_cast<size_t>(channels) * 8;
    lane_sum.assign(width, 0.0);
    lane_max.assign(width, 0.0);
    const size_t n = static_cast<size_t>(frames) * static_cast<size_t>(channels);
    size_t k = 0;
    double* ls = lane_sum.data();
    double* lm = lane_max.data();
    if (measure == VolumeMeasure::kRms) {
      for (; k + width <= n; k += width) {
        for (size_t j = 0; j < width; ++j) {
          const double v = x[k + j];
          ls[j] += v * v;
          lm[j] = std::max(lm[j], std::fabs(v));
        }
      }
    } else {
      for (; k + width <= n; k += width) {
        for (size_t j = 0; j < width; ++j) {
          const double a = std::fabs(static_cast<double>(x[k + j]));
          ls[j] += a;
          lm[j] = std::max(lm[j], a);
        }
      }
    }
    for (size_t j = 0; k + j < n; ++j) {  // the last frames (fewer than 8)
      const double v = x[k + j];
      ls[j] += measure == VolumeMeasure::kRms ? v * v : std::fabs(v);
      lm[j] = std::max(lm[j], std::fabs(v));
    }
    for (size_t j = 0; j < width; ++j) {
      const size_t c = j % static_cast<size_t>(channels);
      *peak = std::max(*peak, lm[j]);
      if (!acc) continue;
      if (measure == VolumeMeasure::kPeak) acc[c] = std::max(acc[c], lm[j]);
      else acc[c] += ls[j];
    }
    return;
  }
  const size_t count = used.size();
  for (int64_t k = 0; k < frames; ++k) {
    const float* f = x + k * channels;
    for (size_t u = 0; u < count; ++u) {
      const double v = f[used[u]];
      const double a = std::fabs(v);
      *peak = std::max(*peak, a);
      if (!acc) continue;
      if (measure == VolumeMeasure::kRms) acc[u] += v * v;
      else if (measure == VolumeMeasure::kMeanAbsolute) acc[u] += a;
      else acc[u] = std::max(acc[u], a);
    }
  }
}

}  // namespace

void AddNoise(const NoiseSpec& noise, Gaussian& gauss, float* block, int64_t frames, int channels) {
  for (int64_t i = 0; i < frames; ++i) {
    for (int c = 0; c < channels; ++c) {
      block[static_cast<size_t>(i * channels + c)] += static_cast<float>(noise.sigma[static_cast<size_t>(c)] * gauss.Next());
    }
  }
}

VolumeResult WindowVolumes(AudioReader& reader, const std::vector<double>& centres_s,
                           const VolumeOptions& options, const NoiseSpec* noise,
                           const std::vector<std::string>* names) {
  const int channels = reader.channels();
  const double fs = reader.sample_rate();
  const int64_t frames = reader.frames();
  VolumeResult result;
  result.sample_rate = reader.sample_rate();
  result.frames = frames;
  result.channels = options.channels;
  if (result.channels.empty()) {
    result.channels.resize(static_cast<size_t>(channels));
    std::iota(result.channels.begin(), result.channels.end(), 0);
  }
  for (int c : result.channels) {
    if (c < 0 || c >= channels) {
      throw InputError(reader.path(), "", "channel " + std::to_string(c) + " is out of range: the file has " +
                                              std::to_string(channels) + " channel(s), numbered from 0");
    }
  }
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  const int64_t window = std::max<int64_t>(1, std::llround(options.window_s * fs));
  if (frames < window) {
    throw InputError(reader.path(), "", "the recording (" + std::to_string(frames / fs) +
                                            " s) is shorter than the " + std::to_string(options.window_s) +
                                            " s window");
  }
  const double duration = static_cast<double>(frames) / fs;
  std::vector<int64_t> start(centres_s.size()), end(centres_s.size());
  for (size_t i = 0; i < centres_s.size(); ++i) {
    const double t = centres_s[i];
    if (!std::isfinite(t) || t < 0 || t > duration) {
      const std::string who = names ? (*names)[i] : "window " + std::to_string(i);
      throw InputError(reader.path(), who, "its time " + std::to_string(t) +
                                               " s lies outside the recording (0 to " +
                                               std::to_string(duration) + " s)");
    }
    const int64_t s0 = std::llround(t * fs) - window / 2;
    start[i] = std::clamp<int64_t>(s0, 0, frames);
    end[i] = std::clamp<int64_t>(s0 + window, 0, frames);
  }
  // Segments between consecutive boundaries.
  std::vector<int64_t> bounds;
  bounds.reserve(2 * centres_s.size() + 2);
  bounds.insert(bounds.end(), start.begin(), start.end());
  bounds.insert(bounds.end(), end.begin(), end.end());
  std::sort(bounds.begin(), bounds.end());
  bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
  const size_t used = result.channels.size();
  std::vector<double> segment(bounds.empty() ? 0 : (bounds.size() - 1) * used, 0.0);

  std::vector<float> block(static_cast<size_t>(options.block_frames) * static_cast<size_t>(channels));
  std::unique_ptr<Gaussian> gauss = noise ? std::make_unique<Gaussian>(noise->seed) : nullptr;
  const VolumeMeasure measure = options.measure;
  bool all_channels = static_cast<int>(result.channels.size()) == channels;
  for (size_t u = 0; all_channels && u < result.channels.size(); ++u) {
    all_channels = result.channels[u] == static_cast<int>(u);
  }
  std::vector<double> lane_sum, lane_max;
  double peak = 0;
  size_t seg = 0;  // the segment of the next sample: [bounds[seg], bounds[seg + 1])
  reader.Seek(0);
  for (int64_t pos = 0; pos < frames;) {
    const int64_t n = reader.Read(block.data(), std::min(options.block_frames, frames - pos));
    if (n <= 0) throw InputError(reader.path(), "frame " + std::to_string(pos), "read failed");
    if (gauss) AddNoise(*noise, *gauss, block.data(), n, channels);
    for (int64_t i = 0; i < n;) {
      // The run of samples up to the next boundary, and its segment (none
      // before the first boundary and after the last).
      const int64_t at = pos + i;
      double* acc = nullptr;
      int64_t stop = n;
      if (!bounds.empty() && at < bounds.front()) {
        stop = std::min<int64_t>(n, bounds.front() - pos);
      } else if (!bounds.empty() && at < bounds.back()) {
        while (bounds[seg + 1] <= at) ++seg;
        acc = &segment[seg * used];
        stop = std::min<int64_t>(n, bounds[seg + 1] - pos);
      }
      AccumulateRun(&block[static_cast<size_t>(i * channels)], stop - i, channels, result.channels,
                    all_channels, measure, acc, &peak, lane_sum, lane_max);
      i = stop;
    }
    pos += n;
  }
  result.max_magnitude = peak;
  result.volume.resize(centres_s.size());
  std::vector<double> sum(used);
  for (size_t w = 0; w < centres_s.size(); ++w) {
    const size_t s0 = static_cast<size_t>(std::lower_bound(bounds.begin(), bounds.end(), start[w]) - bounds.begin());
    const size_t s1 = static_cast<size_t>(std::lower_bound(bounds.begin(), bounds.end(), end[w]) - bounds.begin());
    std::fill(sum.begin(), sum.end(), 0.0);
    for (size_t s = s0; s < s1; ++s) {
      for (size_t u = 0; u < used; ++u) {
        const double x = segment[s * used + u];
        sum[u] = measure == VolumeMeasure::kPeak ? std::max(sum[u], x) : sum[u] + x;
      }
    }
    const double count = static_cast<double>(end[w] - start[w]);
    double v = 0;
    for (size_t u = 0; u < used; ++u) {
      v += measure == VolumeMeasure::kRms ? std::sqrt(sum[u] / count)
           : measure == VolumeMeasure::kMeanAbsolute ? sum[u] / count
                                                     : sum[u];
    }
    result.volume[w] = v / static_cast<double>(used);
  }
  return result;
}

std::vector<double> ChannelPower(AudioReader& reader) {
  const int channels = reader.channels();
  std::vector<double> power(static_cast<size_t>(channels), 0.0);
  std::vector<float> block(static_cast<size_t>(65536) * static_cast<size_t>(channels));
  reader.Seek(0);
  int64_t total = 0;
  for (;;) {
    const int64_t n = reader.Read(block.data(), 65536);
    if (n <= 0) break;
    for (int64_t i = 0; i < n; ++i) {
      for (int c = 0; c < channels; ++c) {
        const double v = block[static_cast<size_t>(i * channels + c)];
        power[static_cast<size_t>(c)] += v * v;
      }
    }
    total += n;
  }
  if (total == 0) throw InputError(reader.path(), "", "the recording holds no sample");
  for (double& p : power) p /= static_cast<double>(total);
  return power;
}

}  // namespace avdet
