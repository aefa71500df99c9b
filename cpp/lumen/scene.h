// The scene as the renderer sees it, after loading and validation (scene_loader.h builds it from
// JSON). Meshes stay in their model space; each object carries its world_from_model transform,
// applied by the vertex stage.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "fog.h"
#include "light.h"
#include "material.h"
#include "mesh.h"
#include "tone_map.h"
#include "types.h"

namespace lumen {

struct RenderCache;  // renderer.cpp

struct Camera {
  vec3 eye{0.0f, 0.0f, 5.0f}, target{0.0f}, up{0.0f, 1.0f, 0.0f};
  float fov_deg = 40.0f;   // full field of view along fov_axis
  bool fov_axis_x = false; // "fov_axis": "x" | "y"
  float near = 0.01f, far = 1000.0f;
};

enum class ShadingMode { flat, gouraud, phong };

struct RenderSettings {
  int width = 512, height = 512;
  ShadingMode shading = ShadingMode::phong;
  bool shadows = true;
  int spp = 1;             // samples per pixel, stratified; box filter over the pixel
  uint64_t seed = 0;       // decorrelates the sample patterns; same seed, same image
  int threads = 0;         // 0: all cores
  bool ray_packets = true; // shadow rays in packets of 16 (false: one by one, to compare)
  int area_samples = 0;    // samples of every area light; 0: each light's own "samples"
  int spectral = 0;        // wavelength bins for every material; 0: RGB, except materials that
                           // depend on the wavelength (they use kDefaultSpectralBins)
  float tessellation_px = 0.5f;  // spheres: the facets' largest distance from the true outline
  // quality "auto": each light, object and material takes the cheapest method that keeps the
  // image within target_error (relative RMSE against the converged image); error_budget.h.
  bool automatic_quality = false;
  float target_error = 0.01f;
  // The budget's aliasing passes: every sample sees the same points of an area light (their
  // noise would read as aliasing). Not a scene setting.
  bool one_light_pattern = false;
  // The same passes, at a quarter of the resolution: a pixel's samples spread over this share of
  // it about its centre, per axis (renderer.cpp's aliasing_pass). Not a scene setting.
  vec2 sample_footprint{1.0f};
  // The same passes' tiles, in pixels (0: rasterizer.h's frame_tile_px()): smaller, so that a pass of a
  // few tiles is shared by the threads. Not a scene setting.
  int tile_px = 0;
};

// An analytic sphere, tessellated at render time from its size on screen (primitives.h).
struct SphereShape {
  vec3 center{0.0f};
  float radius = 1.0f;
};

struct Object {
  std::string where;                 // JSON path, for messages: "objects[2]"
  std::shared_ptr<const Mesh> mesh;  // null for a sphere
  SphereShape sphere;
  mat4 world_from_model{1.0f};
  int material = 0;
  bool two_sided = true;             // false: the back side is shaded black (as Mitsuba)
  int emitter_light = -1;            // the area light this object is the surface of, or -1
  std::optional<ShadingMode> shading;  // this object's own shading mode, else render.shading
  std::optional<float> tessellation_px;  // a sphere's own, set by the error budget, else render's
};

struct Scene {
  std::string source;  // file name or "<dict>", for messages
  Camera camera;
  RenderSettings render;
  ToneMapping tone_mapping;  // "image": exposure, tonemap; how a PNG shows the linear image
  rgb ambient{0.0f};   // the lecture's Ia
  Fog fog;
  std::vector<Material> materials;
  std::vector<Object> objects;
  std::vector<Light> lights;
  std::vector<std::string> warnings;  // unknown keys and the like: reported, not fatal
  // What this scene's renders keep from frame to frame (renderer.cpp): buffers, and the shadow
  // BVH while the geometry seen from the camera stays the same. Shared by copies of the scene.
  mutable std::shared_ptr<RenderCache> cache;
};

}  // namespace lumen
