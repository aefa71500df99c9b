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

// Outcode: one bit per frustum plane the point is outside of (0: inside all six).
unsigned clip_outcode(const vec4& p);
// The near plane's value, w + z, ≥ 0 on its inner side (plane 0 of the outcode).
inline float near_plane_value(const vec4& p) { return p.w + p.z; }

// Clips a convex polygon of n vertices against all six planes. `out` must hold n + 6 vertices.
// Returns the number of vertices of the clipped polygon (0 when nothing is inside).
int clip_polygon_homogeneous(const ClipVertex* in, int n, ClipVertex* out);

inline constexpr int kMaxClippedVertices = 9;  // a triangle gains at most one vertex per plane

}  // namespace lumen
