#include "brdf.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace lumen {

void evaluate_brdf(const Material& m, const vec3* wi, const vec3* wo, const vec3* n, const vec3* t,
                   size_t count, rgb* out, int spectral_bins) {
  auto check = [&](const vec3* v, const char* name) {
    if (!v) return;
    for (size_t i = 0; i < count; ++i) {
      float len = glm::length(v[i]);
      if (!std::isfinite(len) || std::fabs(len - 1.0f) > 1e-3f)
        throw std::invalid_argument(std::string(name) + "[" + std::to_string(i) + "] is not a unit vector (length " +
                                    std::to_string(len) + ")");
    }
  };
  check(wi, "wi");
  check(wo, "wo");
  check(n, "n");
  if (t)
    for (size_t i = 0; i < count; ++i)
      if (!std::isfinite(glm::length(t[i]))) throw std::invalid_argument("tangent[" + std::to_string(i) + "] is not finite");
  int bins = spectral_bins > 0 ? spectral_bins : (m.wants_spectral() ? kDefaultSpectralBins : 0);
  SpectralSampling sampling(bins);
  SpectralMaterial sm = bins > 0 ? SpectralMaterial(m, sampling) : SpectralMaterial();
  for (size_t i = 0; i < count; ++i) {
    Directions d = make_directions(n[i], wi[i], wo[i]);
    if (m.needs_tangent) set_tangent_frame(d, t ? t[i] : (m.tangent_world ? *m.tangent_world : vec3(0.0f)));
    // Both directions in the upper hemisphere (grazing included), else 0.
    if (!(d.NoL >= 0.0f && d.NoV >= 0.0f)) {
      out[i] = rgb(0.0f);
      continue;
    }
    Lobes l = m.lobes(d);
    // (saturated at the largest float where a reflectance up to 1e30 times a sharp lobe overflows)
    out[i] = glm::min(bins > 0 ? sm.brdf(m, l, rgb(1.0f), sampling) : m.brdf(l), rgb(std::numeric_limits<float>::max()));
  }
}

}  // namespace lumen
