#include "avdet/audio/volume.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "avdet/audio/gaussian.h"
#include "avdet/core/error.h"

namespace avdet {

std::string_view VolumeMeasureName(VolumeMeasure measure) {
  return measure == VolumeMeasure::kRms ? "rms" : "mean-abs";
}

std::optional<VolumeMeasure> VolumeMeasureFromName(std::string_view name) {
  if (name == "rms") return VolumeMeasure::kRms;
  if (name == "mean-abs") return VolumeMeasure::kMeanAbsolute;
  return std::nullopt;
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
  if (!(options.window_s > 0)) throw InputError(reader.path(), "", "the window must be longer than 0 s");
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
  const bool rms = options.measure == VolumeMeasure::kRms;
  double peak = 0;
  size_t seg = 0;  // the segment of the next sample: [bounds[seg], bounds[seg + 1])
  reader.Seek(0);
  for (int64_t pos = 0; pos < frames;) {
    const int64_t n = reader.Read(block.data(), std::min(options.block_frames, frames - pos));
    if (n <= 0) throw InputError(reader.path(), "frame " + std::to_string(pos), "read failed");
    if (gauss) {
      for (int64_t i = 0; i < n; ++i) {
        for (int c = 0; c < channels; ++c) {
          block[static_cast<size_t>(i * channels + c)] +=
              static_cast<float>(noise->sigma[static_cast<size_t>(c)] * gauss->Next());
        }
      }
    }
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
      for (int64_t k = i; k < stop; ++k) {
        const float* x = &block[static_cast<size_t>(k * channels)];
        for (size_t u = 0; u < used; ++u) {
          const double v = x[result.channels[u]];
          const double a = std::fabs(v);
          peak = std::max(peak, a);
          if (acc) acc[u] += rms ? v * v : a;
        }
      }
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
      for (size_t u = 0; u < used; ++u) sum[u] += segment[s * used + u];
    }
    const double count = static_cast<double>(end[w] - start[w]);
    double v = 0;
    for (size_t u = 0; u < used; ++u) v += rms ? std::sqrt(sum[u] / count) : sum[u] / count;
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
