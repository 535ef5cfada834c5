// Per-image audio snippets read in one pass: for images at times t_i, the
// `length` frames starting at round(t_i * rate) - length / 2, all channels
// interleaved, with frames before the recording's start or past its end
// zero. The recording is read once from the start, in time order, keeping
// only the frames the pending snippets need (memory: one snippet and one
// block, whatever the recording's length).
//
// With `noise`, white Gaussian noise is added to every frame read as
// `WindowVolumes` adds it (audio/volume.h: one seeded stream over the
// recording's frames in order, channel by channel), so the snippets carry
// exactly the noise the volume heuristic measured under the same NoiseSpec.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "avdet/audio/volume.h"
#include "avdet/io/audio_file.h"

namespace avdet {

// The most frames one snippet may have (ten minutes at 48 kHz).
inline constexpr int64_t kMaxSnippetFrames = int64_t{48000} * 600;

// Calls `fn(i, interleaved)` once per entry of `centres_s`, in increasing
// order of time (ties: in order of i); `interleaved` holds length *
// channels samples. Throws InputError when the recording cannot be read and
// std::invalid_argument when `length` is out of (0, kMaxSnippetFrames] or
// a time is not finite.
// Throws InputError naming the recording, as the volume heuristic does
// (WindowVolumes), when it is shorter than a snippet of `length` frames or
// a time of `centres_s` lies outside it (0 to its duration); `names[i]`,
// when given, names snippet i (the image) in the message. A snippet of
// such a time would be all or mostly zeros.
void CheckSnippetTimes(const AudioReader& reader, const std::vector<double>& centres_s, int64_t length,
                       const std::vector<std::string>* names = nullptr);

void ForEachSnippet(AudioReader& reader, const std::vector<double>& centres_s, int64_t length, const NoiseSpec* noise,
                    const std::function<void(size_t, const std::vector<float>&)>& fn);

}  // namespace avdet
