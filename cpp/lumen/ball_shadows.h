// Shadow rays decided by the objects' balls (own_ball.h's OwnBall::bound and inner) before the
// main BVH is asked: a segment that meets no object's bounding sphere meets none of the BVH's
// triangles (every one lies in its object's sphere); one that enters the inner ball of a convex
// solid from outside its bounding sphere must cross the solid's closed surface, and is occluded.
// Only the rest is traced through the main BVH; the planar occluders' BVH is asked as before.
// Exact: a sphere and a segment are tested with the float rounding of the test added to the
// bounding spheres and taken off the inner balls.
//
// The candidates are found once for the rays of a call: the objects whose bounding sphere comes
// within reach of the segments from the box of the rays' starts to the light (a capsule about the
// segment from the box's centre, as wide as half its diagonal; toward a directional light, a
// half-infinite one). (Bounding spheres for shadow rays: Haines & Greenberg, "The Light Buffer",
// IEEE CG&A 6(9), 1986; an inner sphere as a certain occluder, the inner sphere trees of
// Weller & Zachmann, "Inner Sphere Trees for Proximity and Penetration Queries", RSS 2009.)
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "own_ball.h"
#include "shadow_rays.h"

namespace lumen {

struct BallDecisions {
  size_t occluded = 0;  // rays found occluded (their tfar set to -inf)
  size_t clear = 0;     // rays that meet nothing in the main BVH (ShadowRayBatch::clear_of_main)
};

// The first `count` rays of `rays`, toward the point light at `light` (or in its direction, for
// a directional light), against the balls of the `objects` objects. `candidates`: scratch.
BallDecisions decide_by_balls(const OwnBall* balls, size_t objects, vec3 light, bool directional,
                              ShadowRayBatch& rays, size_t count, std::vector<uint32_t>& candidates);

}  // namespace lumen
