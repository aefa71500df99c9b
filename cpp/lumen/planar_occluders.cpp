#include "planar_occluders.h"

#include <algorithm>
#include <limits>

namespace lumen {

std::optional<PlanarOccluder> fit_planar_occluder(const vec3* positions, const uvec3* triangles, size_t first,
                                                  size_t count) {
  if (count == 0) return std::nullopt;
  // First, cheaply, a curved mesh (most are) turned away: 64 of its triangles, spread over it,
  // against the plane of the first that has one, at a tolerance 100 times the final one's.
  {
    size_t first_plane = first;
    dvec3 a(0.0), n(0.0);
    for (; first_plane < first + count; ++first_plane) {
      a = dvec3(positions[triangles[first_plane].x]);
      n = glm::cross(dvec3(positions[triangles[first_plane].y]) - a, dvec3(positions[triangles[first_plane].z]) - a);
      if (glm::length(n) > 0.0) break;
    }
    if (first_plane == first + count) return std::nullopt;
    n = glm::normalize(n);
    const size_t step = std::max<size_t>(1, count / 64);
    for (size_t t = first; t < first + count; t += step)
      for (int k = 0; k < 3; ++k) {
        const dvec3 v(positions[triangles[t][k]]);
        if (std::fabs(glm::dot(n, v - a)) > 1e-3 * glm::length(v - a)) return std::nullopt;
      }
  }
  // The plane of the largest triangle, in double.
  dvec3 normal(0.0), origin(0.0);
  double largest = 0.0;
  dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  for (size_t t = first; t < first + count; ++t) {
    const dvec3 a(positions[triangles[t].x]), b(positions[triangles[t].y]), c(positions[triangles[t].z]);
    const dvec3 n = glm::cross(b - a, c - a);
    const double area = glm::length(n);
    if (area > largest) largest = area, normal = n / area, origin = a;
    for (const dvec3& v : {a, b, c}) lo = glm::min(lo, v), hi = glm::max(hi, v);
  }
  if (!(largest > 0.0) || !std::isfinite(largest)) return std::nullopt;
  const dvec3 centre = 0.5 * (lo + hi);
  const double offset = glm::dot(normal, origin);
  double deviation = 0.0, radius = 0.0, farthest = 0.0;
  for (size_t t = first; t < first + count; ++t)
    for (int k = 0; k < 3; ++k) {
      const dvec3 v(positions[triangles[t][k]]);
      deviation = std::max(deviation, std::fabs(glm::dot(normal, v) - offset));
      radius = std::max(radius, glm::length(v - centre));
      farthest = std::max(farthest, std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z));
    }
  if (!(deviation <= 1e-5 * radius)) return std::nullopt;  // curved (or not finite)
  PlanarOccluder p;
  p.nx = float(normal.x), p.ny = float(normal.y), p.nz = float(normal.z), p.c = float(offset);
  p.cx = float(centre.x), p.cy = float(centre.y), p.cz = float(centre.z);
  p.radius = float(radius * (1.0 + 1e-6)) + std::numeric_limits<float>::min();
  // The triangles' points from the float plane: the deviation, plus what rounding n and c moved
  // it by there (|Δn|·|v|₁ + |Δc|), with room.
  const double moved = std::max({std::fabs(p.nx - normal.x), std::fabs(p.ny - normal.y), std::fabs(p.nz - normal.z)}) *
                           farthest + std::fabs(double(p.c) - offset);
  p.thickness = float(2.0 * (deviation + moved)) + std::numeric_limits<float>::min();
  return p;
}

}  // namespace lumen
