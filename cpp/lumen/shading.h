// The shading stage: each visible sample of a tile's visibility buffer is shaded exactly once.
//   Lo = emission + Ia·ka + Σ_lights visible · f(L, V)·max(0, N·L) · E⊥        (SPEC.md)
// in view space. Where the reflection model is evaluated depends on the shading mode:
//   flat     once per face: at its centroid, with the face normal;
//   gouraud  at the vertices (vertex_lighting), interpolated across the face;
//   phong    at the sample, with the interpolated normal.
// Visibility (shadow rays) is always decided at the sample, so shadow outlines are exact in
// every mode. Rays are gathered per tile and light and traced in coherent packets.
#pragma once
#include <optional>
#include <vector>

#include "batched_lighting.h"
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
  const ShadowRayTracer* tracer = nullptr;  // null: no shadows at all
  std::vector<uint32_t> light_group;        // per light: the tracer group its rays pass through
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
struct ShadingScratch {
  std::vector<GouraudShare> gouraud;
  std::vector<SurfaceSample> surfaces;
  std::vector<ShadowRay> rays;
  ShadowRayBatch batch_rays;  // a batch's shadow rays
  std::vector<uint32_t> ray_owner;
  std::vector<rgb> ray_contribution;
  std::vector<uint8_t> visible;
  std::vector<rgb> radiance;
  ReconstructionScratch reconstruction;
  SampleBatch batches[3];  // one per BatchModel
  int64_t shadow_ns = 0;  // time spent inside the ray tracer, accumulated
  std::vector<ShadowRay>* recorded = nullptr;  // if set: every shadow ray traced is appended
  ShadingScratch();
  ~ShadingScratch();
};

// Shades the tile and writes its pixels (the mean of their samples) into `image` (H x W x 3).
// Returns the number of shadow rays traced.
size_t shade_tile(const FrameShading& f, const TileVisibility& vis, ShadingScratch& scratch,
                  float* image, int image_width);

}  // namespace lumen
