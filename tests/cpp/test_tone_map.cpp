// Tone mapping (tone_map.h): the curves at points worked out by hand, the exposure as a power of
// two, the defaults leaving [0, 1] untouched, monotone and finite outputs in [0, 1] for any float
// (0, huge values, ±inf, NaN), and the errors that name the field.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "lumen/errors.h"
#include "lumen/tone_map.h"

using namespace lumen;

namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kMax = std::numeric_limits<float>::max();
const ToneCurve kCurves[] = {ToneCurve::clamp, ToneCurve::reinhard, ToneCurve::aces};

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

// 0, then 1e-30 … 3.4e38 in steps of 2^(1/8), then the largest float.
std::vector<float> sweep() {
  std::vector<float> xs{0.0f};
  for (double x = 1e-30; x < double(kMax); x *= std::exp2(0.125)) xs.push_back(float(x));
  xs.push_back(kMax);
  return xs;
}
}  // namespace

TEST(ToneMap, ReinhardAtKnownPoints) {
  EXPECT_EQ(reinhard(0.0), 0.0);
  EXPECT_EQ(reinhard(1.0), 0.5);   // 1 / 2
  EXPECT_EQ(reinhard(3.0), 0.75);  // 3 / 4
  EXPECT_DOUBLE_EQ(reinhard(0.25), 0.2);  // 0.25 / 1.25
  EXPECT_EQ(tone_map(1.0f, {0.0, ToneCurve::reinhard}), 0.5f);
  EXPECT_FLOAT_EQ(tone_map(1.0f, {1.0, ToneCurve::reinhard}), 2.0f / 3.0f);  // 2 / 3
}

// Narkowicz: (x(2.51x + 0.03)) / (x(2.43x + 0.59) + 0.14).
TEST(ToneMap, AcesAtKnownPoints) {
  EXPECT_EQ(aces_fitted(0.0), 0.0);
  EXPECT_NEAR(aces_fitted(0.18), 0.086724 / 0.324932, 1e-12);  // 0.2669: mid-grey
  EXPECT_NEAR(aces_fitted(0.5), 0.6425 / 1.0425, 1e-12);       // 0.6163
  EXPECT_NEAR(aces_fitted(1.0), 2.54 / 3.16, 1e-12);           // 0.8038
  EXPECT_NEAR(aces_fitted(7.0), 0.99886, 1e-5);
  // 1 where 0.08x² − 0.56x − 0.14 ≥ 0, i.e. from x = (0.56 + √0.3584) / 0.16 = 7.2417 on.
  EXPECT_LT(aces_fitted(7.24), 1.0);
  EXPECT_EQ(aces_fitted(7.25), 1.0);
  EXPECT_EQ(aces_fitted(1e6), 1.0);  // the rational tends to 2.51/2.43 = 1.033: clamped
  EXPECT_FLOAT_EQ(tone_map(0.5f, {1.0, ToneCurve::aces}), float(2.54 / 3.16));
}

TEST(ToneMap, ExposureIsAPowerOfTwo) {
  EXPECT_EQ(tone_map(0.25f, {2.0, ToneCurve::clamp}), 1.0f);
  EXPECT_EQ(tone_map(0.25f, {1.0, ToneCurve::clamp}), 0.5f);
  EXPECT_EQ(tone_map(1.0f, {-1.0, ToneCurve::clamp}), 0.5f);
  EXPECT_EQ(tone_map(3.0f, {-3.0, ToneCurve::clamp}), 0.375f);
  EXPECT_FLOAT_EQ(tone_map(0.6f, {std::log2(1.0 / 0.6), ToneCurve::clamp}), 1.0f);
  EXPECT_EQ(tone_map(0.75f, {0.0, ToneCurve::clamp}), 0.75f);
}

// The default (clamp, exposure 0) changes no value in [0, 1]: existing PNGs stay the same.
TEST(ToneMap, DefaultLeavesZeroToOneAlone) {
  for (int i = 0; i <= 1 << 20; ++i) {
    float x = float(i) / float(1 << 20);
    ASSERT_EQ(tone_map(x, {}), x) << x;
  }
  EXPECT_EQ(tone_map(1e-40f, {}), 1e-40f);  // a denormal
  EXPECT_EQ(tone_map(1.5f, {}), 1.0f);
  EXPECT_EQ(tone_map(-0.5f, {}), 0.0f);
}

TEST(ToneMap, SpecialValues) {
  for (ToneCurve c : kCurves) {
    for (double e : {-64.0, 0.0, 64.0}) {
      const ToneMapping t{e, c};
      EXPECT_EQ(tone_map(kNaN, t), 0.0f) << tone_curve_name(c) << " " << e;
      EXPECT_EQ(tone_map(-kNaN, t), 0.0f);
      EXPECT_EQ(tone_map(-kInf, t), 0.0f);
      EXPECT_EQ(tone_map(-1.0f, t), 0.0f);
      EXPECT_EQ(tone_map(-0.0f, t), 0.0f);
      EXPECT_EQ(tone_map(0.0f, t), 0.0f);
      EXPECT_EQ(tone_map(kInf, t), 1.0f);
    }
    EXPECT_EQ(tone_map(kMax, {0.0, c}), 1.0f) << tone_curve_name(c);
    EXPECT_EQ(tone_map(kMax, {64.0, c}), 1.0f) << tone_curve_name(c);  // 2^64 · FLT_MAX is still a double
  }
}

TEST(ToneMap, MonotoneFiniteAndInZeroToOne) {
  const std::vector<float> xs = sweep();
  ASSERT_GT(xs.size(), 1000u);
  for (ToneCurve c : kCurves) {
    for (double e : {-64.0, -3.0, 0.0, 2.5, 64.0}) {
      float last = 0.0f;
      for (float x : xs) {
        float y = tone_map(x, {e, c});
        ASSERT_TRUE(std::isfinite(y)) << tone_curve_name(c) << " " << e << " at " << x;
        ASSERT_GE(y, last) << tone_curve_name(c) << " " << e << " at " << x;
        ASSERT_LE(y, 1.0f) << tone_curve_name(c) << " " << e << " at " << x;
        last = y;
      }
      EXPECT_EQ(last, 1.0f) << tone_curve_name(c) << " " << e;  // FLT_MAX · 2^-64 = 1.8e19 is still white
    }
  }
  // Reinhard keeps a gradation far above 1, where clamp is white.
  EXPECT_LT(tone_map(1000.0f, {0.0, ToneCurve::reinhard}), 1.0f);
}

TEST(ToneMap, NamesAndErrors) {
  for (ToneCurve c : kCurves) EXPECT_EQ(parse_tone_curve(tone_curve_name(c), "x"), c);
  EXPECT_EQ(message_of([] { parse_tone_curve("foo", "image.tonemap"); }),
            "image.tonemap: unknown value \"foo\" (expected one of \"clamp\", \"reinhard\", \"aces\")");
  EXPECT_EQ(message_of([] { parse_tone_curve("ACES", "--tonemap"); }).rfind("--tonemap: unknown value \"ACES\"", 0), 0u);
  EXPECT_EQ(message_of([] { check_exposure(64.0, "e"); }), "");
  EXPECT_EQ(message_of([] { check_exposure(-64.0, "e"); }), "");
  EXPECT_EQ(message_of([] { check_exposure(64.5, "--exposure"); }), "--exposure: must be in [-64, 64], got 64.5");
  EXPECT_EQ(message_of([] { check_exposure(std::nan(""), "e"); }), "e: must be in [-64, 64], got nan");
  EXPECT_EQ(message_of([] { check_exposure(-std::numeric_limits<double>::infinity(), "e"); }),
            "e: must be in [-64, 64], got -inf");
}
