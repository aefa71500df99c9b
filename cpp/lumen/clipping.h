// Clipping in homogeneous clip space, before the perspective divide (Sutherland & Hodgman 1974,
// "Reentrant polygon clipping"; Blinn & Newell 1978, "Clipping using homogeneous coordinates").
// A point is inside the view volume when -w ≤ x, y, z ≤ w; clipping against the near plane
// z = -w first means w > 0 for every vertex that reaches the divide.
#pragma once
#include "types.h"

namespace lumen {

// A polygon's vertex, in float (ClipVertex) or in double (ClipVertexD). The set-up clips in
// double: with vertices far away, float loses the point an edge makes on the near plane, whose
// w (the near distance) is small beside their coordinates.
template <class Vec4, class Vec3>
struct ClipVertexOf {
  Vec4 clip;        // clip-space position
  Vec3 bary;        // barycentric coordinates in the original triangle (attributes follow from them)
  int source = -1;  // which vertex of the input it is, if it is one (-1: made on a plane)
};
using ClipVertex = ClipVertexOf<vec4, vec3>;
using ClipVertexD = ClipVertexOf<dvec4, dvec3>;

// The near plane's value, w + z, ≥ 0 on its inner side (plane 0 of the outcode).
template <class Vec4>
inline auto near_plane_value(const Vec4& p) { return p.w + p.z; }

// Signed distance-like value of p to plane k; ≥ 0 inside. Planes: w±x, w±y, w±z.
template <class Vec4>
inline auto plane_value(const Vec4& p, int k) {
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

inline constexpr int kMaxClippedVertices = 9;  // a triangle gains at most one vertex per plane

// Clips a convex polygon of n vertices (at most kMaxClippedVertices) against all six planes.
// `out` must hold n + 6 vertices. Returns the number of vertices of the clipped polygon (0 when
// nothing is inside).
template <class Vertex>
int clip_polygon_homogeneous(const Vertex* in, int n, Vertex* out) {
  Vertex buf[2][kMaxClippedVertices + 6];
  for (int i = 0; i < n; ++i) buf[0][i] = in[i], buf[0][i].source = i;
  int cur = 0;
  for (int k = 0; k < 6 && n > 0; ++k) {
    const Vertex* src = buf[cur];
    Vertex* dst = buf[cur ^ 1];
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const Vertex& a = src[i];
      const Vertex& b = src[(i + 1) % n];
      const auto da = plane_value(a.clip, k), db = plane_value(b.clip, k);
      if (da >= 0) dst[m++] = a;
      if ((da >= 0) != (db >= 0)) {
        // The edge crosses the plane at t where da + t (db - da) = 0; computed from the inside
        // end so that the same edge gives the same point in both neighbouring triangles.
        const bool a_in = da >= 0;
        const Vertex& p = a_in ? a : b;
        const Vertex& q = a_in ? b : a;
        const auto dp = a_in ? da : db, dq = a_in ? db : da;
        const auto t = dp / (dp - dq);
        dst[m].clip = p.clip + t * (q.clip - p.clip), dst[m].bary = p.bary + t * (q.bary - p.bary);
        dst[m++].source = -1;
      }
    }
    n = m;
    cur ^= 1;
  }
  for (int i = 0; i < n; ++i) out[i] = buf[cur][i];
  return n;
}

}  // namespace lumen
