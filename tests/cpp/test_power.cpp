// materials/power.h: integer_exponent's range, and power(x, n) for the models' exponents: the
// correctly rounded x^n for whole n up to 2^16 (binary exponentiation in double), std::pow for
// the rest, and the special values 0^0, 0^n, 1^n.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "lumen/materials/power.h"

using namespace lumen;

namespace {

// Distance in units in the last place between two finite floats (the bits as a monotonic
// integer line, +0 and -0 both at 0).
int64_t ulp_distance(float a, float b) {
  auto ordered = [](float x) {
    int32_t i;
    std::memcpy(&i, &x, sizeof i);
    return i < 0 ? -int64_t(i & 0x7fffffff) : int64_t(i);
  };
  const int64_t d = ordered(a) - ordered(b);
  return d < 0 ? -d : d;
}

const std::vector<float> kIntegerExponents = {1, 2, 3, 7, 32, 64, 100, 128, 1000, 65536};

}  // namespace

TEST(Power, IntegerExponentOfWholeNumbersUpTo65536IsThemselves) {
  for (int32_t k = 0; k <= 65536; ++k) ASSERT_EQ(integer_exponent(float(k)), k) << k;
  EXPECT_EQ(integer_exponent(-0.0f), 0);
}

TEST(Power, IntegerExponentRejectsFractionsNegativesTooLargeAndNonFinite) {
  EXPECT_EQ(integer_exponent(0.5f), -1);
  EXPECT_EQ(integer_exponent(12.5f), -1);
  EXPECT_EQ(integer_exponent(65535.5f), -1);
  EXPECT_EQ(integer_exponent(std::nextafter(1.0f, 2.0f)), -1);
  EXPECT_EQ(integer_exponent(-1.0f), -1);
  EXPECT_EQ(integer_exponent(-65536.0f), -1);
  EXPECT_EQ(integer_exponent(65537.0f), -1);
  EXPECT_EQ(integer_exponent(1e6f), -1);
  EXPECT_EQ(integer_exponent(std::numeric_limits<float>::quiet_NaN()), -1);
  EXPECT_EQ(integer_exponent(std::numeric_limits<float>::infinity()), -1);
  EXPECT_EQ(integer_exponent(-std::numeric_limits<float>::infinity()), -1);
}

// x uniform in [0, 1]: most x^n for large n underflow; the second sweep draws x = e^(-t/n),
// t in [0, 80], so that x^n = e^(-t) spans [e^-80, 1] for every n.
TEST(Power, IntegerExponentIsTheCorrectlyRoundedPowerWithinOneUlp) {
  std::mt19937 rng(20240611u);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), t(0.0f, 80.0f);
  int64_t total = 0, exact = 0, worst_double = 0, worst_float = 0;
  for (float n : kIntegerExponents) {
    for (int i = 0; i < 40000; ++i) {
      const float x = i % 2 ? unit(rng) : float(std::exp(-double(t(rng)) / double(n)));
      const float got = power(x, n);
      const float ref = float(std::pow(double(x), double(n)));
      const int64_t d = ulp_distance(got, ref);
      ASSERT_LE(d, 1) << "power(" << x << ", " << n << ") = " << got << ", (float)pow(double) = " << ref;
      const int64_t df = ulp_distance(got, std::pow(x, n));
      ASSERT_LE(df, 2) << "power(" << x << ", " << n << ") = " << got << ", std::pow(float) = " << std::pow(x, n);
      ++total;
      exact += d == 0;
      worst_double = std::max(worst_double, d);
      worst_float = std::max(worst_float, df);
    }
  }
  std::printf("[   info   ] %lld of %lld equal to (float)pow(double) (max %lld ulp); max %lld ulp from powf\n",
              (long long)exact, (long long)total, (long long)worst_double, (long long)worst_float);
}

TEST(Power, SpecialValues) {
  EXPECT_EQ(power(0.0f, 0.0f), 1.0f);
  EXPECT_EQ(power(0.5f, 0.0f), 1.0f);
  EXPECT_EQ(power(1.0f, 0.0f), 1.0f);
  for (float n : kIntegerExponents) {
    EXPECT_EQ(power(0.0f, n), 0.0f) << n;
    EXPECT_EQ(power(1.0f, n), 1.0f) << n;
  }
  for (float n : {0.5f, 12.5f, 1e6f, 65537.0f}) {
    EXPECT_EQ(power(0.0f, n), 0.0f) << n;
    EXPECT_EQ(power(1.0f, n), 1.0f) << n;
  }
  EXPECT_EQ(power(0.5f, 1.0f), 0.5f);
  EXPECT_EQ(power(0.5f, 2.0f), 0.25f);
  EXPECT_EQ(power(0.5f, 64.0f), std::ldexp(1.0f, -64));
  EXPECT_EQ(power(0.5f, 149.0f), std::numeric_limits<float>::denorm_min());
  EXPECT_EQ(power(0.5f, 1000.0f), 0.0f);
}

// Other exponents are std::pow's (powf), to the bit.
TEST(Power, NonIntegerExponentIsStdPowExactly) {
  std::mt19937 rng(7u);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (float n : {0.5f, 1.5f, 12.5f, 99.9f, 65536.5f, 65537.0f, 1e6f}) {
    for (int i = 0; i < 20000; ++i) {
      const float x = unit(rng);
      const float got = power(x, n), ref = std::pow(x, n);
      ASSERT_EQ(std::memcmp(&got, &ref, sizeof got), 0) << "power(" << x << ", " << n << ") = " << got << " vs " << ref;
    }
  }
}

TEST(Power, ResultsAreFiniteAndInTheUnitInterval) {
  std::mt19937 rng(99u);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<float> exponents = kIntegerExponents;
  for (float n : {0.0f, 0.5f, 12.5f, 65537.0f, 1e6f}) exponents.push_back(n);
  for (float n : exponents) {
    for (float x : {0.0f, std::numeric_limits<float>::denorm_min(), 1e-30f, 0.5f, std::nextafter(1.0f, 0.0f), 1.0f}) {
      const float r = power(x, n);
      EXPECT_TRUE(std::isfinite(r) && r >= 0.0f && r <= 1.0f) << "power(" << x << ", " << n << ") = " << r;
    }
    for (int i = 0; i < 5000; ++i) {
      const float x = unit(rng), r = power(x, n);
      ASSERT_TRUE(std::isfinite(r) && r >= 0.0f && r <= 1.0f) << "power(" << x << ", " << n << ") = " << r;
    }
  }
}
