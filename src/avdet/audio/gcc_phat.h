// Inter-channel time differences as images: the generalised cross-correlation
// with the phase transform (GCC-PHAT, Knapp and Carter 1976) of every pair of
// microphones over lag and time, the form sound-event localisation systems
// stack beside log spectrograms (Cao et al. 2019; the DCASE SELD baselines).
//
// Definition (one snippet of C recording channels, interleaved, and the
// chosen microphones m_0..m_{K-1}, indices into the C channels):
//   - each chosen channel is cut into frames of fft_size samples, a hop of
//     fft_size / 2, each under a Hann window (a snippet shorter than one
//     frame is one zero-padded frame), and transformed by a real DFT
//     (OpenCV's cv::dft), bins k_lo..k_hi: the bins whose frequencies
//     f_k = k * rate / fft_size lie in [min_hz, max_hz], never bin 0 or the
//     Nyquist bin (as audio/srp_phat.h, which shares this code);
//   - the snippet's L samples are cut into `frames` equal spans, span t
//     holding the samples [t L / frames, (t + 1) L / frames); a DFT frame
//     belongs to the span its first sample lies in;
//   - for every pair i < j of the chosen list (P = K (K - 1) / 2 pairs, in
//     the order (0,1), (0,2), ..., (0,K-1), (1,2), ...), column t of its
//     map is the phase-transformed cross-spectrum of span t's frames:
//     S(k) = sum over the frames of X_j(k) X_i(k)^*, C(k) = S(k) / |S(k)|
//     (0 where S(k) = 0), and row r its correlation at lag
//     tau_r = -max_delay + 2 max_delay r / (lags - 1) seconds:
//       R(tau) = (1 / K_bins) sum_k cos(arg C(k) + 2 pi f_k tau), in [-1, 1],
//     K_bins the number of bins in the band; R peaks at tau = +d where
//     microphone m_j hears the sound d seconds after microphone m_i (the
//     opposite sign to SRP-PHAT's R_ij, which correlates X_i X_j^*);
//   - stored as (R + 1) / 2 in [0, 1], beside spectrograms scaled to [0, 1].
// Edge cases: a span in which no frame starts, a channel of zeros, an empty
// snippet and a band that holds no DFT bin at this rate give R = 0 (0.5
// stored) there; K = 1 gives no map (an empty result).
//
// The lags are evaluated as one matrix product per snippet: the P x frames
// weighted cross-spectra (real and imaginary parts) against a table of
// cos and -sin of 2 pi f_k tau_r over (bin, lag).
#pragma once

#include <complex>
#include <cstdint>
#include <string>
#include <vector>

namespace avdet {

// The most lag rows or time columns of a map.
inline constexpr int kMaxGccSide = 2048;

struct GccPhatOptions {
  int fft_size = 1024;        // samples per frame, even, 16..65536
  double min_hz = 200;        // the band of the phase transform, 0 <= min_hz < max_hz
  double max_hz = 6000;
  double max_delay_s = 0.4e-3;  // the lags span [-max_delay_s, +max_delay_s], (0, 0.1] s
                                // (the synthetic array: a 4.5 cm circle, 0.26 ms across)
  int lags = 64;              // rows, 2..kMaxGccSide
  int frames = 32;            // columns, 1..kMaxGccSide

  bool IsValid(std::string* error) const;
};

// The maps of one snippet: `interleaved` holds L x `channels` samples,
// `chosen` the microphones (each 0..channels - 1, distinct). Returns
// P x lags x frames floats, planar (pair, row, column), in [0, 1]. Throws
// std::invalid_argument for invalid options, a sample rate <= 0, a channel
// count < 1, a snippet that is not whole frames of the channels, or a
// chosen microphone out of range or named twice.
std::vector<float> GccPhatMaps(const std::vector<float>& interleaved, int channels, const std::vector<int>& chosen,
                               int sample_rate, const GccPhatOptions& options);

// The pair index of chosen microphones a < b among k (the order above).
inline size_t GccPairIndex(size_t a, size_t b, size_t k) { return a * k - a * (a + 1) / 2 + (b - a - 1); }

// What SRP-PHAT (audio/srp_phat.cc) shares with the maps: the DFT bins of
// a band, the band's spectra of every frame, the phase-transformed
// cross-spectrum of two channels over a run of frames.
struct BandBins {
  int lo = 0, hi = -1;  // first and last bin; hi < lo: none
  int count() const { return hi >= lo ? hi - lo + 1 : 0; }
};
BandBins BandBinsOf(int fft_size, double min_hz, double max_hz, int sample_rate);

struct BandSpectra {
  int64_t frames = 0;  // per channel
  int bins = 0;
  std::vector<std::complex<double>> values;  // channel x frame x bin (the channels asked for, in order)
  const std::complex<double>* At(size_t channel, int64_t frame) const {
    return &values[(channel * static_cast<size_t>(frames) + static_cast<size_t>(frame)) * static_cast<size_t>(bins)];
  }
};
// The Hann-windowed frames (hop fft_size / 2) of `channels` of an
// interleaved snippet of `stride` channels (a snippet shorter than a frame
// is one zero-padded frame), transformed, bins `band`.
BandSpectra FrameSpectra(const std::vector<float>& interleaved, size_t stride, const std::vector<size_t>& channels,
                         int fft_size, BandBins band);
// C(k) = S(k) / |S(k)| (0 where S(k) = 0), S(k) = sum over frames
// [first, last) of X_a(k) X_b(k)^*, into out[0..bins).
void PhatCrossSpectrum(const BandSpectra& spectra, size_t a, size_t b, int64_t first, int64_t last,
                       std::complex<double>* out);

}  // namespace avdet
