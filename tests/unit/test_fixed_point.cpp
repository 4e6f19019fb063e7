// q16_16: arithmetic, saturation, rounding, and the stated sin/cos/sqrt error bounds; the
// libm-free rounding (rounding.hpp) against libm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "firmware/core/fixed_point.hpp"
#include "firmware/core/rounding.hpp"

using exo::q16_16;
namespace sc = exo::scalar;

TEST(FixedPoint, ConstexprConversion) {
  constexpr q16_16 a(1.5);
  static_assert(a.raw() == 98304);
  constexpr q16_16 b(-0.25);
  static_assert(b.raw() == -16384);
  static_assert(q16_16(1e9).raw() == q16_16::kRawMax);
  static_assert(q16_16(-1e9).raw() == q16_16::kRawMin);
  static_assert(q16_16(std::numeric_limits<double>::quiet_NaN()).raw() == 0);
  EXPECT_DOUBLE_EQ(q16_16(3.25).to_double(), 3.25);
}

TEST(FixedPoint, ArithmeticMatchesDoubleWithinRounding) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> d(-100.0, 100.0);
  const double lsb = 1.0 / 65536.0;
  for (int i = 0; i < 20000; ++i) {
    const q16_16 a(d(rng)), b(d(rng));
    const double x = a.to_double(), y = b.to_double();
    EXPECT_NEAR((a + b).to_double(), x + y, 1e-12);
    EXPECT_NEAR((a - b).to_double(), x - y, 1e-12);
    EXPECT_NEAR((a * b).to_double(), x * y, 0.5 * lsb + 1e-12);
    if (std::fabs(y) > 0.01) {
      EXPECT_NEAR((a / b).to_double(), x / y, 0.5 * lsb + 1e-12);
    }
  }
}

TEST(FixedPoint, Saturates) {
  const q16_16 big(30000.0);
  EXPECT_EQ((big + big).raw(), q16_16::kRawMax);
  EXPECT_EQ((-big - big).raw(), q16_16::kRawMin);
  EXPECT_EQ((big * big).raw(), q16_16::kRawMax);
  EXPECT_EQ((big * -big).raw(), q16_16::kRawMin);
  EXPECT_EQ((big / q16_16(0.0001)).raw(), q16_16::kRawMax);
  EXPECT_EQ((big / q16_16(0.0)).raw(), q16_16::kRawMax);
  EXPECT_EQ((-big / q16_16(0.0)).raw(), q16_16::kRawMin);
  EXPECT_EQ((-q16_16::min()).raw(), q16_16::kRawMax);  // no wrap on negating the minimum
}

// Stated in fixed_point.hpp: |sin, cos error| <= 2.0e-5 for any q16_16 angle.
TEST(FixedPoint, SinCosErrorBound) {
  double worst = 0.0;
  for (std::int64_t r = -30 * 65536; r <= 30 * 65536; r += 7) {
    const q16_16 x = q16_16::from_raw(static_cast<std::int32_t>(r));
    const double xd = x.to_double();
    worst = std::max(worst, std::fabs(sc::sin(x).to_double() - std::sin(xd)));
    worst = std::max(worst, std::fabs(sc::cos(x).to_double() - std::cos(xd)));
  }
  // Far out in the range too (range reduction).
  std::mt19937 rng(2);
  std::uniform_int_distribution<std::int32_t> any(q16_16::kRawMin / 2, q16_16::kRawMax / 2);
  for (int i = 0; i < 200000; ++i) {
    const q16_16 x = q16_16::from_raw(any(rng));
    worst = std::max(worst, std::fabs(sc::sin(x).to_double() - std::sin(x.to_double())));
  }
  std::printf("sin/cos worst error %.3e\n", worst);
  EXPECT_LE(worst, 2.0e-5);
  EXPECT_GT(worst, 1e-7);  // the bound is a real one: the table does not happen to be exact
}

TEST(FixedPoint, SqrtFloorWithinOneLsb) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(0.0, 30000.0);
  for (int i = 0; i < 20000; ++i) {
    const q16_16 x(d(rng));
    EXPECT_NEAR(sc::sqrt(x).to_double(), std::sqrt(x.to_double()), 1.0 / 65536.0);
  }
  EXPECT_EQ(sc::sqrt(q16_16(-1.0)).raw(), 0);
}

// round_half_away gives libm's llround: the halves, the whole numbers and their neighbours, around
// 2^52 and 2^62 (where the fast path ends), random values.
TEST(Rounding, MatchesLibm) {
  std::vector<double> xs = {0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 0.49999999999999994, -0.49999999999999994,
                            1.0, -1.0, 1e-300, -1e-300, 0x1p52, -0x1p52, 0x1p52 - 0.5, -(0x1p52 - 0.5),
                            0x1p53 + 2.0, 0x1p62 - 1024.0, -(0x1p62 - 1024.0), 0x1p62, -0x1p62, 1e18, -1e18};
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> d(-5000.0, 5000.0);
  for (int i = 0; i < 20000; ++i) xs.push_back(d(rng));
  for (int i = -40; i <= 40; ++i) {
    xs.push_back(std::nextafter(i * 0.5, 1e9));
    xs.push_back(std::nextafter(i * 0.5, -1e9));
  }
  for (const double x : xs) {
    EXPECT_EQ(exo::round_half_away(x), std::llround(x)) << x;
  }
}
