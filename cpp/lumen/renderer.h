// The whole frame, one way through:
//   scene → vertex stage → clipping & set-up → binning → per tile { rasterise to a visibility
//   buffer → shade each visible sample once (shadow rays in packets) → resolve } → image.
// Tiles run in parallel; every tile's result depends only on the scene and the seed, so the
// image is the same bit for bit whatever the number of threads.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pixel_buffer.h"
#include "scene.h"

namespace lumen {

struct Image {
  int width = 0, height = 0;
  PixelBuffer pixels;  // linear RGB, row 0 at the top: [(y * width + x) * 3 + c]
};

struct RenderStats {
  double ms_total = 0, ms_vertex = 0, ms_setup = 0, ms_bvh = 0, ms_tiles = 0;
  double ms_budget = 0;  // quality "auto": its measuring passes (part of ms_total)
  double thread_ms_raster = 0, thread_ms_shade = 0;  // summed over threads
  double thread_ms_shadow_rays = 0;                  // part of shade: the shadow rays (balls and Embree)
  size_t triangles = 0, raster_triangles = 0, samples = 0, shadow_rays = 0;
  int threads = 0;
  bool bvh_built = false;  // false: no shadows, or the BVH of the last frame served again
  bool bvh_refined = false;  // the BVH served again, rebuilt first for faster rays (renderer.cpp)
  std::string bvh_quality;  // the BVH traced: "low" or "medium" (shadow_rays.h), "" without one
  size_t planar_occluders = 0;  // objects the rays pass through only where they may meet them
  size_t own_balls = 0;           // objects whose hull faces' rays start past their own ball
  size_t rays_past_own_ball = 0;  // shadow rays that did (own_ball.h)
  size_t rays_decided_by_balls = 0;  // shadow rays the objects' balls decided, not Embree (ball_shadows.h)
  // quality "auto", false: its passes' view-space geometry (same camera and objects) / set-up and
  // bins (the same size and tiles, too) served again
  bool geometry_built = false, setup_built = false;
  std::vector<std::string> choices;  // quality "auto": what each material, light and object took
  // The memory the render keeps for the next frame [bytes], as its buffers' capacities: the
  // scene's meshes; the frame's view-space geometry (and tessellated spheres); its set-up and
  // bins; the BVH (Embree's, as its memory monitor counts it, its copy of the triangles, the
  // objects' balls and hull faces); the tiles' buffers, one set per thread; the image. (Once
  // freed, a frame's image may be kept for the next frame of its size: pixel_buffer.h.)
  size_t bytes_scene = 0, bytes_geometry = 0, bytes_setup = 0, bytes_bvh = 0, bytes_tiles = 0, bytes_image = 0;
};

// Called from the rendering thread every ~50 ms with the fraction of tiles done; return false
// to cancel the render (RenderCancelled is thrown). May be empty.
using ProgressFn = std::function<bool(double fraction)>;

Image render(const Scene& scene, RenderStats* stats = nullptr, const ProgressFn& progress = {});

// Embree's own rate on a frame's shadow rays, for the bench to compare the render's with: the
// frame is rendered once, recording every shadow ray it traces, then those rays alone are traced
// again through the same BVH and ShadowRayTracer::trace (rtcOccluded16 on 16 consecutive rays,
// the frame's 4x4-pixel blocks), in the order traced, shared out in equal runs among the
// render's threads, `repeats` times.
struct ShadowRayRate {
  size_t rays = 0;
  double seconds = 0;  // the fastest repeat, wall clock
  int threads = 0;
};
ShadowRayRate replay_shadow_rays(const Scene& scene, int repeats);

// Gives the scene its render cache now (render() does it otherwise), so that copies made of it
// for one render (with other settings) share the buffers and the BVH.
std::shared_ptr<RenderCache> share_render_cache(const Scene& scene);

}  // namespace lumen
