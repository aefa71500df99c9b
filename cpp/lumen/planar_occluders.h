// Planar occluders: an object whose triangles all lie in one plane (a floor, a wall, a quad
// light's backing) cannot occlude a shadow ray whose whole segment lies on one side of that
// plane, farther from it than the triangles' own distance from it. The shadow-ray tracer keeps
// such objects out of its main BVH and traces a ray through them only where that cannot be
// shown (shadow_rays.h): most rays of a scene with large floors and walls never meet them.
//
// The test is exact: the signed distance s(t) = n·(o + t·d) - c is affine in t, so a segment
// whose two ends are beyond the plane's thickness on one side stays beyond it; and the part of
// a ray farther than |o - C| + R along it is outside a sphere (C, R) that holds the triangles.
// The float evaluation's rounding is bounded and added to the thickness.
#pragma once
#include <cmath>
#include <cstddef>
#include <optional>

#include "simd.h"
#include "types.h"

namespace lumen {

struct PlanarOccluder {
  float nx, ny, nz, c;       // unit normal and offset: the plane n·x = c
  float cx, cy, cz, radius;  // a sphere holding its triangles
  float thickness;           // the most any point of its triangles lies from the plane (n, c as floats)
};

// The plane of triangles [first, first + count) when all their vertices lie within 1e-5 of its
// size of one (the largest triangle's), else nothing.
std::optional<PlanarOccluder> fit_planar_occluder(const vec3* positions, const uvec3* triangles, size_t first,
                                                  size_t count);

// Rays in SIMD lanes (simd.h) as the test below reads them: the segments o + t·d for t in
// [0, t_end], t_end = tfar, or less where the ray is already out of the sphere (centre, radius)
// that holds every occluder (d a unit vector, tfar possibly infinite); their ends, and what the
// rounding of n·x - c at each end scales with (|o|₁; |end|₁ + t_end).
template <class F>
struct Segments {
  F ox, oy, oz, ex, ey, ez, o1, e1;
};
template <class F>
LUMEN_KERNEL Segments<F> shadow_segments(const F& ox, const F& oy, const F& oz, const F& dx, const F& dy,
                                         const F& dz, const F& tfar, vec3 centre, float radius) {
  using simd::stdx::abs;
  const F reach = (abs(ox - centre.x) + abs(oy - centre.y) + abs(oz - centre.z) + radius) * 1.00001f;  // (|q|₁ ≥ |q|)
  const F t = simd::select(tfar < reach, tfar, reach);
  Segments<F> s{ox, oy, oz, ox + t * dx, oy + t * dy, oz + t * dz, abs(ox) + abs(oy) + abs(oz), F(0.0f)};
  s.e1 = abs(s.ex) + abs(s.ey) + abs(s.ez) + t;
  return s;
}

// Whether each segment is shown to meet none of the occluder's triangles: both its ends beyond
// the thickness, with the rounding of n·x - c in float, on one side.
template <class F>
LUMEN_KERNEL typename F::mask_type segments_miss(const PlanarOccluder& p, const Segments<F>& s) {
  constexpr float kRounding = 1.0f / (1 << 21);  // (a few roundings of float, 2^-24 each, with room)
  const F s0 = p.nx * s.ox + p.ny * s.oy + p.nz * s.oz - p.c;
  const F s1 = p.nx * s.ex + p.ny * s.ey + p.nz * s.ez - p.c;
  const float c = std::fabs(p.c) * kRounding + p.thickness;
  const F m0 = kRounding * s.o1 + c, m1 = kRounding * s.e1 + c;
  return ((s0 > m0) && (s1 > m1)) || ((s0 < -m0) && (s1 < -m1));
}

}  // namespace lumen
