// The exact irradiance from a uniformly emitting polygon (J. H. Lambert, "Photometria", 1760; in
// vector form, J. Arvo, "Applications of irradiance tensors to the simulation of non-Lambertian
// phenomena", SIGGRAPH 1995):
//   E(x) = Le/2 · Σ_i Θ_i · (n · Γ_i),   Θ_i = acos(v_i · v_i+1),  Γ_i = normalize(v_i × v_i+1)
// with v_i = normalize(p_i - x), for the part of the polygon above the receiver's tangent plane
// (the polygon is clipped to it first). Exact for unoccluded lighting.
#pragma once
#include <algorithm>
#include <cmath>

#include "../types.h"

namespace lumen {

inline constexpr int kMaxIrradiancePolygon = 128;

// E / Le at point x with unit normal n. `poly` is convex with count ≤ kMaxIrradiancePolygon
// vertices (more are refused: 0); the emitter faces `emitter_normal`; a one-sided emitter gives
// nothing to points behind it.
inline float polygon_irradiance_factor(vec3 x, vec3 n, const vec3* poly, int count, vec3 emitter_normal,
                                       bool two_sided) {
  if (count < 3 || count > kMaxIrradiancePolygon) return 0.0f;
  if (!two_sided && glm::dot(emitter_normal, x - poly[0]) <= 0.0f) return 0.0f;
  // Clip to the hemisphere above x: keep dot(n, p - x) ≥ 0 (Sutherland-Hodgman, one plane; a
  // convex polygon gains at most one vertex).
  // (Rounding can make a nearly coplanar polygon cross the plane many times: room for that.)
  vec3 clipped[2 * kMaxIrradiancePolygon + 2];
  int m = 0;
  for (int i = 0; i < count && m <= 2 * kMaxIrradiancePolygon; ++i) {
    vec3 a = poly[i], b = poly[(i + 1) % count];
    float da = glm::dot(n, a - x), db = glm::dot(n, b - x);
    if (da >= 0.0f) clipped[m++] = a;
    if ((da >= 0.0f) != (db >= 0.0f)) clipped[m++] = a + (da / (da - db)) * (b - a);
  }
  if (m < 3) return 0.0f;
  // The unit directions v_i, each found once (it begins one edge and ends the one before).
  dvec3 v[2 * kMaxIrradiancePolygon + 2];
  for (int i = 0; i < m; ++i) v[i] = glm::normalize(dvec3(clipped[i] - x));
  double sum = 0.0;
  for (int i = 0; i < m; ++i) {
    const dvec3 a = v[i], b = v[i + 1 == m ? 0 : i + 1];
    dvec3 c = glm::cross(a, b);
    double len = glm::length(c);
    if (!(len > 0.0)) continue;
    double theta = std::atan2(len, glm::dot(a, b));  // acos(a·b), accurate for small angles
    sum += theta * glm::dot(dvec3(n), c / len);
  }
  return float(std::fabs(0.5 * sum));
}

}  // namespace lumen
