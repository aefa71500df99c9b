// Tone mapping: how a linear radiance becomes a display value in [0, 1] before the sRGB transfer
// curve and 8 bits (image_io.h). First the exposure, x · 2^exposure (stops), then a curve, per
// channel:
//   clamp:    min(x, 1)                               values ≥ 1 are white (the default)
//   reinhard: x / (1 + x)                             Reinhard et al., "Photographic Tone
//             Reproduction for Digital Images", SIGGRAPH 2002, eq. 3 (per channel, not on the
//             luminance: every result stays in [0, 1), bright colours desaturate toward white)
//   aces:     min(x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14), 1)   Narkowicz, "ACES Filmic Tone
//             Mapping Curve" (2016), a fit of the ACES RRT + ODT; 1 from x ≈ 7.24 on. Narkowicz
//             scales the input by 0.6 first: that is exposure −0.737.
// Any input: NaN → 0, x ≤ 0 (−∞ included) → 0, +∞ → 1, so every output is finite.
#pragma once
#include <string>

namespace lumen {

enum class ToneCurve { clamp, reinhard, aces };

struct ToneMapping {
  double exposure = 0.0;  // stops: the linear values are multiplied by 2^exposure
  ToneCurve curve = ToneCurve::clamp;
};

inline constexpr double kMaxExposureStops = 64.0;

// The curves for finite x ≥ 0, in double (so x² does not overflow for any float).
double reinhard(double x);
double aces_fitted(double x);
// The display value in [0, 1] of a linear value.
float tone_map(float linear, const ToneMapping& t);

// "clamp" | "reinhard" | "aces"; else a SceneError: `where: unknown value "foo" (expected one
// of "clamp", "reinhard", "aces")`.
ToneCurve parse_tone_curve(const std::string& name, const std::string& where);
const char* tone_curve_name(ToneCurve curve);
// A SceneError `where: must be in [-64, 64], got …` unless |stops| ≤ kMaxExposureStops.
void check_exposure(double stops, const std::string& where);

}  // namespace lumen
