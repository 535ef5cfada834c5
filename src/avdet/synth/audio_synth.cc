#include "avdet/synth/audio_synth.h"

#include "avdet/core/error.h"
#include "avdet/core/random.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>

namespace avdet::synth {
namespace {

constexpr int kGeometryStep = 32;
constexpr size_t kRing = 1 << 17;  // 2.97 s of source signal at 44.1 kHz

using Noise = avdet::Gaussian;

// A one-pole low-pass filter.
struct OnePole {
  double a = 0, y = 0;
  OnePole(double cutoff_hz, double rate) : a(std::exp(-2 * std::numbers::pi * cutoff_hz / rate)) {}
  double operator()(double x) { return y = (1 - a) * x + a * y; }
};

}  // namespace

// One point source: its signal generated in emission time into a ring
// buffer, and its position as a function of time.
struct AudioSynthesizer::Source {
  std::function<cv::Vec3d(double)> position;
  double start = 0, end = 0;  // active interval (emission time)
  std::function<double(int64_t)> generate;  // sample j of the signal, in order
  std::vector<float> ring = std::vector<float>(kRing, 0.0f);
  int64_t next = INT64_MIN;  // next sample index to generate

  // The signal at emission sample position `s` (fractional).
  double At(double s) {
    const int64_t i = static_cast<int64_t>(std::floor(s));
    const double f = s - static_cast<double>(i);
    if (next == INT64_MIN) next = i - 1;
    while (next <= i + 2) {
      const double tj = static_cast<double>(next) / rate;
      ring[static_cast<size_t>(next) & (kRing - 1)] =
          (tj >= start && tj <= end) ? static_cast<float>(generate(next)) : 0.0f;
      ++next;
    }
    auto y = [&](int64_t k) { return static_cast<double>(ring[static_cast<size_t>(k) & (kRing - 1)]); };
    const double ym1 = y(i - 1), y0 = y(i), y1 = y(i + 1), y2 = y(i + 2);
    // 4-point, 3rd-order Lagrange interpolation.
    return y0 + f * (-ym1 / 3 - y0 / 2 + y1 - y2 / 6 +
                     f * ((ym1 + y1) / 2 - y0 + f * ((y2 - ym1) / 6 + (y0 - y1) / 2)));
  }
  double rate = 44100;
};

struct AudioSynthesizer::Ambient {
  std::vector<Noise> noise;
  std::vector<OnePole> hiss;
  Noise common{0};
  OnePole rumble{60, 44100};
  OnePole rumble2{60, 44100};
};

bool AudioOptions::IsValid(std::string* error) const {
  if (!(output_gain > 0 && output_gain <= 100)) return Invalid(error, "the output gain must lie in (0, 100]");
  return true;
}

AudioSynthesizer::AudioSynthesizer(const Scene& scene, const AudioOptions& options)
    : scene_(scene), options_(options) {
  if (std::string error; !options.IsValid(&error)) throw std::invalid_argument(error);
  const double rate = scene.options.sample_rate;
  if (options.vehicles) {
    for (const Vehicle& v : scene.vehicles) {
      auto src = std::make_unique<Source>();
      src->rate = rate;
      const Scene* s = &scene_;
      src->position = [s, v](double t) {
        cv::Vec3d c = v.Center(t, s->camera_height);
        c[1] = s->camera_height - 0.5;  // engine and tyres near the ground
        return c;
      };
      src->start = v.start_time;
      src->end = v.EndTime(scene.x_limit);
      // Engine: 8 harmonics of the fundamental, by rotating phasors; tyres:
      // band-limited noise growing with speed.
      struct State {
        std::complex<double> phasor[8], step[8];
        double amplitude[8];
        Noise noise;
        OnePole low, high;
        int64_t count = 0;
        bool started = false;
        explicit State(uint64_t seed, double rate) : noise(seed), low(2500, rate), high(150, rate) {}
      };
      auto state = std::make_shared<State>(v.noise_seed, rate);
      for (int k = 0; k < 8; ++k) state->amplitude[k] = 0.5 / (1 + 0.6 * k);
      const double loud = v.loudness;
      const double tyre = options.tyre_noise ? 0.35 * std::min(2.0, v.speed / 4.0) : 0.0;
      const double f0 = v.engine_hz;
      // Fade in and out over the first and last 10 s of the track, so the
      // sound neither starts nor stops abruptly at the track's ends.
      const double t_in = v.start_time, t_out = v.EndTime(scene.x_limit);
      src->generate = [state, loud, tyre, f0, rate, t_in, t_out](int64_t j) {
        const double t = static_cast<double>(j) / rate;
        const double fade = std::clamp(std::min(t - t_in, t_out - t) / 10.0, 0.0, 1.0);
        State& st = *state;
        if (!st.started || (++st.count & 1023) == 0) {  // exact phases now and then
          for (int k = 0; k < 8; ++k) {
            const double w = 2 * std::numbers::pi * (k + 1) * f0 / rate;
            st.phasor[k] = std::polar(1.0, w * static_cast<double>(j) + 0.7 * k);
            st.step[k] = std::polar(1.0, w);
          }
          st.started = true;
        }
        double engine = 0;
        for (int k = 0; k < 8; ++k) {
          engine += st.amplitude[k] * st.phasor[k].imag();
          st.phasor[k] *= st.step[k];
        }
        const double n = st.noise.Next();
        const double band = st.low(n) - st.high(n);
        return fade * loud * (0.6 * engine + tyre * band);
      };
      sources_.push_back(std::move(src));
    }
  }
  if (options.offscreen) {
    for (const OffscreenSource& o : scene.offscreen) {
      auto src = std::make_unique<Source>();
      src->rate = rate;
      const cv::Vec3d p = o.position;
      src->position = [p](double) { return p; };
      src->start = o.start_time;
      src->end = o.start_time + o.duration;
      struct State {
        Noise noise;
        OnePole low;
        explicit State(uint64_t seed, double rate) : noise(seed), low(4000, rate) {}
      };
      auto state = std::make_shared<State>(o.noise_seed, rate);
      const double loud = o.loudness, tone = o.tone_hz, t0 = o.start_time, t1 = o.start_time + o.duration;
      src->generate = [state, loud, tone, t0, t1, rate](int64_t j) {
        const double t = static_cast<double>(j) / rate;
        const double envelope = std::clamp(std::min(t - t0, t1 - t) / 0.3, 0.0, 1.0);
        const double buzz = std::sin(2 * std::numbers::pi * tone * t) + 0.5 * std::sin(4 * std::numbers::pi * tone * t);
        return loud * envelope * (0.5 * buzz + 0.8 * state->low(state->noise.Next()));
      };
      sources_.push_back(std::move(src));
    }
  }
  if (options.ambient) {
    ambient_ = std::make_unique<Ambient>();
    for (int m = 0; m < Scene::kMicrophones; ++m) {
      ambient_->noise.emplace_back(scene.render_seed + 1000 + static_cast<uint64_t>(m));
      ambient_->hiss.emplace_back(1500, rate);
    }
    ambient_->common = Noise(scene.render_seed + 999);
    ambient_->rumble = OnePole(60, rate);
    ambient_->rumble2 = OnePole(60, rate);
  }
}

AudioSynthesizer::~AudioSynthesizer() = default;

void AudioSynthesizer::Render(int64_t first, int64_t count, float* out) {
  constexpr int M = Scene::kMicrophones;
  const double rate = scene_.options.sample_rate;
  std::vector<double> mix(static_cast<size_t>(count) * M, 0.0);
  for (auto& src : sources_) {
    const double t_first = static_cast<double>(first) / rate;
    const double t_last = static_cast<double>(first + count) / rate;
    // Skip sources that cannot be heard in this block (delays stay < 1 s).
    if (t_last < src->start || t_first - 1.0 > src->end) continue;
    for (int m = 0; m < M; ++m) {
      // Emission time and gain at the step points, linear in between.
      auto solve = [&](int64_t i, double* emission, double* gain) {
        const double t = static_cast<double>(i) / rate;
        const cv::Vec3d mic = scene_.MicrophoneAt(m, t);
        double te = t;
        double r = 1;
        for (int it = 0; it < 3; ++it) {
          r = cv::norm(src->position(te) - mic);
          te = t - r / kSpeedOfSound;
        }
        *emission = te;
        *gain = 1.0 / std::max(r, 1.0);
      };
      double e0, g0;
      solve(first, &e0, &g0);
      for (int64_t i = 0; i < count; i += kGeometryStep) {
        const int64_t n = std::min<int64_t>(kGeometryStep, count - i);
        double e1, g1;
        solve(first + i + n, &e1, &g1);
        for (int64_t k = 0; k < n; ++k) {
          const double a = static_cast<double>(k) / static_cast<double>(n);
          const double te = e0 + (e1 - e0) * a;
          mix[static_cast<size_t>((i + k) * M + m)] += (g0 + (g1 - g0) * a) * src->At(te * rate);
        }
        e0 = e1;
        g0 = g1;
      }
    }
  }
  if (ambient_) {
    for (int64_t i = 0; i < count; ++i) {
      const double common = ambient_->rumble2(ambient_->rumble(ambient_->common.Next()));
      for (int m = 0; m < M; ++m) {
        const double own = ambient_->hiss[static_cast<size_t>(m)](ambient_->noise[static_cast<size_t>(m)].Next());
        mix[static_cast<size_t>(i * M + m)] += 0.0012 * own + 0.02 * common;
      }
    }
  }
  for (size_t k = 0; k < mix.size(); ++k) out[k] = static_cast<float>(options_.output_gain * mix[k]);
}

}  // namespace avdet::synth
