#include "avdet/audio/gcc_phat.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "avdet/core/error.h"

namespace avdet {

bool GccPhatOptions::IsValid(std::string* error) const {
  if (fft_size < 16 || fft_size > 65536 || fft_size % 2) {
    return Invalid(error, "gcc-phat fft: expected an even size in [16, 65536]");
  }
  if (!(min_hz >= 0 && max_hz > min_hz && std::isfinite(max_hz))) {
    return Invalid(error, "gcc-phat band: expected 0 <= min_hz < max_hz");
  }
  if (!(max_delay_s > 0 && max_delay_s <= 0.1)) return Invalid(error, "gcc-phat max delay: expected (0, 100] ms");
  if (lags < 2 || lags > kMaxGccSide) {
    return Invalid(error, "gcc-phat lags: expected 2 to " + std::to_string(kMaxGccSide) + " rows");
  }
  if (frames < 1 || frames > kMaxGccSide) {
    return Invalid(error, "gcc-phat frames: expected 1 to " + std::to_string(kMaxGccSide) + " columns");
  }
  return true;
}

BandBins BandBinsOf(int fft_size, double min_hz, double max_hz, int sample_rate) {
  BandBins b;
  b.lo = std::max(1, static_cast<int>(std::ceil(min_hz * fft_size / sample_rate)));
  b.hi = std::min(fft_size / 2 - 1, static_cast<int>(std::floor(max_hz * fft_size / sample_rate)));
  return b;
}

BandSpectra FrameSpectra(const std::vector<float>& interleaved, size_t stride, const std::vector<size_t>& channels,
                         int fft_size, BandBins band) {
  const int n = fft_size;
  const int64_t length = static_cast<int64_t>(interleaved.size() / stride);
  const int hop = n / 2;
  BandSpectra out;
  out.frames = length <= n ? 1 : 1 + (length - n) / hop;
  out.bins = band.count();
  std::vector<float> window(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) window[static_cast<size_t>(i)] = static_cast<float>(0.5 - 0.5 * std::cos(2 * std::numbers::pi * i / n));
  out.values.resize(channels.size() * static_cast<size_t>(out.frames) * static_cast<size_t>(out.bins));
  if (out.bins == 0) return out;
  cv::Mat frame(1, n, CV_32F), spectrum;
  for (size_t c = 0; c < channels.size(); ++c) {
    const size_t m = channels[c];
    for (int64_t f = 0; f < out.frames; ++f) {
      float* x = frame.ptr<float>(0);
      for (int i = 0; i < n; ++i) {
        const int64_t s = f * hop + i;
        x[i] = s < length ? interleaved[static_cast<size_t>(s) * stride + m] * window[static_cast<size_t>(i)] : 0.f;
      }
      cv::dft(frame, spectrum, cv::DFT_COMPLEX_OUTPUT);
      const cv::Vec2f* X = spectrum.ptr<cv::Vec2f>(0);
      std::complex<double>* to = &out.values[(c * static_cast<size_t>(out.frames) + static_cast<size_t>(f)) * static_cast<size_t>(out.bins)];
      for (int k = 0; k < out.bins; ++k) to[k] = {X[band.lo + k][0], X[band.lo + k][1]};
    }
  }
  return out;
}

void PhatCrossSpectrum(const BandSpectra& spectra, size_t a, size_t b, int64_t first, int64_t last,
                       std::complex<double>* out) {
  const size_t per_channel = static_cast<size_t>(spectra.frames) * static_cast<size_t>(spectra.bins);
  const std::complex<double>* xa = spectra.values.data() + a * per_channel;
  const std::complex<double>* xb = spectra.values.data() + b * per_channel;
  for (int k = 0; k < spectra.bins; ++k) {
    std::complex<double> sum = 0;
    for (int64_t f = first; f < last; ++f) {
      const size_t at = static_cast<size_t>(f) * static_cast<size_t>(spectra.bins) + static_cast<size_t>(k);
      sum += xa[at] * std::conj(xb[at]);
    }
    const double magnitude = std::abs(sum);
    out[k] = magnitude > 0 ? sum / magnitude : std::complex<double>(0);
  }
}

std::vector<float> GccPhatMaps(const std::vector<float>& interleaved, int channels, const std::vector<int>& chosen,
                               int sample_rate, const GccPhatOptions& options) {
  std::string problem;
  if (!options.IsValid(&problem)) throw std::invalid_argument(problem);
  if (sample_rate <= 0) throw std::invalid_argument("gcc-phat: a sample rate must be positive");
  if (channels < 1) throw std::invalid_argument("gcc-phat: expected at least one channel");
  const size_t stride = static_cast<size_t>(channels);
  if (interleaved.size() % stride != 0) {
    throw std::invalid_argument("gcc-phat: " + std::to_string(interleaved.size()) + " samples are not whole frames of " +
                                std::to_string(channels) + " channels");
  }
  std::vector<size_t> picked;
  for (size_t i = 0; i < chosen.size(); ++i) {
    if (chosen[i] < 0 || chosen[i] >= channels) {
      throw std::invalid_argument("gcc-phat: channel " + std::to_string(chosen[i]) + " of " + std::to_string(channels));
    }
    for (size_t j = 0; j < i; ++j) {
      if (chosen[j] == chosen[i]) throw std::invalid_argument("gcc-phat: channel " + std::to_string(chosen[i]) + " is named twice");
    }
    picked.push_back(static_cast<size_t>(chosen[i]));
  }
  const size_t k = picked.size();
  const size_t pairs = k * (k - (k > 0 ? 1 : 0)) / 2;
  const int lags = options.lags, columns = options.frames;
  const size_t plane = static_cast<size_t>(lags) * static_cast<size_t>(columns);
  std::vector<float> out(pairs * plane, 0.5f);
  const int64_t length = static_cast<int64_t>(interleaved.size() / stride);
  const BandBins band = BandBinsOf(options.fft_size, options.min_hz, options.max_hz, sample_rate);
  if (pairs == 0 || length == 0 || band.count() == 0) return out;
  const BandSpectra spectra = FrameSpectra(interleaved, stride, picked, options.fft_size, band);
  const int bins = spectra.bins;

  // Each column's run of frames: frame f starts at sample f * hop, in span
  // floor(f * hop * columns / length).
  const int64_t hop = options.fft_size / 2;
  std::vector<int64_t> first(static_cast<size_t>(columns) + 1, spectra.frames);
  for (int64_t f = spectra.frames - 1; f >= 0; --f) {
    const int64_t t = std::min<int64_t>(columns - 1, f * hop * columns / length);
    for (int64_t u = 0; u <= t; ++u) first[static_cast<size_t>(u)] = std::min(first[static_cast<size_t>(u)], f);
  }
  // first[t] is now the first frame of span t or later; span t holds
  // frames [first[t], first[t + 1]).

  // A: (pairs x columns) x (2 bins): Re C, Im C of each column.
  cv::Mat a(static_cast<int>(pairs) * columns, 2 * bins, CV_64F);
  std::vector<std::complex<double>> weighted(static_cast<size_t>(bins));
  size_t p = 0;
  for (size_t i = 0; i < k; ++i) {
    for (size_t j = i + 1; j < k; ++j, ++p) {
      for (int t = 0; t < columns; ++t) {
        // X_j X_i^*: the delay of j behind i is positive.
        PhatCrossSpectrum(spectra, j, i, first[static_cast<size_t>(t)], first[static_cast<size_t>(t) + 1], weighted.data());
        double* row = a.ptr<double>(static_cast<int>(p) * columns + t);
        for (int b = 0; b < bins; ++b) {
          row[b] = weighted[static_cast<size_t>(b)].real();
          row[bins + b] = weighted[static_cast<size_t>(b)].imag();
        }
      }
    }
  }
  // B: (2 bins) x lags: cos and -sin of 2 pi f_k tau_r, so that
  // (A B)[.][r] = sum_k Re(C(k) exp(2 pi i f_k tau_r)).
  cv::Mat table(2 * bins, lags, CV_64F);
  for (int b = 0; b < bins; ++b) {
    const double f_hz = static_cast<double>(band.lo + b) * sample_rate / options.fft_size;
    for (int r = 0; r < lags; ++r) {
      const double tau = -options.max_delay_s + 2 * options.max_delay_s * r / (lags - 1);
      const double phase = 2 * std::numbers::pi * f_hz * tau;
      table.at<double>(b, r) = std::cos(phase);
      table.at<double>(bins + b, r) = -std::sin(phase);
    }
  }
  cv::Mat r;
  cv::gemm(a, table, 1.0 / bins, cv::noArray(), 0, r);
  for (size_t q = 0; q < pairs; ++q) {
    float* map = &out[q * plane];
    for (int t = 0; t < columns; ++t) {
      const double* row = r.ptr<double>(static_cast<int>(q) * columns + t);
      for (int l = 0; l < lags; ++l) {
        map[static_cast<size_t>(l) * static_cast<size_t>(columns) + static_cast<size_t>(t)] =
            static_cast<float>(std::clamp((row[l] + 1) / 2, 0.0, 1.0));
      }
    }
  }
  return out;
}

}  // namespace avdet
