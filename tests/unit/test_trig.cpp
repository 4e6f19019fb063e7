// firmware/core/trig.hpp against the exact values (glibc's long double functions: within 2^-11
// of a double ulp) and against glibc's double functions: the error bounds trig.hpp states, on
// 10^6 arguments of each function, and the edge cases (signed zeros, +-pi and the quadrant edges,
// the end of the fast range, infinities, NaN, subnormals).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "firmware/core/trig.hpp"

namespace {

namespace trig = exo::trig;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr int kArgs = 1'000'000;

// |got - exact| in ulps of the exact value (the double binade it falls in; subnormals' ulp 2^-1074).
double ulps(double got, long double exact) {
  const long double ae = std::fabs(exact);
  int e = 0;
  (void)std::frexp(static_cast<double>(ae), &e);  // ae in [2^(e-1), 2^e)
  const long double ulp = std::ldexp(1.0L, std::max(e - 53, -1074));
  return static_cast<double>(std::fabs(static_cast<long double>(got) - exact) / ulp);
}

// Distance in representable doubles (same sign, finite).
long ulp_distance(double a, double b) {
  if (a == b) return 0;
  long n = 0;
  for (double v = a; v != b && n < 100; ++n) v = std::nextafter(v, b);
  return n;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

struct Worst {
  double mine = 0.0, libm = 0.0, at = 0.0, at2 = 0.0;
  long distance = 0;
  void add(double m, double l, long d, double a, double b = 0.0) {
    if (m > mine) {
      mine = m;
      at = a;
      at2 = b;
    }
    libm = std::max(libm, l);
    distance = std::max(distance, d);
  }
  void print(const char* what) const {
    std::printf("%s: max error %.3f ulp at (%.17g, %.17g), glibc's %.3f ulp; at most %ld ulp from glibc\n", what,
                mine, at, at2, libm, distance);
  }
};

// A check of one pair (a, b): mine(a, b) against exact(a, b) in long double and beside libm(a, b).
template <class F, class G, class H>
auto pair_check(Worst& w, F mine, G libm, H exact) {
  return [&w, mine, libm, exact](double a, double b) {
    const double got = mine(a, b), lib = libm(a, b);
    const long double e = exact(static_cast<long double>(a), static_cast<long double>(b));
    w.add(ulps(got, e), ulps(lib, e), ulp_distance(got, lib), a, b);
  };
}

// kArgs pairs: half uniform in (-span, span), half log-uniform over 2^-lg .. 2^lg with either sign.
template <class C>
void random_pairs(std::uint64_t seed, double span, double lg, C check) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-span, span), l(-lg, lg), sign(-1.0, 1.0);
  for (int i = 0; i < kArgs / 2; ++i) check(u(rng), u(rng));
  for (int i = 0; i < kArgs / 2; ++i) {
    check(std::copysign(std::exp2(l(rng)), sign(rng)), std::copysign(std::exp2(l(rng)), sign(rng)));
  }
}

// Arguments: uniform over the callers' range and beyond, and log-uniform over the magnitudes.
std::vector<double> angles() {
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> wide(-20.0, 20.0), lg(-30.0, 20.0), sign(-1.0, 1.0);
  std::vector<double> xs;
  xs.reserve(kArgs + 2000);
  for (int i = 0; i < kArgs / 2; ++i) xs.push_back(wide(rng));
  for (int i = 0; i < kArgs / 2; ++i) xs.push_back(std::copysign(std::exp2(lg(rng)), sign(rng)));
  // The quadrant edges (k pi/4) and their neighbours, up to the end of the fast range.
  for (int q = -64; q <= 64; ++q) {
    const double e = q * 0.78539816339744830962;
    xs.insert(xs.end(), {e, std::nextafter(e, kInf), std::nextafter(e, -kInf)});
  }
  for (const double big : {1e3, 1e5, 0x1p20 - 1.0, std::nextafter(0x1p20, 0.0)}) xs.insert(xs.end(), {big, -big});
  return xs;
}

TEST(Trig, SinCosWithinTheBound) {
  Worst ws, wc;
  for (const double x : angles()) {
    const trig::SinCos sc = trig::sin_cos(x);
    const long double es = std::sin(static_cast<long double>(x)), ec = std::cos(static_cast<long double>(x));
    ws.add(ulps(sc.sin, es), ulps(std::sin(x), es), ulp_distance(sc.sin, std::sin(x)), x);
    wc.add(ulps(sc.cos, ec), ulps(std::cos(x), ec), ulp_distance(sc.cos, std::cos(x)), x);
  }
  ws.print("sin");
  wc.print("cos");
  EXPECT_LE(ws.mine, 0.85);
  EXPECT_LE(wc.mine, 0.85);
  EXPECT_LE(ws.distance, 1);
  EXPECT_LE(wc.distance, 1);
}

TEST(Trig, SinCosEdges) {
  for (const double z : {0.0, -0.0}) {
    const trig::SinCos sc = trig::sin_cos(z);
    EXPECT_TRUE(same(sc.sin, z));
    EXPECT_EQ(sc.cos, 1.0);
  }
  // +-pi, +-pi/2: the nearest doubles' sin and cos (tiny, or one) to the bound.
  for (const double x : {3.14159265358979323846, -3.14159265358979323846, 1.57079632679489661923,
                         -1.57079632679489661923}) {
    const trig::SinCos sc = trig::sin_cos(x);
    EXPECT_LE(ulps(sc.sin, std::sin(static_cast<long double>(x))), 0.85) << x;
    EXPECT_LE(ulps(sc.cos, std::cos(static_cast<long double>(x))), 0.85) << x;
  }
  // The library's beyond the fast range (bit for bit), and NaN for infinities and NaN.
  for (const double x : {0x1p20, -0x1p20, 1e22, -1e300, std::numeric_limits<double>::max()}) {
    const trig::SinCos sc = trig::sin_cos(x);
    EXPECT_TRUE(same(sc.sin, std::sin(x))) << x;
    EXPECT_TRUE(same(sc.cos, std::cos(x))) << x;
  }
  for (const double x : {kInf, -kInf, kNan}) {
    const trig::SinCos sc = trig::sin_cos(x);
    EXPECT_TRUE(std::isnan(sc.sin) && std::isnan(sc.cos)) << x;
  }
  // A subnormal: sin x = x, cos x = 1.
  const trig::SinCos sub = trig::sin_cos(4.9406564584124654e-324);
  EXPECT_EQ(sub.sin, 4.9406564584124654e-324);
  EXPECT_EQ(sub.cos, 1.0);
}

TEST(Trig, SinCos2IsSinCosPerLane) {
  std::vector<double> xs = angles();
  xs.insert(xs.end(), {0.0, -0.0, 0x1p20, -1e300, kInf, kNan});
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    trig::SinCos a, b;
    trig::sin_cos2(xs[i], xs[i + 1], a, b);
    const trig::SinCos ea = trig::sin_cos(xs[i]), eb = trig::sin_cos(xs[i + 1]);
    ASSERT_TRUE(same(a.sin, ea.sin) && same(a.cos, ea.cos) && same(b.sin, eb.sin) && same(b.cos, eb.cos))
        << xs[i] << " " << xs[i + 1];
  }
}

TEST(Trig, Atan2WithinTheBound) {
  Worst w;
  const auto check = pair_check(
      w, [](double y, double x) { return trig::atan2(y, x); }, [](double y, double x) { return std::atan2(y, x); },
      [](long double y, long double x) { return std::atan2(y, x); });
  random_pairs(16, 2.0, 40.0, check);
  // The reduction's edges: |y| / |x| at j/16 +- 1/32 and 3/32, ratios of one, each quadrant.
  for (int j = 0; j <= 33; ++j) {
    const double r = j / 32.0;
    for (const double v : {r, std::nextafter(r, 0.0), std::nextafter(r, 2.0)}) {
      for (const double sy : {1.0, -1.0}) {
        for (const double sx : {1.0, -1.0}) {
          check(sy * v, sx * 1.0);
          check(sx * 1.0, sy * v);
          check(sy * v * 3.7, sx * 3.7);
        }
      }
    }
  }
  w.print("atan2");
  EXPECT_LE(w.mine, 1.00);
  EXPECT_LE(w.distance, 1);
}

TEST(Trig, Atan2Edges) {
  // Signed zeros and the axes (C's Annex F), equal to the library's bit for bit.
  const double vals[] = {0.0, -0.0, 1.0, -1.0, 1e-310, -1e-310, 1e300, -1e300, kInf, -kInf, kNan,
                         std::numeric_limits<double>::max(), -std::numeric_limits<double>::max()};
  for (const double y : vals) {
    for (const double x : vals) {
      const double got = trig::atan2(y, x), lib = std::atan2(y, x);
      if (std::isnan(lib)) {
        EXPECT_TRUE(std::isnan(got)) << y << " " << x;
      } else {
        EXPECT_LE(ulp_distance(got, lib), 1) << y << " " << x;
        EXPECT_EQ(std::signbit(got), std::signbit(lib)) << y << " " << x;
        EXPECT_LE(ulps(got, std::atan2(static_cast<long double>(y), static_cast<long double>(x))), 1.0)
            << y << " " << x;
      }
    }
  }
  EXPECT_TRUE(same(trig::atan2(0.0, 1.0), 0.0));
  EXPECT_TRUE(same(trig::atan2(-0.0, 1.0), -0.0));
  EXPECT_EQ(trig::atan2(0.0, -1.0), std::atan2(0.0, -1.0));   // pi
  EXPECT_EQ(trig::atan2(-0.0, -1.0), std::atan2(-0.0, -1.0));  // -pi
  EXPECT_EQ(trig::atan2(1.0, 1.0), std::atan2(1.0, 1.0));      // pi/4
}

TEST(Trig, HypotWithinTheBound) {
  Worst w;
  const auto check = pair_check(
      w, [](double x, double y) { return trig::hypot(x, y); }, [](double x, double y) { return std::hypot(x, y); },
      [](long double x, long double y) { return std::hypot(x, y); });
  random_pairs(18, 1.5, 480.0, check);
  w.print("hypot");
  EXPECT_LE(w.mine, 0.55);
  EXPECT_LE(w.distance, 1);
  // Zeros, the library's beyond the range (overflow-free, subnormals), infinities over NaN.
  EXPECT_TRUE(same(trig::hypot(0.0, -0.0), 0.0));
  EXPECT_EQ(trig::hypot(-3.0, 4.0), 5.0);
  for (const double x : {1e300, -1e300, 1e-310, std::numeric_limits<double>::max()}) {
    EXPECT_TRUE(same(trig::hypot(x, x), std::hypot(x, x))) << x;
    EXPECT_TRUE(same(trig::hypot(x, 1.0), std::hypot(x, 1.0))) << x;
  }
  EXPECT_EQ(trig::hypot(kInf, kNan), kInf);
  EXPECT_EQ(trig::hypot(kNan, -kInf), kInf);
  EXPECT_TRUE(std::isnan(trig::hypot(kNan, 1.0)));
}

}  // namespace
