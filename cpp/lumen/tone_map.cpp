#include "tone_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "errors.h"

namespace lumen {

double reinhard(double x) { return x / (1.0 + x); }

double aces_fitted(double x) {
  const double a = 2.51, b = 0.03, c = 2.43, d = 0.59, e = 0.14;
  return std::min(x * (a * x + b) / (x * (c * x + d) + e), 1.0);
}

float tone_map(float linear, const ToneMapping& t) {
  double x = double(linear) * std::exp2(t.exposure);
  if (!(x > 0.0)) return 0.0f;  // also NaN
  if (std::isinf(x)) return 1.0f;
  switch (t.curve) {
    case ToneCurve::reinhard: return float(reinhard(x));
    case ToneCurve::aces: return float(aces_fitted(x));
    default: return float(std::min(x, 1.0));
  }
}

ToneCurve parse_tone_curve(const std::string& name, const std::string& where) {
  for (ToneCurve c : {ToneCurve::clamp, ToneCurve::reinhard, ToneCurve::aces})
    if (name == tone_curve_name(c)) return c;
  throw SceneError(where + ": unknown value \"" + name + "\" (expected one of \"clamp\", \"reinhard\", \"aces\")");
}

const char* tone_curve_name(ToneCurve curve) {
  switch (curve) {
    case ToneCurve::reinhard: return "reinhard";
    case ToneCurve::aces: return "aces";
    default: return "clamp";
  }
}

void check_exposure(double stops, const std::string& where) {
  if (!(std::fabs(stops) <= kMaxExposureStops)) {  // also NaN
    char got[32];
    std::snprintf(got, sizeof got, "%g", stops);
    throw SceneError(where + ": must be in [-64, 64], got " + got);
  }
}

}  // namespace lumen
