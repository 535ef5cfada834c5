// Multichannel audio of the synthetic scene: every moving vehicle a point
// source (engine harmonics and broadband tyre noise), every off-screen
// source a point source (noise and a tone), propagating in free field to
// each microphone with 1/r attenuation (relative to 1 m) and the delay
// r / c, c = 343 m/s, so Doppler shifts and time differences of arrival
// follow from the geometry. Ambient noise is added per microphone.
//
// Each source's signal is generated at the sample rate in emission time and
// read at t - r(t)/c by 4-point Lagrange interpolation; the emission time
// is solved per microphone every kGeometryStep samples (two fixed-point
// iterations) and interpolated linearly in between.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "avdet/synth/scene.h"

namespace avdet::synth {

struct AudioOptions {
  bool vehicles = true;
  bool offscreen = true;
  bool ambient = true;
  bool tyre_noise = true;  // off: vehicles sound by their engines alone
  double output_gain = 2.5;  // overall scale of the mixed signal, (0, 100]

  bool IsValid(std::string* error) const;
};

inline constexpr double kSpeedOfSound = 343.0;

class AudioSynthesizer {
 public:
  AudioSynthesizer(const Scene& scene, const AudioOptions& options = {});
  ~AudioSynthesizer();

  // Renders samples [first, first + count) of all 7 channels, interleaved,
  // into out[count * 7]. Successive calls must move forward in time.
  void Render(int64_t first, int64_t count, float* out);

 private:
  struct Source;
  const Scene& scene_;
  AudioOptions options_;
  std::vector<std::unique_ptr<Source>> sources_;
  struct Ambient;
  std::unique_ptr<Ambient> ambient_;
};

}  // namespace avdet::synth
