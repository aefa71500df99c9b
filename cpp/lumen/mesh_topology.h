// Whether a mesh bounds a solid: the condition under which its back faces can never be seen from
// outside it, so that the rasteriser may drop them (back-face culling that keeps the image).
//
// A closed surface whose every edge is shared by exactly two triangles that run along it in
// opposite directions (an oriented 2-manifold without boundary) and whose every connected piece
// encloses a positive volume (its normals point out) is entered before it is left: a ray from a
// point outside the solid meets a front face before any back face of that piece. (Solid
// modelling's closed, consistently oriented boundary; e.g. Mäntylä, "An Introduction to Solid
// Modeling", 1988; the signed volume ⅙ Σ p_a · (p_b × p_c) as in Zhang & Chen, "Efficient
// feature extraction for 2D/3D objects in mesh representation", ICIP 2001.)
// Vertices at the same place are the same vertex (positions within 1e-6 of the mesh's extent,
// as a UV sphere's seam and poles give); triangles that this welding makes degenerate are left
// out. Not detected: a piece that passes through itself inside out (its winding number turns
// negative somewhere): such a mesh is not the boundary of a solid.
#pragma once
#include "mesh.h"

namespace lumen {

bool encloses_volume(const Mesh& m);

}  // namespace lumen
