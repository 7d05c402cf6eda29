#pragma once
// A small, fully specified random source for the delay line. The standard <random> engines are
// specified, but the distributions (std::normal_distribution, even std::uniform_real_distribution)
// are not: the same seed gives different numbers on libstdc++ and libc++. A latency experiment
// must replay bit for bit from its seed on any machine, so the delay line draws from
// xoshiro256** (Blackman & Vigna 2018), seeded through splitmix64 as its authors recommend, and
// builds its distributions here from the raw 64-bit output.
//
// A plain value type: no global state, no allocation, noexcept.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace hvss::netsim {

class Random {
 public:
  // `stream` separates independent sequences drawn from one seed (jitter and loss get their own,
  // so switching jitter on does not change which messages are lost).
  explicit Random(std::uint64_t seed, std::uint64_t stream = 0) noexcept {
    std::uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ull);
    for (auto& s : s_) s = splitmix64(x);
  }

  std::uint64_t next() noexcept {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform on [0, 1): the top 53 bits as a double's mantissa.
  double uniform() noexcept { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // True with probability p (p <= 0: never, p >= 1: always).
  bool bernoulli(double p) noexcept { return uniform() < p; }
  // Standard normal, Box–Muller; both values of a pair are used. 1 - uniform() is in (0, 1], so
  // the logarithm is finite.
  double normal() noexcept {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double r = std::sqrt(-2.0 * std::log(1.0 - uniform()));
    const double phi = 2.0 * std::numbers::pi * uniform();
    spare_ = r * std::sin(phi);
    has_spare_ = true;
    return r * std::cos(phi);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) noexcept { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) noexcept {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  std::uint64_t s_[4]{};
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace hvss::netsim
