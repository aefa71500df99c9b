#include "renderer.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "camera.h"
#include "errors.h"
#include "parallel.h"
#include "rasterizer.h"
#include "shading.h"
#include "shadow_rays.h"
#include "vertex_stage.h"

namespace lumen {

// What a scene's renders keep from frame to frame: every buffer a frame fills (so that a frame
// allocates only where it has more to hold than the last), the sphere tessellations, and the
// shadow BVH with the view-space geometry it was built over, reused while that is unchanged
// (same camera, objects, transforms and tessellations: re-renders with other lights,
// materials, samples or shading modes build no BVH).
struct RenderCache {
  std::mutex busy;  // one render at a time uses it; a concurrent render makes its own
  TessellationCache tessellation;
  ViewGeometry geometry;
  RasterSetup raster;
  std::vector<TileVisibility> visibility;              // per worker
  std::vector<std::unique_ptr<ShadingScratch>> scratch;  // per worker
  struct BvhSource {
    mat4 view_from_world{0.0f};
    std::vector<FrameObject> objects;
    std::vector<std::shared_ptr<const Mesh>> meshes;  // kept alive: the objects point into them
    std::vector<TriangleGroup> groups;
    bool operator==(const BvhSource& o) const {
      return view_from_world == o.view_from_world && objects == o.objects && meshes == o.meshes &&
             groups == o.groups;
    }
  } bvh_source;
  std::vector<vec3> bvh_positions;  // the BVH's own copy of the vertices and triangles
  std::vector<uvec3> bvh_triangles;
  std::unique_ptr<ShadowRayTracer> tracer;
};

std::shared_ptr<RenderCache> share_render_cache(const Scene& scene) {
  static std::mutex creating;
  std::lock_guard<std::mutex> guard(creating);
  if (!scene.cache) scene.cache = std::make_shared<RenderCache>();
  return scene.cache;
}

// The scene's cache, or, while another render of the same scene holds it, a new one.
static std::shared_ptr<RenderCache> acquire_cache(const Scene& scene, std::unique_lock<std::mutex>& lock) {
  std::shared_ptr<RenderCache> cache = share_render_cache(scene);
  lock = std::unique_lock<std::mutex>(cache->busy, std::try_to_lock);
  return lock.owns_lock() ? cache : std::make_shared<RenderCache>();
}

using Clock = std::chrono::steady_clock;
static double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// render(); with `recorded`, each worker appends the shadow rays it traces to its own list.
static Image render_frame(const Scene& scene, RenderStats* stats_out, const ProgressFn& progress,
                          std::vector<std::vector<ShadowRay>>* recorded) {
  const RenderSettings& rs = scene.render;
  RenderStats stats;
  const auto t_start = Clock::now();
  const int threads = resolve_thread_count(rs.threads);
  stats.threads = threads;
  std::unique_lock<std::mutex> cache_lock;
  const std::shared_ptr<RenderCache> cache = acquire_cache(scene, cache_lock);

  // Vertex stage.
  auto t0 = Clock::now();
  FrameTransforms xf{view_from_world(scene.camera), clip_from_view(scene.camera, rs.width, rs.height),
                     focal_length_px(scene.camera, rs.width, rs.height)};
  std::vector<FrameObject> objects = frame_objects(scene, xf, cache->tessellation);
  ViewGeometry& geometry = cache->geometry;
  run_vertex_stage(objects, xf, threads, geometry);
  stats.triangles = geometry.triangles.size();
  stats.ms_vertex = ms_since(t0);

  // Clipping, set-up and binning.
  t0 = Clock::now();
  RasterSetup& raster = cache->raster;
  raster.build(geometry, rs.width, rs.height, threads);
  stats.raster_triangles = raster.triangle_count();
  stats.ms_setup = ms_since(t0);

  // Lights in view space; per-vertex lighting for Gouraud objects; the BVH if any light casts.
  FrameShading shading;
  shading.scene = &scene;
  shading.geometry = &geometry;
  shading.raster = &raster;
  bool any_shadows = false;
  for (const Light& l : scene.lights) {
    shading.lights.push_back(to_view(l, xf.view_from_world));
    if (auto* a = std::get_if<AreaLight>(&shading.lights.back().model)) {
      if (rs.area_samples > 0) a->samples = rs.area_samples;
      a->prepare_pattern(rs.seed + shading.lights.size());
    }
    any_shadows = any_shadows || l.casts_shadows;
  }
  for (const Object& o : scene.objects) shading.object_shading.push_back(o.shading.value_or(rs.shading));
  prepare_materials(shading, xf.view_from_world);
  compute_vertex_lighting(shading, threads);
  t0 = Clock::now();
  if (rs.shadows && any_shadows && !geometry.triangles.empty()) {
    // Each area light's own surface is a group that its own shadow rays pass through.
    std::vector<TriangleGroup> groups;
    shading.light_group.assign(scene.lights.size(), 0u);
    for (size_t o = 0; o < scene.objects.size(); ++o) {
      if (scene.objects[o].emitter_light < 0) continue;
      size_t first = geometry.object_first_triangle[o], end = geometry.object_first_triangle[o + 1];
      groups.push_back({first, end - first});
      shading.light_group[size_t(scene.objects[o].emitter_light)] = uint32_t(groups.size());
    }
    RenderCache::BvhSource source{xf.view_from_world, objects, {}, groups};
    for (const Object& o : scene.objects) source.meshes.push_back(o.mesh);
    if (!cache->tracer || !(cache->bvh_source == source)) {
      cache->tracer.reset();
      cache->bvh_positions = geometry.position;
      cache->bvh_triangles = geometry.triangles;
      cache->tracer = std::make_unique<ShadowRayTracer>(cache->bvh_positions.data(), geometry.vertex_count(),
                                                        cache->bvh_triangles.data(), cache->bvh_triangles.size(),
                                                        groups);
      cache->bvh_source = std::move(source);
      stats.bvh_built = true;
    }
    shading.tracer = cache->tracer.get();
  }
  stats.ms_bvh = ms_since(t0);

  // Tiles: rasterise, shade, resolve. Workers on their own threads; this thread reports progress.
  t0 = Clock::now();
  Image image;
  image.width = rs.width;
  image.height = rs.height;
  image.pixels.assign(size_t(rs.width) * size_t(rs.height) * 3, 0.0f);
  const size_t tiles = raster.tile_count();
  std::atomic<size_t> next{0}, done{0}, rays{0};
  std::atomic<bool> stop{false};
  std::atomic<int64_t> raster_ns{0}, shade_ns{0}, shadow_ns{0};
  std::exception_ptr error;
  std::mutex mutex;
  std::condition_variable finished;
  int running = threads;
  cache->visibility.resize(size_t(threads));
  if (recorded) recorded->assign(size_t(threads), {});
  while (cache->scratch.size() < size_t(threads)) cache->scratch.push_back(std::make_unique<ShadingScratch>());
  auto worker = [&](int index) {
    TileVisibility& vis = cache->visibility[size_t(index)];
    ShadingScratch& scratch = *cache->scratch[size_t(index)];
    scratch.shadow_ns = 0;
    scratch.recorded = recorded ? &(*recorded)[size_t(index)] : nullptr;
    try {
      for (size_t t; !stop && (t = next.fetch_add(1)) < tiles;) {
        auto a = Clock::now();
        rasterize_tile(raster, t, rs.spp, rs.seed, vis);
        auto b = Clock::now();
        rays += shade_tile(shading, vis, scratch, image.pixels.data(), rs.width);
        auto c = Clock::now();
        raster_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
        shade_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(c - b).count();
        ++done;
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      stop = true;
    }
    shadow_ns += scratch.shadow_ns;
    std::lock_guard<std::mutex> lock(mutex);
    if (--running == 0) finished.notify_all();
  };
  if (progress && !progress(0.0)) throw RenderCancelled();  // asked before any tile starts
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker, i);
  bool cancelled = false;
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (running > 0) {
      finished.wait_for(lock, std::chrono::milliseconds(50));
      if (progress && running > 0 && !cancelled) {
        lock.unlock();
        bool go_on = true;
        try {
          go_on = progress(double(done) / double(tiles));
        } catch (...) {
          std::lock_guard<std::mutex> guard(mutex);
          if (!error) error = std::current_exception();
          go_on = false;
        }
        lock.lock();
        if (!go_on) {
          cancelled = true;
          stop = true;
        }
      }
    }
  }
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  if (cancelled) throw RenderCancelled();
  if (progress) progress(1.0);

  stats.ms_tiles = ms_since(t0);
  stats.thread_ms_raster = double(raster_ns) * 1e-6;
  stats.thread_ms_shade = double(shade_ns) * 1e-6;
  stats.thread_ms_shadow_rays = double(shadow_ns) * 1e-6;
  stats.shadow_rays = rays;
  stats.samples = size_t(rs.width) * size_t(rs.height) * size_t(rs.spp);
  stats.ms_total = ms_since(t_start);
  if (stats_out) *stats_out = stats;
  return image;
}

Image render(const Scene& scene, RenderStats* stats, const ProgressFn& progress) {
  return render_frame(scene, stats, progress, nullptr);
}

ShadowRayRate replay_shadow_rays(const Scene& scene, int repeats) {
  std::vector<std::vector<ShadowRay>> recorded;
  RenderStats stats;
  render_frame(scene, &stats, {}, &recorded);
  ShadowRayRate rate;
  rate.threads = stats.threads;
  for (const auto& r : recorded) rate.rays += r.size();
  std::unique_lock<std::mutex> lock;
  const std::shared_ptr<RenderCache> cache = acquire_cache(scene, lock);
  if (rate.rays == 0) return rate;
  if (!cache->tracer) throw std::runtime_error("replay_shadow_rays: another render of this scene holds its BVH");
  const ShadowRayTracer& tracer = *cache->tracer;
  std::vector<std::vector<uint8_t>> visible(recorded.size());
  for (size_t t = 0; t < recorded.size(); ++t) visible[t].resize(recorded[t].size());
  for (int k = 0; k < std::max(1, repeats); ++k) {
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (size_t t = 0; t < recorded.size(); ++t)
      pool.emplace_back([&, t] { tracer.trace(recorded[t].data(), recorded[t].size(), visible[t].data()); });
    for (auto& th : pool) th.join();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    rate.seconds = k == 0 ? s : std::min(rate.seconds, s);
  }
  return rate;
}

}  // namespace lumen
