// Deterministic random numbers: the same seed gives the same stream on every platform.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

namespace mechsearch {

// splitmix64 step; also used to derive independent child seeds.
constexpr uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// a child seed for stream `stream` of `seed`: heaps, objects and trials each get their own.
constexpr uint64_t DeriveSeed(uint64_t seed, uint64_t stream) {
  return SplitMix64(SplitMix64(seed) ^ SplitMix64(stream + 0x632be59bd9b4e019ull));
}

// xoshiro256** generator with platform-independent distributions (std:: distributions
// differ between standard libraries). Value type: copyable, movable.
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    uint64_t x = seed;
    for (uint64_t& s : s_) s = x = SplitMix64(x);
  }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // uniform in [0, 1)
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  // uniform in [lo, hi)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // uniform integer in [0, n)
  uint64_t Index(uint64_t n) { return n == 0 ? 0 : Next() % n; }
  // standard normal (Box-Muller, one value per call)
  double Normal() {
    double u1 = Uniform();
    double u2 = Uniform();
    return std::sqrt(-2.0 * std::log1p(-u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace mechsearch
