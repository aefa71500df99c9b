// An object's own ball: a ball about the centre of its box that no other object of the
// shadow-ray BVH enters (the largest such, short of the others' bounding spheres). A shadow ray
// that leaves a hull face of its object (hull_faces.h) from in front of the face's plane and
// away from it cannot meet that object again, and inside the ball there is nothing else: it
// meets nothing before it leaves the ball, and is traced from there (its tnear). The BVH's nodes
// of the object itself, which every such ray would otherwise descend into from its start, are
// skipped. Exact: the segment from the start to the exit point is a chord of the ball (both ends
// inside it, checked with the rounding of their float evaluation), and every point of it lies
// more than the object's clearance in front of the face's plane.
//
// (The same idea as the bounding volumes of shadow-ray culling, Haines & Greenberg, "The Light
// Buffer", IEEE CG&A 6(9), 1986, turned around: the free space about a convex object is known.)
#pragma once
#include <cstddef>
#include <vector>

#include "simd.h"
#include "types.h"

namespace lumen {

struct OwnBall {
  float cx = 0.0f, cy = 0.0f, cz = 0.0f;
  float radius = 0.0f;     // (0: none) the ball an exit is computed on, short of the free one
  float reach2 = 0.0f;     // the square of the farthest an exit point may lie from the centre
  float clearance = 0.0f;  // how far its vertices may lie in front of a hull face's plane
  float rounding = 0.0f;   // the most the view-space vertices are off their exact places
};

// How an object's hull faces hold in view space: the hull faces' tolerance, and the rounding of
// the vertex stage's float transform, both in view-space units (OwnBall::clearance, rounding).
struct HullInView {
  float tolerance = -1.0f;  // < 0: no hull faces
  float rounding = 0.0f;
};

// The own balls of the objects of the triangles [first[o], first[o + 1]) of `positions`: for
// each object with hull faces (hull[o]) in the BVH (in_bvh[o]), the ball free of every other
// object in the BVH; none for the others.
std::vector<OwnBall> own_balls(const std::vector<vec3>& positions, const std::vector<uvec3>& triangles,
                               const std::vector<size_t>& first, const std::vector<HullInView>& hull,
                               const std::vector<uint8_t>& in_bvh);

// What a face adds to its ball's test (the tilt of its float plane, from the rounding of its
// vertices): the least height over its plane a ray must start at, the least rise d·n, or none
// (a sliver, whose plane the rounding tilts too far). p: its view-space vertices, n its unit
// normal out of the object.
struct FaceClearance {
  bool usable = false;
  float min_height = 0.0f, min_rise = 0.0f;
};
FaceClearance face_clearance(const OwnBall& ball, const vec3 p[3]);

// Where shadow rays in SIMD lanes (simd.h) start being traced: past their own ball where they
// leave a hull face of its object (`hull`) in front of it and away from it, else 0. o, d: the
// ray (d a unit vector), tfar its end (< 0: not traced); p the face's first vertex and n its
// unit normal out of the object; c, radius, reach2: the object's ball; min_height, min_rise:
// face_clearance()'s.
template <class F>
LUMEN_KERNEL F tnear_past_own_ball(const F& ox, const F& oy, const F& oz, const F& dx, const F& dy, const F& dz,
                                   const F& tfar, const F& px, const F& py, const F& pz, const F& nx, const F& ny,
                                   const F& nz, const F& cx, const F& cy, const F& cz, const F& radius,
                                   const F& reach2, const F& min_height, const F& min_rise,
                                   typename F::mask_type hull) {
  using simd::select;
  const F height = (ox - px) * nx + (oy - py) * ny + (oz - pz) * nz;
  const F rise = dx * nx + dy * ny + dz * nz;
  const F qx = ox - cx, qy = oy - cy, qz = oz - cz;
  const F b = qx * dx + qy * dy + qz * dz, c = qx * qx + qy * qy + qz * qz - radius * radius;
  hull = hull && height > min_height && rise > min_rise && c < 0.0f && tfar > 0.0f;
  const F root = simd::stdx::sqrt(select(hull, b * b - c, 1.0f));
  // t² + 2bt + c = 0's positive root, without cancellation.
  F t = select(b > 0.0f, -c / (b + root), root - b);
  t = select(t < tfar, t, tfar);
  const F ex = qx + t * dx, ey = qy + t * dy, ez = qz + t * dz;
  return select(hull && ex * ex + ey * ey + ez * ez <= reach2, t, 0.0f);
}

}  // namespace lumen
