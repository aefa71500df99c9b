// Where a shadow ray starts, so that it neither hits its own surface ("shadow acne") nor starts
// beyond a surface in contact (light leaks).
#pragma once
#include <cmath>
#include <cstring>

#include "types.h"

namespace lumen {

// Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection", Ray Tracing Gems
// (2019), ch. 6: move p along the geometric normal n by a fixed number of float ULPs of each
// coordinate (so the offset scales with the position's own rounding error), and by a small
// absolute step near the origin where ULPs vanish.
// (light_group.h's offset_ray_coordinates() does the same in SIMD lanes)
inline constexpr float kOffsetOrigin = 1.0f / 32.0f;         // below this, ULPs are too small: go absolute
inline constexpr float kOffsetFloatScale = 1.0f / 65536.0f;  // the absolute step, in scene units
inline constexpr float kOffsetIntScale = 256.0f;             // the relative step, in ULPs
inline float offset_ray_coordinate(float p, float n) {
  uint32_t bits;  // (unsigned: ±0's bits moved "below" 0 wrap, as two's complement does; unused then)
  std::memcpy(&bits, &p, 4);
  const int32_t of = int32_t(kOffsetIntScale * n);
  bits += uint32_t((p < 0.0f) ? -of : of);
  float moved;
  std::memcpy(&moved, &bits, 4);
  return std::fabs(p) < kOffsetOrigin ? p + kOffsetFloatScale * n : moved;
}
inline vec3 offset_ray_origin(vec3 p, vec3 n) {
  return vec3(offset_ray_coordinate(p.x, n.x), offset_ray_coordinate(p.y, n.y), offset_ray_coordinate(p.z, n.z));
}

// Hanika, "Hacking the Shadow Terminator", Ray Tracing Gems II (2021), ch. 4: on a triangle
// with smooth vertex normals, lift the shading point onto the curved surface those normals
// imply, so that rays toward lights near the terminator do not hit the neighbouring facets.
// p_i: the triangle's vertices, n_i: their unit normals, b: p's barycentric coordinates.
inline vec3 terminator_safe_point(vec3 p, const vec3 pv[3], const vec3 nv[3], vec3 b) {
  vec3 lifted = p;
  for (int i = 0; i < 3; ++i) {
    float d = glm::dot(p - pv[i], nv[i]);
    if (d < 0.0f) lifted -= b[i] * d * nv[i];  // only ever outward, along the vertex normal
  }
  return lifted;
}

}  // namespace lumen
