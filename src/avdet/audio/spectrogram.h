// Per-image spectrograms as the paper's student reads them (Sec. III-C):
// for each image, `window_s` seconds of audio centred on its timestamp,
// per microphone, a log-power short-time Fourier transform of
// `frequency_bins` x `time_frames`.
//
// Definition (SpectrogramOptions defaults: 1 s, 512 x 128, 1024-sample Hann):
//   - the snippet is the window_s * rate samples centred on t (samples
//     before the recording's start or after its end are zero);
//   - time frame j (0..time_frames-1) is a Hann window of fft_size samples
//     centred on sample (j + 0.5) * N / time_frames of the N-sample snippet
//     (zero outside it), transformed by a real DFT (OpenCV's cv::dft);
//   - bins 0..frequency_bins-1 are the DFT's first bins (with fft_size 1024
//     at 44.1 kHz: 0 to 22.0 kHz in steps of 43.07 Hz; the Nyquist bin is
//     left out), power |X|^2 / (sum of the window)^2, so that a full-scale
//     sine at a bin's centre reads about -6 dB;
//   - in decibels (10 log10), clipped to [floor_db, 0] and mapped linearly
//     onto 0..65535 for a 16-bit PNG: 0 is floor_db, 65535 is 0 dB.
// The image has frequency_bins rows (row 0: the highest frequency, so that
// low frequencies are at the bottom as spectrograms are drawn) and
// time_frames columns.
#pragma once

#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace avdet {

// The largest spectrogram a user may ask for, per side.
inline constexpr int kMaxSpectrogramSide = 8192;

struct SpectrogramOptions {
  double window_s = 1.0;     // seconds of audio per image, (0, 60]
  int frequency_bins = 512;  // rows, 1..fft_size / 2
  int time_frames = 128;     // columns, 1..kMaxSpectrogramSide
  int fft_size = 1024;       // samples per frame (a Hann window), 2..2 * kMaxSpectrogramSide, even
  double floor_db = -100;    // the quietest level kept, < 0

  bool IsValid(std::string* error) const;
};

// The snippet's length in samples at `sample_rate`.
int64_t SnippetFrames(const SpectrogramOptions& options, int sample_rate);

// The spectrogram of one channel's snippet (mono samples), as CV_16U.
cv::Mat SpectrogramImage(const std::vector<float>& snippet, const SpectrogramOptions& options);

// Writes a spectrogram as a 16-bit grey PNG; throws OutputError naming
// `path` when it cannot.
void WriteSpectrogramPng(const std::string& path, const cv::Mat& image);

// The most decimal places a snippet window's folder name may have.
inline constexpr int kSnippetWindowPlaces = 6;

// The window as its folder names write it: the fewest decimal places (at
// least one, at most kSnippetWindowPlaces) that read back as exactly
// `window_s` ("1.0", "0.5", "1.04", "0.001"); nullopt when none does.
std::optional<std::string> SnippetWindowName(double window_s);

// The folder name of channel k's spectrograms ("spec") or snippets ("wav")
// in the published layout: <kind><k>-<SnippetWindowName>, "spec0-1.0", so
// that two windows never share a folder. Throws std::invalid_argument for
// a window with no exact name.
std::string SnippetFolderName(const std::string& kind, int channel, double window_s);

// The level in dB that a pixel value stands for (the inverse of the map).
double SpectrogramLevelDb(uint16_t value, const SpectrogramOptions& options);

}  // namespace avdet
