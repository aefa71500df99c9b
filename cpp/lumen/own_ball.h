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

#include "mesh.h"
#include "simd.h"
#include "types.h"

namespace lumen {

struct OwnBall {
  float cx = 0.0f, cy = 0.0f, cz = 0.0f;  // the centre of the object's box
  float radius = 0.0f;     // (0: none) the ball an exit is computed on, short of the free one
  float reach2 = 0.0f;     // the square of the farthest an exit point may lie from the centre
  float clearance = 0.0f;  // how far its vertices may lie in front of a hull face's plane
  // Of every object in the BVH (ball_shadows.h): a sphere about the centre that holds its
  // triangles (< 0: not in the BVH), and one inside its solid where it is convex (0: none).
  float bound = -1.0f, inner = 0.0f;
};

// The balls of the objects of the triangles [first[o], first[o + 1]) of `positions`: for each
// object in the BVH (in_bvh[o]), its centre and bounding sphere, and with hull faces, its own
// ball, free of every other object in the BVH (no inner balls: inner_radius()). clearance[o]
// (< 0: no hull faces): how far in front of a hull face's plane its view-space vertices may lie
// (the faces' tolerance and the vertex stage's rounding).
std::vector<OwnBall> own_balls(const std::vector<vec3>& positions, const std::vector<uvec3>& triangles,
                               const std::vector<size_t>& first, const std::vector<float>& clearance,
                               const std::vector<uint8_t>& in_bvh);

// A hull face's plane in view space, n·x = offset, n its unit normal out of the object: the
// exact image of its model-space plane (in double, from the model's vertices), which the
// object's view-space vertices lie behind within the clearance (the plane of the float
// view-space vertices would be tilted by their rounding, the more the thinner the face).
struct FacePlane {
  float nx, ny, nz, offset;
};
// What an object's faces' planes are found from: its mesh, whose triangle i is the frame's
// first_triangle + i, and its transform to view space with the normals' matrix A^-T of its
// linear part A.
struct OwnBallObject {
  const Mesh* mesh = nullptr;
  size_t first_triangle = 0;
  dmat4 view_from_model{1.0};
  dmat3 normal_from_model{1.0};
};
// The plane of the frame's triangle `triangle` of object `o`.
FacePlane view_face_plane(const OwnBallObject& o, size_t triangle);
// The radius of a ball about the centre of a convex object's box (every face a hull face) that
// lies inside its solid: as far as the nearest face's plane, less the clearance and the rounding
// of ball_shadows.h's tests (0: none).
float inner_radius(const OwnBallObject& o, const OwnBall& ball);

// Where shadow rays in SIMD lanes (simd.h) start being traced: past their own ball where they
// leave a hull face of its object (`hull`) in front of its plane and away from it, else 0. o, d:
// the ray (d a unit vector), tfar its end (< 0: not traced); n, offset: the face's plane
// (FacePlane); c, radius, reach2, clearance: the object's ball.
template <class F>
LUMEN_KERNEL F tnear_past_own_ball(const F& ox, const F& oy, const F& oz, const F& dx, const F& dy, const F& dz,
                                   const F& tfar, const F& nx, const F& ny, const F& nz, const F& offset,
                                   const F& cx, const F& cy, const F& cz, const F& radius, const F& reach2,
                                   const F& clearance, typename F::mask_type hull) {
  using simd::select;
  using simd::stdx::abs;
  constexpr float kRounding = 1.0f / (1 << 20);  // (of n·o - offset and of n·d, in float)
  const F height = nx * ox + ny * oy + nz * oz - offset;
  const F rise = dx * nx + dy * ny + dz * nz;
  const F qx = ox - cx, qy = oy - cy, qz = oz - cz;
  const F b = qx * dx + qy * dy + qz * dz, c = qx * qx + qy * qy + qz * qz - radius * radius;
  hull = hull && height > clearance + kRounding * (abs(ox) + abs(oy) + abs(oz) + abs(offset)) && rise > kRounding &&
         c < 0.0f && tfar > 0.0f;
  const F root = simd::stdx::sqrt(select(hull, b * b - c, 1.0f));
  // t² + 2bt + c = 0's positive root, without cancellation.
  F t = select(b > 0.0f, -c / (b + root), root - b);
  t = select(t < tfar, t, tfar);
  const F ex = qx + t * dx, ey = qy + t * dy, ez = qz + t * dz;
  return select(hull && ex * ex + ey * ey + ez * ez <= reach2, t, 0.0f);
}

}  // namespace lumen
