#include "avdet/audio/snippets.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>

#include "avdet/core/error.h"
#include "avdet/core/random.h"

namespace avdet {

void CheckSnippetTimes(const AudioReader& reader, const std::vector<double>& centres_s, int64_t length,
                       const std::vector<std::string>* names) {
  const int rate = reader.sample_rate();
  const int64_t frames = reader.frames();
  if (frames < length) {
    throw InputError(reader.path(), "", "the recording (" + std::to_string(static_cast<double>(frames) / rate) +
                                            " s) is shorter than the " +
                                            std::to_string(static_cast<double>(length) / rate) + " s snippet");
  }
  const double duration = static_cast<double>(frames) / rate;
  for (size_t i = 0; i < centres_s.size(); ++i) {
    const double t = centres_s[i];
    if (!std::isfinite(t) || t < 0 || t > duration) {
      throw InputError(reader.path(), names ? (*names)[i] : "snippet " + std::to_string(i),
                       "its time " + std::to_string(t) + " s lies outside the recording (0 to " +
                           std::to_string(duration) + " s)");
    }
  }
}

void ForEachSnippet(AudioReader& reader, const std::vector<double>& centres_s, int64_t length, const NoiseSpec* noise,
                    const std::function<void(size_t, const std::vector<float>&)>& fn) {
  if (length <= 0 || length > kMaxSnippetFrames) {
    throw std::invalid_argument("a snippet of " + std::to_string(length) + " frames: expected 1 to " +
                                std::to_string(kMaxSnippetFrames));
  }
  const int c = reader.channels();
  const int rate = reader.sample_rate();
  const int64_t frames = reader.frames();
  if (noise && noise->sigma.size() < static_cast<size_t>(c)) {
    throw std::invalid_argument("noise: " + std::to_string(noise->sigma.size()) + " sigma(s) for " +
                                std::to_string(c) + " channels");
  }
  std::vector<int64_t> start(centres_s.size());
  for (size_t i = 0; i < centres_s.size(); ++i) {
    if (!std::isfinite(centres_s[i]) || std::fabs(centres_s[i]) > 1e9) {
      throw std::invalid_argument("snippet " + std::to_string(i) + ": its time is not a finite number of seconds");
    }
    start[i] = std::llround(centres_s[i] * rate) - length / 2;
  }
  std::vector<size_t> order(centres_s.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return start[a] < start[b]; });

  // buffer holds frames [buffer_start, read_pos) of the (noisy) recording.
  std::deque<float> buffer;
  int64_t buffer_start = 0, read_pos = 0;
  std::unique_ptr<Gaussian> gauss = noise ? std::make_unique<Gaussian>(noise->seed) : nullptr;
  constexpr int64_t kBlock = 4096;
  std::vector<float> block(static_cast<size_t>(kBlock) * static_cast<size_t>(c));
  std::vector<float> snippet(static_cast<size_t>(length) * static_cast<size_t>(c));
  reader.Seek(0);
  for (const size_t i : order) {
    const int64_t from = start[i], to = from + length;
    // Drop what no later snippet needs (later snippets start at or after `from`).
    const int64_t drop = std::clamp<int64_t>(from - buffer_start, 0, read_pos - buffer_start);
    buffer.erase(buffer.begin(), buffer.begin() + drop * c);
    buffer_start += drop;
    if (buffer.empty()) {
      // Nothing kept: the buffer restarts at the read position.
      buffer_start = read_pos;
    }
    while (read_pos < std::min(to, frames)) {
      const int64_t n = reader.Read(block.data(), std::min(kBlock, frames - read_pos));
      if (n <= 0) throw InputError(reader.path(), "frame " + std::to_string(read_pos), "read failed");
      if (gauss) AddNoise(*noise, *gauss, block.data(), n, c);
      // Frames before the first snippet's start are not kept.
      const int64_t keep_from = std::max<int64_t>(0, std::min<int64_t>(n, from - read_pos));
      if (buffer.empty()) buffer_start = read_pos + keep_from;
      buffer.insert(buffer.end(), block.begin() + keep_from * c, block.begin() + n * c);
      read_pos += n;
    }
    std::fill(snippet.begin(), snippet.end(), 0.f);
    const int64_t lo = std::max<int64_t>(from, buffer_start), hi = std::min<int64_t>(to, read_pos);
    for (int64_t f = lo; f < hi; ++f) {
      std::copy_n(buffer.begin() + (f - buffer_start) * c, c, snippet.begin() + (f - from) * c);
    }
    fn(i, snippet);
  }
}

}  // namespace avdet
