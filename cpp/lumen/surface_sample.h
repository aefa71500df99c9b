// The surface at one visible sample, as the shading stage sees it (surface_reconstruction.h
// rebuilds it from the visibility buffer). View space throughout.
#pragma once
#include "types.h"

namespace lumen {

struct SurfaceSample {
  uint32_t sample;     // index into the tile's visibility buffer
  uint32_t triangle;   // index into ViewGeometry::triangles
  uint32_t material;
  vec3 b;              // perspective-correct barycentrics in that triangle
  vec3 p, n, ng, V;    // position, shading normal, geometric normal (both on the eye's side), toward eye
  vec3 t;              // interpolated tangent (anisotropic materials only), not yet orthogonal
  rgb kd, ks;          // the material's colours here (textures looked up)
  bool black;          // the back of a one-sided surface
  bool batched;        // lit by the batchable lights in a SampleBatch (batched_lighting.h)
};

}  // namespace lumen
