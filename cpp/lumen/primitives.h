// The analytic primitives of the scene format, as meshes in their model space:
//   rectangle: the square [-1,1]² in the xy plane, normal +z;  box: the cube [-1,1]³;
//   sphere: the unit UV sphere (y is the polar axis), with `segments` around and segments/2 rings.
#pragma once
#include "mesh.h"

namespace lumen {
Mesh make_rectangle();
Mesh make_box();
Mesh make_uv_sphere(int segments);

// The tessellation rule for spheres: with N segments the facets lie within
// ρ·(1 - cos²(π/N)) pixels of the true outline (the worst point is a quad's centre), for a sphere
// whose outline has radius ρ pixels. N is the smallest even count with that error ≤ t pixels
// (render.tessellation_px, 0.5 by default), clamped to [16, 1024]:  N = ⌈π / acos(sqrt(1 - t/ρ))⌉.
int sphere_segments(float radius_px, float tolerance_px = 0.5f);
}  // namespace lumen
