// The shading stage: each visible sample of a tile's visibility buffer is shaded exactly once.
//   Lo = emission + Ia·ka + Σ_lights visible · f(L, V)·max(0, N·L) · E⊥        (SPEC.md)
// in view space. Where the reflection model is evaluated depends on the shading mode:
//   flat     once per face: at its centroid, with the face normal;
//   gouraud  at the vertices (vertex_lighting), interpolated across the face;
//   phong    at the sample, with the interpolated normal.
// Visibility (shadow rays) is always decided at the sample, so shadow outlines are exact in
// every mode. Rays are gathered per tile and light and traced in coherent packets.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <vector>

#include "batched_lighting.h"
#include "own_ball.h"
#include "rasterizer.h"
#include "scene.h"
#include "shadow_rays.h"
#include "surface_reconstruction.h"
#include "vertex_stage.h"

namespace lumen {

struct FrameShading {
  const Scene* scene;
  const ViewGeometry* geometry;
  const RasterSetup* raster;
  std::vector<ViewLight> lights;
  std::vector<ShadingMode> object_shading;  // per scene object
  std::vector<uint32_t> object_material;    // per scene object
  // Per material: its "tangent" direction in view space (anisotropic models), and, for the
  // materials evaluated per wavelength, their parameters at each bin of `spectral`.
  std::vector<std::optional<vec3>> material_tangent;
  SpectralSampling spectral;
  std::vector<SpectralMaterial> spectral_material;  // empty entry: evaluated in RGB
  // For Gouraud objects: [(vertex * lights + l) * 2 + side], each light's unshadowed
  // contribution at each vertex, lit with the vertex normal n (side 0) and with -n (side 1);
  // a face picks, per vertex, the side that agrees with its visible side.
  std::vector<rgb> vertex_lighting;
  std::vector<std::optional<BatchModel>> material_batch;  // per material: its batch, if any
  std::vector<float> material_exponent;                   // per material: specular_exponent()
  std::vector<rgb> material_base;  // per material: its emission and ambient term at its own kd
  bool textured_batch = false;     // a textured material takes a batch (its kd varies by sample)
  const ShadowRayTracer* tracer = nullptr;  // null: no shadows at all
  // With the tracer: per object, its balls (own_ball.h: the shadow rays of its hull faces start
  // past its own ball; ball_shadows.h: its bounding and inner spheres decide rays before Embree)
  // and what its faces' planes are found from, and per triangle, whether it is a hull face of an
  // object with an own ball.
  const OwnBall* own_balls = nullptr;
  const OwnBallObject* own_ball_objects = nullptr;
  const uint8_t* hull_face = nullptr;
  bool batch_shadows = false;  // a tracer, and a batchable light casting shadows
  std::vector<uint32_t> light_group;        // per light: the tracer group its rays pass through
  // Per light, under quality "auto": the pilot that adaptive sampling starts with (error_budget.h),
  // and the frame's mean of the pilots' squared luminance, measured by a pilot pass (0: unknown).
  std::vector<std::optional<ViewLight>> pilot_light;
  std::vector<double> pilot_mean_square;
  bool pilot_pass = false;  // only the pilots, to measure pilot_mean_square (nothing else is lit)
  // Under quality "auto", the probe of a one-sample frame (renderer.cpp): each light's
  // contribution, squared and summed over the tile's samples and channels, into
  // ShadingScratch::light_square_sum.
  bool measure_lights = false;
  // Called between a tile's samples and batches (at least every few ms of shading): it reports
  // progress on the caller's thread and throws to stop the render (renderer.cpp). May be null.
  const std::function<void()>* poll = nullptr;
};

// Fills the per-material parts of `f` (tangents, spectral parameters) for this frame.
void prepare_materials(FrameShading& f, const mat4& view_from_world);
// Per-vertex lighting of the Gouraud-shaded objects (unshadowed, per light).
void compute_vertex_lighting(FrameShading& f, int threads);

// f·max(0, N·L)·E⊥ for material m at one point, in RGB or per wavelength when m is spectral;
// all of it, or only its diffuse or specular lobe.
enum class Lobe { all, diffuse, specular };
// kd, ks: the colours at this point (textured materials), else the material's own.
rgb reflected(const FrameShading& f, uint32_t m, const Directions& d, rgb E_perp, Lobe lobe = Lobe::all,
              const rgb* kd = nullptr, const rgb* ks = nullptr);

// A Gouraud-shaded sample's lighting from one light, and the weights of that light's samples
// that were seen / all of them.
struct GouraudShare {
  uint32_t sample;
  rgb lighting;
  float visible, total;
};
// A sample's pilot of an adaptively sampled area light: what its points reached, and the sums of
// their luminance and its square, for the standard error of their mean.
struct PilotSample {
  SurfaceSample surface;
  uint32_t owner;  // where its radiance adds up (shading.cpp)
  ShadingMode mode;
  int points = 0, rays = 0, seen = 0;  // points; those that reflect light (a ray each); rays not occluded
  rgb reached{0.0f}, specular{0.0f};   // Σ f·cos·E⊥ of the points seen; Σ of the specular lobe of all rays
  double sum_y = 0.0, sum_y2 = 0.0, specular_y = 0.0, specular_y2 = 0.0;
  bool whole = false;   // seen whole by a polygonal light: the diffuse part is taken in closed form
  bool refine = false;  // takes the light's own points after all
  static double luminance(rgb c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }
  void add(rgb c) {
    reached += c;
    const double y = luminance(c);
    sum_y += y, sum_y2 += y * y, ++seen;
  }
  void add_specular(rgb c) {
    specular += c;
    const double y = luminance(c);
    specular_y += y, specular_y2 += y * y;
  }
  // A point carries 1/points of the light (its area's share): the estimate is the sum of its
  // points' luminances y, and one point alone would give points·y.
  double estimate() const { return sum_y; }
  // The variance of a one-point estimate, points²·s²(y) (all of it, diffuse and specular).
  double point_variance() const { return sample_variance(sum_y, sum_y2) * double(points) * double(points); }
  double sample_variance(double s, double s2) const {
    const double m = s / std::max(points, 1);
    return points > 1 ? std::max(0.0, (s2 - double(points) * m * m) / double(points - 1)) : 0.0;
  }
  // The squared standard error of the estimate (of the specular lobe alone when the diffuse part
  // is exact), the points taken as independent: an upper bound for stratified ones.
  double variance_of_mean() const {
    return whole ? sample_variance(specular_y, specular_y2) * double(points) : point_variance() / std::max(points, 1);
  }
};

struct ShadingScratch {
  std::vector<GouraudShare> gouraud;
  std::vector<SurfaceSample> surfaces;
  size_t surface_count = 0;  // this tile's, surfaces[0, surface_count)
  std::vector<PilotSample> pilots;
  std::vector<uint32_t> pilot_order;
  std::vector<double> pilot_square_sum, pilot_variance_sum, pilot_count;  // per light, over a pilot pass's tiles
  std::vector<double> light_square_sum;  // per light, over the tiles (FrameShading::measure_lights)
  std::vector<float> radiance_before;    // (the samples' radiance before a light, to measure it)
  std::vector<ShadowRay> rays;
  ShadowRayBatch batch_rays;  // a batch's shadow rays
  std::vector<uint32_t> ray_owner;
  std::vector<rgb> ray_contribution;
  std::vector<uint8_t> visible;
  std::vector<rgb> radiance;
  ReconstructionScratch reconstruction;
  SampleBatch batches[3];  // one per BatchModel
  LightsInReconstruction lit_in_reconstruction;
  int64_t shadow_ns = 0;  // time spent inside the ray tracer, accumulated
  size_t rays_past_own_ball = 0;  // of the rays traced, those that started past their own ball
  size_t rays_decided_by_balls = 0;  // and those that the objects' balls decided (ball_shadows.h)
  std::vector<uint32_t> ball_candidates;
  std::vector<ShadowRay>* recorded = nullptr;  // if set: every shadow ray traced is appended
  ShadingScratch();
  ~ShadingScratch();
  size_t bytes() const;  // the memory its buffers hold
};

// Shades the tile and writes its pixels (the mean of their samples) into `image` (H x W x 3).
// Returns the number of shadow rays traced.
size_t shade_tile(const FrameShading& f, const TileVisibility& vis, ShadingScratch& scratch,
                  float* image, int image_width);

}  // namespace lumen
