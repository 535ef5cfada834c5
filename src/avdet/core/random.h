// Seeded random numbers, the same on every platform and standard library:
// std::mt19937_64 is specified bit for bit, its distributions are not, so
// the conversions to doubles are written here.
//   Gaussian       standard normal numbers (Marsaglia's polar method);
//   UniformRandom  uniform doubles, integers, coin flips, exponentials;
//   DeriveSeed     the seed of a numbered stream of a run (a split, a
//                  scene, a noise seed) from the run's seed.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace avdet {

class Gaussian {
 public:
  explicit Gaussian(uint64_t seed) : engine_(seed) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * Unit() - 1.0;
      v = 2.0 * Unit() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }

 private:
  double Unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

class UniformRandom {
 public:
  explicit UniformRandom(uint64_t seed) : engine_(seed) {}
  // In [lo, hi), from the top 53 bits of one draw.
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  // In [lo, hi], by the remainder of one draw (a bias below 2^-40 for the
  // ranges used here).
  int Int(int lo, int hi) { return lo + static_cast<int>(engine_() % static_cast<uint64_t>(hi - lo + 1)); }
  bool Chance(double p) { return Uniform(0, 1) < p; }
  double Exponential(double rate) { return -std::log(1.0 - Uniform(0, 1)) / rate; }
  uint64_t Next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
};

// seed * 1000003 + stream (mod 2^64): distinct streams of one run get
// distinct seeds, and runs with nearby seeds do not share streams for
// streams below 1000003.
constexpr uint64_t DeriveSeed(uint64_t seed, uint64_t stream) { return seed * 1000003ULL + stream; }

}  // namespace avdet
