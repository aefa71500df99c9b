// Clipping in homogeneous clip space, before the perspective divide (Sutherland & Hodgman 1974,
// "Reentrant polygon clipping"; Blinn & Newell 1978, "Clipping using homogeneous coordinates").
// A point is inside the view volume when -w ≤ x, y, z ≤ w; clipping against the near plane
// z = -w first means w > 0 for every vertex that reaches the divide.
#pragma once
#include "types.h"

namespace lumen {

struct ClipVertex {
  vec4 clip;  // clip-space position
  vec3 bary;  // barycentric coordinates in the original triangle (attributes follow from them)
};

// The near plane's value, w + z, ≥ 0 on its inner side (plane 0 of the outcode).
inline float near_plane_value(const vec4& p) { return p.w + p.z; }

// Signed distance-like value of p to plane k; ≥ 0 inside. Planes: w±x, w±y, w±z.
inline float plane_value(const vec4& p, int k) {
  switch (k) {
    case 0: return near_plane_value(p);  // near first: afterwards w > 0
    case 1: return p.w - p.z;
    case 2: return p.w + p.x;
    case 3: return p.w - p.x;
    case 4: return p.w + p.y;
    default: return p.w - p.y;
  }
}

// Outcode: one bit per frustum plane the point is outside of (0: inside all six). (Inline: the
// set-up asks it of every vertex of every triangle, 3M times a frame at 1M triangles.)
inline unsigned clip_outcode(const vec4& p) {
  unsigned code = 0;
  for (int k = 0; k < 6; ++k)
    if (plane_value(p, k) < 0.0f) code |= 1u << k;
  return code;
}

// Clips a convex polygon of n vertices against all six planes. `out` must hold n + 6 vertices.
// Returns the number of vertices of the clipped polygon (0 when nothing is inside).
int clip_polygon_homogeneous(const ClipVertex* in, int n, ClipVertex* out);

inline constexpr int kMaxClippedVertices = 9;  // a triangle gains at most one vertex per plane

}  // namespace lumen
