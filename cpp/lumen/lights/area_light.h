// Area lights (SPEC.md, "Radiometric meaning"): a surface of emitted radiance Le, modelled as the
// lecture's set of point lights spread over it. With N samples x_k on a light of area A, sample k
// gives a point p the irradiance at normal incidence
//   E⊥_k = Le · max(0, cosθ_light) · A / (N · d_k²),   d_k = |x_k - p|,
// so that Σ_k f · cosθ_surface · E⊥_k · V_k converges to the direct light as N grows.
// The shapes, before the light's transform, are the objects' ones: the rectangle [-1,1]² and the
// unit disk in the xy plane emitting toward +z, the unit sphere, and the tube: the lateral
// surface of the cylinder of radius 1 around the segment (-1,0,0)-(1,0,0). Samples are
// stratified in the shape's (u, v) parameters (Kensler's multi-jittered pattern; a frame draws
// kPatternSets differently shuffled sets once, and each shading sample uses the one its hash
// picks), through area-preserving maps, so each carries A/N; any affine transform is allowed, its
// area change is taken per sample from its cofactor matrix. (A single set moved by a random
// toroidal shift per sample is cheaper still, but its strata no longer line up with the shape's
// edges: measured 2-3x the error for the same samples.)
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "../mesh.h"
#include "../types.h"
#include "polygon_irradiance.h"

namespace lumen {

struct AreaLight {
  enum class Shape { rectangle, disk, sphere, tube };
  enum class Method { automatic, sampled, exact };
  Shape shape = Shape::rectangle;
  mat4 world_from_light{1.0f};
  rgb radiance{1.0f};      // Le [W/(m²·sr)]
  bool two_sided = false;  // emits from both faces (planar shapes) / inward too
  int samples = 16;
  Method method = Method::automatic;  // exact: Lambert's closed form for the diffuse part

  // The light's transform in the frame where it is sampled (view space at render time).
  mat4 frame_from_light{1.0f};
  mat3 normal_matrix{1.0f};  // inverse transpose of frame_from_light's 3x3 part
  float det = 1.0f;          // |det| of that 3x3 part

  static constexpr int kPatternSets = 1024;  // fewer sets correlate the errors of many pixels
  // The frame's point sets: `sets` sets of `samples` points in [0,1)², drawn from `seed` (kept
  // between frames by the renderer: 1024 sets of 256 points took 6 ms a frame to draw).
  struct Pattern {
    uint64_t seed = 0;
    int samples = 0, sets = 0;
    std::vector<vec2> points;
  };
  std::shared_ptr<const Pattern> pattern;

  // Planar shapes: the outline (polygon() at kMaxIrradiancePolygon segments for a disk) and the
  // emitting side's normal in the sampling frame, kept by set_frame for the closed form.
  std::vector<vec3> outline;
  vec3 emitter_normal{0.0f, 0.0f, 1.0f};

  void set_frame(const mat4& frame_from_world);
  // Draws `sets` point sets of `samples` points; a sample takes one by its hash. None for very
  // many samples (over 1024): their points are computed on the fly.
  static std::shared_ptr<const Pattern> draw_pattern(uint64_t seed, int samples, int sets = kPatternSets);
  // Area of the untransformed shape.
  float model_area() const;
  // Sample k of `samples`, for a shading sample's 32-bit hash: position, unit normal (emitting
  // side) and the area it stands for (A/N for uniform transforms).
  struct Point {
    vec3 position, normal;
    float area;
  };
  Point sample(int k, uint32_t pattern) const;
  bool is_planar() const { return shape == Shape::rectangle || shape == Shape::disk; }
  // The shape's outline as a polygon in the sampling frame (rectangle: 4 corners; disk: a
  // `segments`-gon), counter-clockwise seen from the emitting side.
  int polygon(vec3* out, int segments) const;
};

// The light's visible surface (emits, seen by the camera) as a mesh in light space.
Mesh make_area_light_mesh(AreaLight::Shape shape, int segments);

}  // namespace lumen
