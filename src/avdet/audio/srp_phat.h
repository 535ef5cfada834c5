// Sound direction from a microphone array: SRP-PHAT, the steered response
// power with the phase transform (DiBiase, Silverman and Brandstein 2001),
// over azimuths in the array's horizontal plane.
//
// Definition (one snippet of C channels, microphone m at p_m in camera
// coordinates, metres: X right, Y down, Z forward):
//   - each channel is cut into frames of fft_size samples, a hop of
//     fft_size / 2, each under a Hann window (a snippet shorter than one
//     frame is one zero-padded frame), and transformed by a real DFT
//     (OpenCV's cv::dft);
//   - for each pair i < j the cross-spectrum X_i X_j^* is summed over the
//     frames and weighted by the phase transform: C_ij(k) = S(k) / |S(k)|
//     (0 where S(k) = 0), for the bins k whose frequencies lie in
//     [min_hz, max_hz] (never bin 0 or the Nyquist bin);
//   - its generalised cross-correlation is
//     R_ij(tau) = (1 / K) sum_k cos(arg C_ij(k) + 2 pi f_k tau), K bins, in
//     [-1, 1], at lags in steps of 1 / (rate * interpolation) s (the values
//     an inverse DFT zero-padded `interpolation` times gives; only the lags
//     the array's pairs can have are evaluated) and linearly interpolated
//     between those lags;
//   - azimuth a (degrees; 0 along +Z, positive towards +X) is the
//     horizontal direction d = (sin a, 0, cos a) of a far source; a plane
//     wave from it reaches microphone m at -(p_m . d) / c, so pair i, j
//     lags by tau_ij(a) = -((p_i - p_j) . d) / c;
//   - the steered power P(a) is the mean of R_ij(tau_ij(a)) over the
//     pairs, in [-1, 1]: 1 for one source of broadband sound alone in a free
//     field, near 0 for sound incoherent between the microphones.
// Elevation is not steered: a source off the horizontal plane shortens
// every delay by the cosine of its elevation (a vehicle 0.5 m below an
// array 20 m away: 0.03%).
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace avdet {

struct SteeredPowerOptions {
  int fft_size = 1024;          // samples per frame, even, 16..65536
  double min_hz = 200;          // the band of the phase transform, 0 <= min_hz < max_hz
  double max_hz = 6000;
  int interpolation = 16;       // zero-padding factor of the correlation, 1..64
  double azimuth_step = 0.25;   // degrees between candidate azimuths, (0, 10]
  double speed_of_sound = 343;  // m/s, (0, 10000]

  bool IsValid(std::string* error) const;
};

struct SteeredPower {
  // Candidate azimuths in degrees, -180 + k * step for k = 0.. while < 180
  // (the full circle, so that a source behind the array peaks behind it).
  std::vector<double> azimuth;
  std::vector<double> power;  // P at each azimuth, [-1, 1]
};

// The largest delay between two microphones (their distance over c), in
// seconds, that the correlation of `options` can represent at
// `sample_rate`: a quarter of a frame.
double MaxPairDelay(const SteeredPowerOptions& options, int sample_rate);

// The steered power of one snippet: `interleaved` holds frames x
// microphones.size() samples. Throws std::invalid_argument for invalid
// options, fewer than two microphones, a snippet whose length is not a
// whole number of frames of the microphones, no DFT bin in the band, or two
// microphones further apart than MaxPairDelay allows.
SteeredPower SrpPhat(const std::vector<float>& interleaved, int sample_rate, const std::vector<cv::Vec3d>& microphones,
                     const SteeredPowerOptions& options);

}  // namespace avdet
