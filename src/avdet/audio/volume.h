// Windowed audio volume, streamed: one pass over the recording in blocks,
// however long it is.
//
// For each window [centre - w/2, centre + w/2) (clipped to the recording),
// each chosen channel's volume is its RMS (default), its mean absolute
// amplitude or its peak |sample| over the window, and the window's volume V
// is the mean over the channels. V0 is the recording's maximum magnitude: the largest |sample|
// over the chosen channels and the whole recording. Samples are floats in
// [-1, 1] as libsndfile scales them.
//
// The timeline is cut at every window boundary; each sample is added once,
// to the segment it falls in, and a window's sum is the sum of its segments.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "avdet/core/random.h"
#include "avdet/io/audio_file.h"

namespace avdet {

enum class VolumeMeasure { kRms, kMeanAbsolute, kPeak };
std::string_view VolumeMeasureName(VolumeMeasure measure);
std::optional<VolumeMeasure> VolumeMeasureFromName(std::string_view name);

// The longest audio window per image, seconds.
inline constexpr double kMaxAudioWindowS = 3600;

// The most frames read at a time.
inline constexpr int64_t kMaxBlockFrames = int64_t{1} << 24;

struct VolumeOptions {
  double window_s = 1.0;                        // per image, centred on its time, (0, kMaxAudioWindowS] s
  VolumeMeasure measure = VolumeMeasure::kRms;  // per channel, then averaged over channels
  std::vector<int> channels;                    // 0-based, each >= 0; empty: every channel
  int64_t block_frames = 1 << 16;               // frames read at a time, 1..kMaxBlockFrames

  // The ranges above (a channel beyond the file's is found when it is read).
  bool IsValid(std::string* error) const;
};

// White Gaussian noise added to the samples as they are read.
struct NoiseSpec {
  std::vector<double> sigma;  // per file channel (all channels)
  uint64_t seed = 0;
};

// Adds the noise of `frames` interleaved frames of `channels` channels to
// `block`, drawing from `gauss` (seeded with noise.seed once per
// recording) frame by frame, channel by channel: the one order every
// reader of a noisy recording draws in, so that they all see the same noise.
void AddNoise(const NoiseSpec& noise, Gaussian& gauss, float* block, int64_t frames, int channels);

struct VolumeResult {
  std::vector<double> volume;   // V per window, in the order given
  double max_magnitude = 0;     // V0
  int sample_rate = 0;
  int64_t frames = 0;
  std::vector<int> channels;    // the channels used
};

// Throws InputError naming the file: a channel index out of range, a
// recording shorter than the window, a centre outside the recording
// (`names[i]`, when given, names window i in the message).
VolumeResult WindowVolumes(AudioReader& reader, const std::vector<double>& centres_s,
                           const VolumeOptions& options, const NoiseSpec* noise = nullptr,
                           const std::vector<std::string>* names = nullptr);

// Mean square of each channel over the whole recording (one pass).
std::vector<double> ChannelPower(AudioReader& reader);

}  // namespace avdet
