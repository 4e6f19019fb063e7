// Deterministic noise for the plant: splitmix64-seeded xoshiro256** and a ziggurat normal.
// Same seed, same sequence, on every run (the bit-identical log depends on it).
#pragma once
#include <array>
#include <cmath>
#include <cstdint>

namespace exo::sim {

// The ziggurat (Marsaglia and Tsang, 2000) for the standard normal, on f(x) = exp(-x^2 / 2) for
// x >= 0, cut into kLayers strips of one area v. Strip 0 is the rectangle [0, r] x [0, f(r)] with
// the tail x > r above it (taken as a rectangle of width v / f(r)); strip i >= 1 is
// [0, x_i] x [f(x_i), f(x_(i+1))] with x_1 = r and x_(i+1) = f^-1(f(x_i) + v / x_i), and r is the
// value for which the last strip closes at f(0) = 1 (x_kLayers = 0). A point uniform in a strip
// whose |x| is below the next strip's width lies under f: that is nearly every draw (one 64-bit
// number, one multiply, one compare); the rest test the strip's wedge against f, or draw from the
// tail beyond r (Marsaglia, 1964).
namespace zig {
inline constexpr int kLayers = 256;
inline constexpr double kR = 3.6541528853610088;
// r f(r) + the tail's area sqrt(pi / 2) erfc(r / sqrt 2) (test_sim_plant checks both).
inline constexpr double kV = 0.004928673233974658;
struct Tables {
  std::array<double, kLayers + 1> x;   // the strips' widths: x[0] = v / f(r), x[1] = r, ..., x[kLayers] = 0
  std::array<double, kLayers + 1> fx;  // f(x[i]); fx[0] = f(r), the base rectangle's top
  std::array<double, kLayers> ratio;   // x[i + 1] / x[i]: a draw with |u| below it is under f
};
// Filled once at static initialisation (clang does not evaluate libm calls at compile time).
inline Tables make_tables() {
  Tables t{};
  t.x[0] = kV / std::exp(-0.5 * kR * kR);
  t.x[1] = kR;
  for (int i = 2; i < kLayers; ++i) t.x[i] = std::sqrt(-2.0 * std::log(kV / t.x[i - 1] + std::exp(-0.5 * t.x[i - 1] * t.x[i - 1])));
  t.x[kLayers] = 0.0;
  t.fx[0] = std::exp(-0.5 * kR * kR);
  for (int i = 1; i <= kLayers; ++i) t.fx[i] = std::exp(-0.5 * t.x[i] * t.x[i]);
  for (int i = 0; i < kLayers; ++i) t.ratio[i] = t.x[i + 1] / t.x[i];
  return t;
}
inline const Tables kTables = make_tables();
}  // namespace zig

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 1) { reseed(seed); }

  void reseed(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& s : s_) {
      x += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = x;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      s = z ^ (z >> 31);
    }
  }

  std::uint64_t next_u64() {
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

  // Uniform in (0, 1]: never 0, so the tail's log() below is finite.
  double uniform() { return (static_cast<double>(next_u64() >> 11) + 1.0) * (1.0 / 9007199254740992.0); }

  // One 64-bit draw: its low 8 bits pick the strip, its top 53 bits (as a signed number) are
  // u in [-1, 1), and x = u x[strip] is the sample when |u| is below the strip's ratio.
  [[gnu::always_inline]] double normal() {
    const zig::Tables& z = zig::kTables;
    for (;;) {
      const std::uint64_t b = next_u64();
      const unsigned i = static_cast<unsigned>(b & (zig::kLayers - 1));
      const double u = static_cast<double>(static_cast<std::int64_t>(b) >> 11) * 0x1p-52;
      const double x = u * z.x[i];
      if (std::fabs(u) < z.ratio[i]) [[likely]]
        return x;
      if (const double w = off_core(i, x); !std::isnan(w)) return w;
    }
  }

 private:
  // The strip's part outside its core: the tail beyond r (strip 0) or the wedge between f(x[i])
  // and f(x[i + 1]). NaN: rejected, draw again.
  [[gnu::noinline]] double off_core(unsigned i, double x) {
    const zig::Tables& z = zig::kTables;
    if (i == 0) {
      double t, y;
      do {
        t = -std::log(uniform()) / zig::kR;
        y = -std::log(uniform());
      } while (2.0 * y < t * t);
      return x < 0 ? -(zig::kR + t) : zig::kR + t;
    }
    const double y = z.fx[i] + uniform() * (z.fx[i + 1] - z.fx[i]);
    return y < std::exp(-0.5 * x * x) ? x : NAN;
  }
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

}  // namespace exo::sim
