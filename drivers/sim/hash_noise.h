#pragma once

#include <cmath>
#include <cstdint>

namespace pickplace::drivers::sim {

/// Counter-based random numbers: the stream for (seed, key) is fixed, so a sensor's noise at a
/// pixel or beam does not depend on the order the pixels are computed in (threads can share
/// the work and the output stays deterministic). SplitMix64 mixing (Steele et al. 2014).
class HashNoise {
 public:
  HashNoise(std::uint64_t seed, std::uint64_t key)
      : state_(Mix(seed ^ Mix(key + 0x9e3779b97f4a7c15ULL))) {}

  std::uint64_t NextU64() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return Mix(state_);
  }
  /// Uniform in [0, 1).
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  /// Standard normal (Box-Muller).
  double Gaussian() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  static std::uint64_t Mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
};

}  // namespace pickplace::drivers::sim
