#include "avdet/audio/srp_phat.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

#include "avdet/audio/gcc_phat.h"
#include "avdet/core/error.h"

namespace avdet {

bool SteeredPowerOptions::IsValid(std::string* error) const {
  if (fft_size < 16 || fft_size > 65536 || fft_size % 2) {
    return Invalid(error, "srp-phat fft: expected an even size in [16, 65536]");
  }
  if (!(min_hz >= 0 && max_hz > min_hz && std::isfinite(max_hz))) {
    return Invalid(error, "srp-phat band: expected 0 <= min_hz < max_hz");
  }
  if (interpolation < 1 || interpolation > 64) return Invalid(error, "srp-phat interpolation: expected 1 to 64");
  if (!(azimuth_step > 0 && azimuth_step <= 10)) return Invalid(error, "srp-phat azimuth_step: expected (0, 10] degrees");
  if (!(speed_of_sound > 0 && speed_of_sound <= 10000)) {
    return Invalid(error, "srp-phat speed_of_sound: expected (0, 10000] m/s");
  }
  return true;
}

double MaxPairDelay(const SteeredPowerOptions& options, int sample_rate) {
  return options.fft_size / 4.0 / sample_rate;
}

SteeredPower SrpPhat(const std::vector<float>& interleaved, int sample_rate, const std::vector<cv::Vec3d>& microphones,
                     const SteeredPowerOptions& options) {
  std::string problem;
  if (!options.IsValid(&problem)) throw std::invalid_argument(problem);
  const size_t c = microphones.size();
  if (c < 2) throw std::invalid_argument("srp-phat needs at least two microphones");
  if (sample_rate <= 0) throw std::invalid_argument("srp-phat: a sample rate must be positive");
  if (interleaved.size() % c != 0) {
    throw std::invalid_argument("srp-phat: " + std::to_string(interleaved.size()) + " samples are not whole frames of " +
                                std::to_string(c) + " microphones");
  }
  const int n = options.fft_size;
  const double c_sound = options.speed_of_sound;
  for (size_t i = 0; i < c; ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (cv::norm(microphones[i] - microphones[j]) / c_sound > MaxPairDelay(options, sample_rate)) {
        throw std::invalid_argument("srp-phat: microphones " + std::to_string(j) + " and " + std::to_string(i) +
                                    " are further apart than a frame of " + std::to_string(n) + " samples can delay");
      }
    }
  }
  const BandBins band = BandBinsOf(n, options.min_hz, options.max_hz, sample_rate);
  if (band.count() == 0) throw std::invalid_argument("srp-phat: no DFT bin lies in the band at this sample rate");
  const int k_lo = band.lo;
  const int bins = band.count();

  // Spectra of every frame of every channel, bins k_lo..k_hi.
  std::vector<size_t> all(c);
  for (size_t m = 0; m < c; ++m) all[m] = m;
  const BandSpectra spectra = FrameSpectra(interleaved, c, all, n, band);
  const int64_t frames = spectra.frames;

  // The phase-transformed correlation of every pair at lags of
  // 1 / (rate * interpolation) s, q = -reach..reach, as the inverse DFT of
  // length L = fft_size * interpolation would give it (bins k and -k
  // together: 2 Re), evaluated at the lags a pair of this array can have
  // only: w[q][k] = exp(2 pi i k q / L), by repeated rotation per bin.
  const int L = n * options.interpolation;
  double farthest = 0;
  for (size_t i = 0; i < c; ++i) {
    for (size_t j = 0; j < i; ++j) farthest = std::max(farthest, cv::norm(microphones[i] - microphones[j]));
  }
  const int reach = static_cast<int>(std::ceil(farthest / c_sound * sample_rate * options.interpolation)) + 2;
  const int lags = 2 * reach + 1;
  std::vector<std::complex<double>> twiddle(static_cast<size_t>(lags) * static_cast<size_t>(bins));
  for (int k = 0; k < bins; ++k) {
    const double step = 2 * std::numbers::pi * (k_lo + k) / L;
    const std::complex<double> rotate = std::polar(1.0, step);
    std::complex<double> w = std::polar(1.0, -step * reach);
    for (int q = 0; q < lags; ++q) {
      // Exact every 64 lags, so that rounding does not pile up.
      if (q % 64 == 0) w = std::polar(1.0, step * (q - reach));
      twiddle[static_cast<size_t>(q) * static_cast<size_t>(bins) + static_cast<size_t>(k)] = w;
      w *= rotate;
    }
  }
  struct PairCorrelation {
    size_t i, j;
    std::vector<double> r;  // lag q - reach at index q
  };
  std::vector<PairCorrelation> pairs;
  std::vector<std::complex<double>> weighted(static_cast<size_t>(bins));
  for (size_t i = 0; i < c; ++i) {
    for (size_t j = i + 1; j < c; ++j) {
      PhatCrossSpectrum(spectra, i, j, 0, frames, weighted.data());
      PairCorrelation p{i, j, std::vector<double>(static_cast<size_t>(lags))};
      for (int q = 0; q < lags; ++q) {
        const std::complex<double>* w = &twiddle[static_cast<size_t>(q) * static_cast<size_t>(bins)];
        double r = 0;
        for (int k = 0; k < bins; ++k) r += weighted[static_cast<size_t>(k)].real() * w[k].real() - weighted[static_cast<size_t>(k)].imag() * w[k].imag();
        p.r[static_cast<size_t>(q)] = r / bins;
      }
      pairs.push_back(std::move(p));
    }
  }

  SteeredPower out;
  const double lag_per_second = static_cast<double>(sample_rate) * options.interpolation;
  for (int a = 0;; ++a) {
    const double azimuth = -180 + a * options.azimuth_step;
    if (azimuth >= 180 - 1e-9) break;
    const double rad = azimuth * std::numbers::pi / 180;
    const cv::Vec3d d(std::sin(rad), 0, std::cos(rad));
    double sum = 0;
    for (const PairCorrelation& p : pairs) {
      const double tau = -(microphones[p.i] - microphones[p.j]).dot(d) / c_sound;
      const double q = std::clamp(tau * lag_per_second + reach, 0.0, lags - 1.0 - 1e-9);
      const double q0 = std::floor(q);
      const double w = q - q0;
      const size_t i0 = static_cast<size_t>(q0);
      sum += (1 - w) * p.r[i0] + w * p.r[i0 + 1];
    }
    out.azimuth.push_back(azimuth);
    out.power.push_back(sum / static_cast<double>(pairs.size()));
  }
  return out;
}

}  // namespace avdet
