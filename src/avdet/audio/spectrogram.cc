#include "avdet/audio/spectrogram.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include <numbers>
#include "avdet/core/error.h"
#include "avdet/core/output_error.h"

namespace avdet {

bool SpectrogramOptions::IsValid(std::string* error) const {
  if (!(window_s > 0 && window_s <= 60)) return Invalid(error, "spectrogram window: expected (0, 60] seconds");
  if (fft_size < 2 || fft_size > 2 * kMaxSpectrogramSide || fft_size % 2) {
    return Invalid(error, "spectrogram fft_size: expected an even size in [2, " +
                              std::to_string(2 * kMaxSpectrogramSide) + "]");
  }
  if (frequency_bins < 1 || frequency_bins > fft_size / 2) {
    return Invalid(error, "spectrogram frequency bins: expected 1 to fft_size / 2 = " + std::to_string(fft_size / 2));
  }
  if (time_frames < 1 || time_frames > kMaxSpectrogramSide) {
    return Invalid(error, "spectrogram time frames: expected 1 to " + std::to_string(kMaxSpectrogramSide));
  }
  if (!(floor_db < 0 && floor_db >= -400)) return Invalid(error, "spectrogram floor: expected [-400, 0) dB");
  return true;
}

int64_t SnippetFrames(const SpectrogramOptions& options, int sample_rate) {
  return std::max<int64_t>(1, std::llround(options.window_s * sample_rate));
}

cv::Mat SpectrogramImage(const std::vector<float>& snippet, const SpectrogramOptions& options) {
  const int n = options.fft_size;
  std::vector<float> window(n);
  double window_sum = 0;
  for (int i = 0; i < n; ++i) {
    window[i] = static_cast<float>(0.5 - 0.5 * std::cos(2 * std::numbers::pi * i / n));
    window_sum += window[i];
  }
  const double norm = window_sum * window_sum;
  const double total = static_cast<double>(snippet.size());
  cv::Mat image(options.frequency_bins, options.time_frames, CV_16U);
  cv::Mat frame(1, n, CV_32F), spectrum;
  for (int j = 0; j < options.time_frames; ++j) {
    const int64_t centre = static_cast<int64_t>(std::floor((j + 0.5) * total / options.time_frames));
    const int64_t start = centre - n / 2;
    float* f = frame.ptr<float>(0);
    for (int i = 0; i < n; ++i) {
      const int64_t s = start + i;
      f[i] = s >= 0 && s < static_cast<int64_t>(snippet.size()) ? snippet[static_cast<size_t>(s)] * window[i] : 0.f;
    }
    cv::dft(frame, spectrum, cv::DFT_COMPLEX_OUTPUT);
    const cv::Vec2f* x = spectrum.ptr<cv::Vec2f>(0);
    for (int b = 0; b < options.frequency_bins; ++b) {
      const double power = (static_cast<double>(x[b][0]) * x[b][0] + static_cast<double>(x[b][1]) * x[b][1]) / norm;
      const double db = power > 0 ? 10 * std::log10(power) : options.floor_db;
      const double unit = (std::clamp(db, options.floor_db, 0.0) - options.floor_db) / -options.floor_db;
      image.at<uint16_t>(options.frequency_bins - 1 - b, j) = static_cast<uint16_t>(std::lround(unit * 65535));
    }
  }
  return image;
}

void WriteSpectrogramPng(const std::string& path, const cv::Mat& image) {
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written) throw OutputError(path, "cannot write the spectrogram");
}

double SpectrogramLevelDb(uint16_t value, const SpectrogramOptions& options) {
  return options.floor_db + value / 65535.0 * -options.floor_db;
}

std::optional<std::string> SnippetWindowName(double window_s) {
  if (!std::isfinite(window_s)) return std::nullopt;
  for (int places = 1; places <= kSnippetWindowPlaces; ++places) {
    char window[64];
    std::snprintf(window, sizeof window, "%.*f", places, window_s);
    if (std::strtod(window, nullptr) == window_s) return std::string(window);
  }
  return std::nullopt;
}

std::string SnippetFolderName(const std::string& kind, int channel, double window_s) {
  const std::optional<std::string> window = SnippetWindowName(window_s);
  if (!window) {
    throw std::invalid_argument("a snippet window of " + std::to_string(window_s) +
                                " s has no exact folder name (at most " + std::to_string(kSnippetWindowPlaces) +
                                " decimal places)");
  }
  return kind + std::to_string(channel) + "-" + *window;
}

}  // namespace avdet
