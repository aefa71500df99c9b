// Hull faces: the faces of a mesh that lie on its convex hull, facing out (every face of a convex
// solid: a sphere, a box). A shadow ray that leaves such a face from in front of its plane,
// away from it, can never meet the mesh again (own_ball.h uses this to start it farther on).
//
// Face F (p0, p1, p2, unit normal n along (p1 - p0) × (p2 - p0)) is a hull face when the mesh's
// support function in direction n, h(n) = max over its vertices v of n·v, is at most
// n·p0 + tolerance: the whole mesh (the convex hull of its vertices) lies behind F's plane, or
// within the tolerance of it. A point more than the tolerance in front of the plane, moving
// along d with d·n > 0, stays so. (Support functions: Schneider, "Convex Bodies: The
// Brunn-Minkowski Theory", 2nd ed., 2014, §1.7.) The tolerance covers the rounding of the float
// vertices, which leaves the four corners of a flat quad a few ULPs off each other's planes.
//
// h(n) is bounded through a tree over the vertices (each node's box, and its extent along its
// direction from the mesh's centre): for a convex mesh only the nodes near F are opened.
#pragma once
#include <cstdint>
#include <vector>

#include "types.h"

namespace lumen {

struct HullFaces {
  std::vector<uint8_t> of_triangle;  // 1 where the triangle is a hull face; empty: none is
  double tolerance = 0.0;            // in the mesh's units: 2^-20 of its largest coordinate
};

// On `threads` threads (0: all cores).
HullFaces find_hull_faces(const std::vector<vec3>& positions, const std::vector<uvec3>& triangles, int threads = 0);

}  // namespace lumen
