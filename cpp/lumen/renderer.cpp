#include "renderer.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <unordered_map>

#include "camera.h"
#include "error_budget.h"
#include "errors.h"
#include "hull_faces.h"
#include "memory_use.h"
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
  // What the vertex stage and the set-up last ran on, within one render() call (forget_geometry):
  // while it is the same, the error budget's passes and its frame keep their output: the camera,
  // the objects, and for the set-up the frame's size and tiles. (Not from one call to the next:
  // a frame is timed with the work every frame of a moving camera does.)
  struct GeometrySource {
    mat4 view_from_world{0.0f}, clip_from_view{0.0f};
    std::vector<FrameObject> objects;
    std::vector<std::shared_ptr<const Mesh>> meshes;  // kept alive: the objects point into them
    bool operator==(const GeometrySource& o) const {
      return view_from_world == o.view_from_world && clip_from_view == o.clip_from_view && objects == o.objects &&
             meshes == o.meshes;
    }
  } geometry_source;
  bool geometry_valid = false;
  std::array<int, 4> setup_source{0, 0, 0, 0};  // width, height, tile_px, centred samples of `raster` (0: none)
  // The budget's footprints of the objects on screen (error_budget.h), for the geometry and the
  // frame they were measured in (a probe, its rest and the frame: once).
  std::vector<ScreenFootprint> footprints;
  std::array<float, 3> footprint_source{0.0f, 0.0f, 0.0f};  // focal_px, half-sizes (0: none)
  const std::vector<ScreenFootprint>& footprints_for(float focal_px, vec2 half) {
    const std::array<float, 3> source{focal_px, half.x, half.y};
    if (footprint_source != source) footprints = screen_footprints(geometry, focal_px, half), footprint_source = source;
    return footprints;
  }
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
  // The closed meshes' hull faces (hull_faces.h), found once the shadow rays traced through the
  // scene's BVHs would have repaid it (each kept alive, so that its address stays its own), and
  // those rays' time so far [threads' ms / threads].
  struct MeshHull {
    std::shared_ptr<const Mesh> alive;  // (null: the tessellation cache's own)
    HullFaces faces;
  };
  std::unordered_map<const Mesh*, MeshHull> hulls;
  double ray_ms_served = 0.0;
  // Per object, its own ball (own_ball.h), and per triangle, whether it is a hull face of an
  // object that has one: made with the BVH, or when the hull faces are found.
  std::vector<OwnBall> own_balls;
  std::vector<OwnBallObject> own_ball_objects;
  bool inner_balls = false;  // the convex objects' inner balls found for these own balls
  std::vector<uint8_t> hull_face;
  BvhQuality bvh_quality = BvhQuality::low;
  double bvh_build_ms = 0.0;  // its first (low-quality) build's time
  double bvh_ray_ms = 0.0;    // the shadow rays' time through it since [threads' ms / threads]
  // The area lights' point sets, drawn once for each seed, count and number of sets.
  std::vector<std::shared_ptr<const AreaLight::Pattern>> patterns;
  std::shared_ptr<const AreaLight::Pattern> pattern(uint64_t seed, int samples, int sets) {
    for (const auto& p : patterns)
      if (p->seed == seed && p->samples == samples && p->sets == sets) return p;
    auto p = AreaLight::draw_pattern(seed, samples, sets);
    if (!p) return p;
    if (patterns.size() >= 32) patterns.erase(patterns.begin());  // (the oldest)
    patterns.push_back(p);
    return p;
  }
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

// What the render keeps for the next frame (RenderStats::bytes_*), the scene's meshes counted once each.
static void count_memory_kept(const Scene& scene, const RenderCache& cache, const Image& image, RenderStats& stats) {
  std::vector<const Mesh*> meshes;  // (sorted, not searched: a scene may hold thousands of objects)
  for (const Object& o : scene.objects)
    if (o.mesh) meshes.push_back(o.mesh.get());
  std::sort(meshes.begin(), meshes.end());
  meshes.erase(std::unique(meshes.begin(), meshes.end()), meshes.end());
  stats.bytes_scene = 0;
  for (const Mesh* m : meshes) stats.bytes_scene += m->bytes();
  stats.bytes_geometry = cache.geometry.bytes() + cache.tessellation.bytes();
  stats.bytes_setup = cache.raster.bytes();
  stats.bytes_bvh = cache.tracer ? cache.tracer->bytes() : 0;
  stats.bytes_bvh += heap_bytes(cache.bvh_positions, cache.bvh_triangles, cache.own_balls, cache.own_ball_objects,
                                cache.hull_face);
  for (const auto& [mesh, hull] : cache.hulls) stats.bytes_bvh += heap_bytes(hull.faces.of_triangle);
  stats.bytes_tiles = 0;
  for (const TileVisibility& v : cache.visibility) stats.bytes_tiles += v.bytes();
  for (const auto& s : cache.scratch) stats.bytes_tiles += s->bytes();
  stats.bytes_image = heap_bytes(image.pixels);
}

using Clock = std::chrono::steady_clock;
static double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

static FrameTransforms frame_transforms(const Scene& scene) {
  const RenderSettings& rs = scene.render;
  return {view_from_world(scene.camera), clip_from_view(scene.camera, rs.width, rs.height),
          focal_length_px(scene.camera, rs.width, rs.height)};
}

// Under quality "auto", a pilot pass (a quarter of the resolution, only the sampled lights'
// pilots) measures each light's mean square and one-point variance over the frame.
struct PilotPass {
  bool measuring = false;
  std::vector<double> mean_square, point_variance;  // per light: of its pilots' means, of one point
  double image_level = 0.0;  // the image's mean square over the sampled lights' count
  // The level light l's error is measured against (PilotStats::level).
  double level(size_t l) const { return std::max(mean_square[l], image_level); }
};

// The objects' balls for the BVH just built, or for the hull faces just found (own_ball.h): every
// object's bounding sphere; own balls for the closed meshes with hull faces outside the planar
// occluders' BVH that no light emits from, under a transform that keeps a volume (their inner
// balls: find_inner_balls); and the hull faces of those with an own ball. Their
// clearance in view space: the faces' tolerance, stretched at most by the transform's Frobenius
// norm, and the vertex stage's rounding, a few roundings of |A|·|v| + |t| in each float
// coordinate it computes.
static void find_own_balls(const std::vector<FrameObject>& objects, const Scene& scene, const mat4& view_from_world,
                           const ViewGeometry& g, RenderCache& cache) {
  const size_t n = objects.size();
  std::vector<float> clearance(n, -1.0f);
  std::vector<uint8_t> in_bvh(n);
  std::vector<const HullFaces*> faces_of(n, nullptr);
  cache.own_ball_objects.assign(n, OwnBallObject());
  for (size_t o = 0; o < n; ++o) {
    in_bvh[o] = !cache.tracer->in_planar_bvh(g.object_first_triangle[o]);
    const auto hull = cache.hulls.find(objects[o].mesh);
    if (hull == cache.hulls.end() || hull->second.faces.of_triangle.empty() || scene.objects[o].emitter_light >= 0)
      continue;
    const HullFaces& faces = hull->second.faces;
    const dmat4 m = dmat4(view_from_world) * dmat4(objects[o].world_from_model);
    const dmat3 a(m);
    const double stretch = std::sqrt(glm::dot(a[0], a[0]) + glm::dot(a[1], a[1]) + glm::dot(a[2], a[2]));
    const double longest = std::max({glm::length(a[0]), glm::length(a[1]), glm::length(a[2])});
    if (!(std::fabs(glm::determinant(a)) >= 1e-6 * longest * longest * longest)) continue;
    const double largest = std::ldexp(faces.tolerance, 20);  // (hull_faces.h: the tolerance is 2^-20 of it)
    const double rounding = std::ldexp(stretch * std::sqrt(3.0) * largest + glm::length(dvec3(m[3])), -21);
    clearance[o] = float(stretch * faces.tolerance + 4.0 * rounding);
    faces_of[o] = &faces;
    cache.own_ball_objects[o] = {objects[o].mesh, g.object_first_triangle[o], m, glm::transpose(glm::inverse(a))};
  }
  cache.own_balls = own_balls(g.position, g.triangles, g.object_first_triangle, clearance, in_bvh);
  cache.inner_balls = false;
  cache.hull_face.assign(g.triangles.size(), 0);
  for (size_t o = 0; o < n; ++o)
    if (cache.own_balls[o].radius > 0.0f)  // (an own ball only where there is a clearance: faces_of[o])
      std::copy(faces_of[o]->of_triangle.begin(), faces_of[o]->of_triangle.end(),
                cache.hull_face.begin() + std::ptrdiff_t(g.object_first_triangle[o]));
}

// The inner balls of the convex objects with own balls (every face a hull face): about the
// centre, as far as the nearest face's plane, less the clearance and the rounding of the tests
// (ball_shadows.h). A pass over every face's plane in double (11 ns a triangle on one core: 5 ms
// for 1M on 2): found for a BVH served again (the same camera and objects), not for each frame of
// a moving one.
static void find_inner_balls(int threads, RenderCache& cache) {
  parallel_for(cache.own_balls.size(), threads, [&](size_t o, int) {
    const OwnBallObject& object = cache.own_ball_objects[o];
    OwnBall& ball = cache.own_balls[o];
    if (!object.mesh || !(ball.bound > 0.0f)) return;
    const HullFaces& faces = cache.hulls.at(object.mesh).faces;
    if (std::find(faces.of_triangle.begin(), faces.of_triangle.end(), 0) == faces.of_triangle.end())
      ball.inner = inner_radius(object, ball);
  });
  cache.inner_balls = true;
}

// Finds the hull faces of the frame's closed meshes that have none yet, once the shadow rays
// traced so far would have repaid it (a ski rental, as for the BVH's refinement): the rays that
// leave hull faces take about half the time (the bench's grid: 34-61% less inside Embree at 11k
// to 1M triangles), against 0.3 µs a triangle on 2 threads (2.7 ms for a 10k-triangle sphere).
// Returns whether it found any.
static bool find_hulls_when_repaid(const std::vector<FrameObject>& objects, const Scene& scene, int threads,
                                   RenderCache& cache) {
  constexpr double kHullMsPerTriangle = 0.6e-3;  // [threads' ms]
  size_t missing = 0;
  for (const FrameObject& o : objects)
    if (o.mesh->closed && !cache.hulls.count(o.mesh)) missing += o.mesh->triangles.size();
  if (missing == 0 || 0.5 * cache.ray_ms_served < kHullMsPerTriangle * double(missing) / double(std::max(1, threads)))
    return false;
  for (size_t o = 0; o < objects.size(); ++o) {
    const Mesh* mesh = objects[o].mesh;
    if (!mesh->closed || cache.hulls.count(mesh)) continue;
    const bool own = scene.objects[o].mesh.get() == mesh;
    cache.hulls[mesh] = {own ? scene.objects[o].mesh : nullptr, find_hull_faces(mesh->positions, mesh->triangles, threads)};
  }
  return true;
}

// Under the budget: whether area light l is sampled by the budget's plan (error_budget.h), with
// or without a pilot. Not when it asks for the closed form, nor when it is polygonal and
// unshadowed (the closed form is then exact).
static bool sampled_by_budget(const Light& l, const RenderSettings& rs, bool occluders) {
  const auto* a = std::get_if<AreaLight>(&l.model);
  if (!a || a->method == AreaLight::Method::exact) return false;
  return !(a->is_planar() && (!occluders || !l.casts_shadows || !rs.shadows));
}

// Under quality "auto", a frame may be rendered in two parts (render()): a probe of tiles spread
// over it on a diagonal lattice, then, if the budget keeps the frame, the rest into the same
// image; each tile's second differences are summed as it is shaded.
struct FramePart {
  bool rest = false;  // false: the probe's tiles; true: the others
  Image image;        // (the rest: the probe's, to complete)
  // Per tile, its second differences (error_budget.h), summed over the probe's and over all.
  std::vector<SecondDifferences> tile_sums;
  // Per light, its contribution squared, summed over the probe's pixels and channels (if asked).
  bool measure_lights = false;
  std::vector<double> light_sums;
  double narrowest_px = 0.0;  // the narrowest object's width on screen (error_budget.h), by the probe
  SecondDifferences probe_sums() const {
    SecondDifferences d;
    for (size_t t = 0; t < tile_sums.size(); ++t)
      if (in_probe(t)) d += tile_sums[t];
    return d;
  }
  SecondDifferences frame_sums() const {
    SecondDifferences d;
    for (const SecondDifferences& t : tile_sums) d += t;
    return d;
  }
  // The probe takes one tile in min(8, tiles / 4), and all of a frame of up to 16 tiles (its own
  // estimate is the surer, and it is cheap).
  int tiles_x = 1;
  bool in_probe(size_t tile) const {
    const size_t stride = tile_sums.size() <= 16 ? 1 : std::min<size_t>(tile_sums.size() / 4, 8);
    return (tile % size_t(tiles_x) + 3 * (tile / size_t(tiles_x))) % stride == 0;
  }
  size_t probed() const {
    size_t k = 0;
    for (size_t t = 0; t < tile_sums.size(); ++t) k += in_probe(t) ? 1 : 0;
    return k;
  }
};

// render(); with `recorded`, each worker appends the shadow rays it traces to its own list; with
// `part`, only that part's tiles.
static Image render_frame(const Scene& scene, RenderStats* stats_out, const ProgressFn& progress,
                          std::vector<std::vector<ShadowRay>>* recorded, std::vector<std::string> choices,
                          PilotPass* pilot_pass = nullptr, FramePart* part = nullptr) {
  const RenderSettings& rs = scene.render;
  const bool budget = rs.automatic_quality;
  RenderStats stats;
  const auto t_start = Clock::now();
  const int threads = resolve_thread_count(rs.threads);
  stats.threads = threads;
  std::unique_lock<std::mutex> cache_lock;
  const std::shared_ptr<RenderCache> cache = acquire_cache(scene, cache_lock);

  // Vertex stage.
  auto t0 = Clock::now();
  const FrameTransforms xf = frame_transforms(scene);
  std::vector<FrameObject> objects = frame_objects(scene, xf, cache->tessellation);
  ViewGeometry& geometry = cache->geometry;
  RenderCache::GeometrySource inputs{xf.view_from_world, xf.clip_from_view, objects, {}};
  for (const Object& o : scene.objects) inputs.meshes.push_back(o.mesh);
  if (!cache->geometry_valid || !(cache->geometry_source == inputs)) {
    run_vertex_stage(objects, xf, threads, geometry);
    cache->geometry_source = std::move(inputs);
    cache->geometry_valid = true;
    cache->setup_source = {0, 0, 0, 0};
    cache->footprint_source = {0.0f, 0.0f, 0.0f};
    stats.geometry_built = true;
  }
  stats.triangles = geometry.triangles.size();
  stats.ms_vertex = ms_since(t0);

  // Clipping, set-up and binning.
  t0 = Clock::now();
  RasterSetup& raster = cache->raster;
  const std::array<int, 4> setup{rs.width, rs.height, rs.tile_px > 0 ? rs.tile_px : frame_tile_px(rs.spp), rs.spp == 1};
  if (cache->setup_source != setup) {
    raster.build(geometry, setup[0], setup[1], threads, setup[2], setup[3] != 0);
    cache->setup_source = setup;
    stats.setup_built = true;
  }
  stats.raster_triangles = raster.triangle_count();
  stats.ms_setup = ms_since(t0);

  // Lights in view space; per-vertex lighting for Gouraud objects; the BVH if any light casts.
  FrameShading shading;
  shading.scene = &scene;
  shading.geometry = &geometry;
  shading.raster = &raster;
  bool any_shadows = false;
  const bool occluders = !budget || anything_can_occlude(scene);
  for (const Light& l : scene.lights) {
    const size_t index = shading.lights.size();
    shading.lights.push_back(to_view(l, xf.view_from_world));
    shading.pilot_light.emplace_back();
    if (auto* a = std::get_if<AreaLight>(&shading.lights.back().model)) {
      if (rs.area_samples > 0) a->samples = rs.area_samples;
      if (budget && a->method == AreaLight::Method::sampled) a->method = AreaLight::Method::automatic;  // gives way
      if (budget && sampled_by_budget(l, rs, occluders)) {
        std::string choice;
        int emitter = -1;
        for (size_t o = 0; o < scene.objects.size(); ++o)
          if (scene.objects[o].emitter_light == int(index)) emitter = int(o);
        PilotStats measured;
        if (pilot_pass && !pilot_pass->measuring && index < pilot_pass->mean_square.size())
          measured = {pilot_pass->level(index), pilot_pass->point_variance[index]};
        const AreaLightPlan plan = plan_area_light(*a, geometry, emitter, rs.spp, rs.target_error, measured, choice);
        choices.push_back(l.where + ": " + choice);
        a->samples = plan.samples;
        if (plan.adaptive) {
          ViewLight pilot = shading.lights.back();
          auto& pa = std::get<AreaLight>(pilot.model);
          pa.samples = plan.pilot;
          pa.pattern = cache->pattern(rs.seed + index + 1 + 0x9e3779b9u, pa.samples, AreaLight::kPatternSets);
          shading.pilot_light.back() = std::move(pilot);
        }
      }
      a->pattern = cache->pattern(rs.seed + shading.lights.size(), a->samples,
                                  rs.one_light_pattern ? 1 : AreaLight::kPatternSets);
    }
    any_shadows = any_shadows || l.casts_shadows;
  }
  static const std::vector<ScreenFootprint> none;
  const std::vector<ScreenFootprint>& footprints =
      budget ? cache->footprints_for(xf.focal_px, 0.5f * vec2(float(rs.width), float(rs.height))) : none;
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    ShadingMode mode = scene.objects[o].shading.value_or(rs.shading);
    if (budget && scene.objects[o].emitter_light < 0) {  // (a light's own surface is not lit)
      std::string choice;
      mode = choose_shading(scene, o, footprints[o], rs.target_error, choice);
      choices.push_back(scene.objects[o].where + ": " + choice);
    }
    shading.object_shading.push_back(mode);
  }
  if (budget && any_shadows && rs.shadows && !occluders) {
    any_shadows = false;
    choices.push_back("shadows: no BVH, no shadow rays (one sphere or plane: nothing can occlude)");
  }
  if (pilot_pass) {
    shading.pilot_pass = pilot_pass->measuring;
    if (!pilot_pass->measuring) shading.pilot_mean_square = pilot_pass->mean_square;
  }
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
    // A new BVH is built fast (BvhQuality::low): one frame's rays cannot repay a slower build
    // (the bench's scene at 11k, 99k, 1M triangles: 1.0, 7, 260 ms for a new scene, against 2.2,
    // 17, 320). Served again (the same camera and objects, in this render or a later one), it is
    // rebuilt once for faster rays when the rays traced through it would have saved what that
    // costs (a ski rental: never more than twice the better choice's time): 10% of their time
    // (11-14% measured) against 2.5 times its build (1.2-2.4).
    RenderCache::BvhSource source{xf.view_from_world, objects, {}, groups};
    for (const Object& o : scene.objects) source.meshes.push_back(o.mesh);
    const bool same = cache->tracer && cache->bvh_source == source;
    const bool refine = same && cache->bvh_quality == BvhQuality::low &&
                        0.1 * cache->bvh_ray_ms >= 2.5 * cache->bvh_build_ms;
    if (!same || refine) {
      const auto build = Clock::now();
      cache->tracer.reset();
      if (!same) cache->bvh_positions = geometry.position, cache->bvh_triangles = geometry.triangles;
      cache->bvh_quality = same ? BvhQuality::medium : BvhQuality::low;
      std::vector<TriangleGroup> object_runs;  // (those that are planar occluders get a BVH of their own)
      for (size_t o = 0; o < scene.objects.size(); ++o)
        if (scene.objects[o].emitter_light < 0)
          object_runs.push_back({geometry.object_first_triangle[o],
                                 geometry.object_first_triangle[o + 1] - geometry.object_first_triangle[o]});
      cache->tracer = std::make_unique<ShadowRayTracer>(cache->bvh_positions.data(), geometry.vertex_count(),
                                                        cache->bvh_triangles.data(), cache->bvh_triangles.size(),
                                                        groups, cache->bvh_quality, object_runs);
      if (!same) cache->bvh_source = std::move(source), cache->bvh_build_ms = ms_since(build), cache->bvh_ray_ms = 0.0;
      (same ? stats.bvh_refined : stats.bvh_built) = true;
    }
    const bool new_hulls = find_hulls_when_repaid(objects, scene, threads, *cache);
    if (stats.bvh_built || new_hulls) find_own_balls(objects, scene, xf.view_from_world, geometry, *cache);
    if (!stats.bvh_built && !cache->inner_balls) find_inner_balls(threads, *cache);
    stats.bvh_quality = cache->bvh_quality == BvhQuality::medium ? "medium" : "low";
    stats.planar_occluders = cache->tracer->planar_occluders();
    for (const OwnBall& b : cache->own_balls) stats.own_balls += b.radius > 0.0f;
    shading.tracer = cache->tracer.get();
    shading.own_balls = cache->own_balls.data();
    shading.own_ball_objects = cache->own_ball_objects.data();
    shading.hull_face = cache->hull_face.data();
    for (const ViewLight& light : shading.lights)
      shading.batch_shadows = shading.batch_shadows || (light.casts_shadows && batchable(light));
  }
  stats.ms_bvh = ms_since(t0);

  // Tiles: rasterise, shade, resolve, on `workers` threads of which this one, which also reports
  // progress between its tiles (the callback runs on the caller's thread, about every 50 ms).
  t0 = Clock::now();
  Image image;
  if (part && part->rest) image = std::move(part->image);
  image.width = rs.width;
  image.height = rs.height;
  image.pixels.resize(size_t(rs.width) * size_t(rs.height) * 3);  // (every tile writes its pixels)
  const size_t frame_tiles = raster.tile_count();
  if (part && !part->rest) {
    part->tile_sums.assign(frame_tiles, {}), part->tiles_x = raster.tiles_x();
    part->narrowest_px = narrowest_width_px(footprints);
  }
  std::vector<size_t> tile_list;  // the tiles to render (all but a part's)
  for (size_t t = 0; t < frame_tiles; ++t)
    if (!part || part->in_probe(t) != part->rest) tile_list.push_back(t);
  const size_t tiles = tile_list.size(), done_before = part && part->rest ? frame_tiles - tiles : 0;
  alignas(64) std::atomic<bool> stop{false};  // (read at every tile: on a line no tile writes)
  const int workers = int(std::min(size_t(threads), std::max<size_t>(tiles, 1)));  // (none idle on small frames)
  // Each worker's sums and tiles done, on a cache line of its own (shared counters cost the
  // tiles 1%).
  struct alignas(64) WorkerSums {
    int64_t raster_ns = 0, shade_ns = 0;
    size_t rays = 0;
    std::atomic<size_t> tiles{0};  // (written by its worker, read by the progress)
  };
  std::vector<WorkerSums> sums(static_cast<size_t>(workers));
  if (cache->visibility.size() < size_t(workers)) cache->visibility.resize(size_t(workers));
  if (recorded) recorded->assign(size_t(workers), {});
  while (cache->scratch.size() < size_t(workers)) cache->scratch.push_back(std::make_unique<ShadingScratch>());
  for (int i = 0; i < workers; ++i) {
    ShadingScratch& scratch = *cache->scratch[size_t(i)];
    scratch.shadow_ns = 0;
    scratch.rays_past_own_ball = 0;
    scratch.rays_decided_by_balls = 0;
    scratch.recorded = recorded ? &(*recorded)[size_t(i)] : nullptr;
    scratch.pilot_square_sum.clear(), scratch.pilot_variance_sum.clear(), scratch.pilot_count.clear();
    scratch.light_square_sum.clear();
  }
  if (progress && !progress(double(done_before) / double(frame_tiles))) throw RenderCancelled();  // before any tile
  const std::thread::id caller = std::this_thread::get_id();
  auto reported = Clock::now();
  bool cancelled = false;
  // Progress, on the caller's thread, about every 50 ms: between tiles, and within a tile between
  // its samples (shading.h's FrameShading::poll: a tile may take seconds, a small frame is one
  // tile). A cancel stops every thread at its next poll (a throw ends the loop).
  struct Stopped {};
  int countdown = 0;  // (the clock read at every 16th poll of the caller's thread)
  const std::function<void()> poll = [&] {
    if (stop.load(std::memory_order_relaxed)) throw Stopped{};
    if (!progress || std::this_thread::get_id() != caller || --countdown > 0) return;
    countdown = 16;
    const auto now = Clock::now();
    if (now - reported < std::chrono::milliseconds(50)) return;
    reported = now;
    bool go_on = false;
    try {
      size_t done = done_before;
      for (const WorkerSums& sum : sums) done += sum.tiles.load(std::memory_order_relaxed);
      go_on = progress(double(done) / double(frame_tiles));
    } catch (...) {  // (Ctrl-C from Python, or the callback's own error: the others stop too)
      stop = true;
      throw;
    }
    if (!go_on) {
      cancelled = true, stop = true;
      throw Stopped{};
    }
  };
  if (progress) shading.poll = &poll;
  shading.measure_lights = part && !part->rest && part->measure_lights;
  try {
    parallel_for(tiles, workers, [&](size_t i, int index) {
      if (stop) return;
      const size_t t = tile_list[i];
      TileVisibility& vis = cache->visibility[size_t(index)];
      ShadingScratch& scratch = *cache->scratch[size_t(index)];
      auto a = Clock::now();
      rasterize_tile(raster, t, rs.spp, rs.seed, vis, rs.sample_footprint);
      auto b = Clock::now();
      WorkerSums& sum = sums[size_t(index)];
      sum.rays += shade_tile(shading, vis, scratch, image.pixels.data(), rs.width);
      if (part) part->tile_sums[t] = second_differences(image.pixels.data(), rs.width, raster.tile(t));
      auto c = Clock::now();
      sum.raster_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
      sum.shade_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(c - b).count();
      sum.tiles.store(sum.tiles.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      poll();
    });
  } catch (const Stopped&) {
  }
  shading.poll = nullptr;
  if (cancelled) throw RenderCancelled();
  int64_t shadow_ns = 0, raster_ns = 0, shade_ns = 0;
  size_t rays = 0;
  for (const WorkerSums& sum : sums) raster_ns += sum.raster_ns, shade_ns += sum.shade_ns, rays += sum.rays;
  std::vector<double> pilot_sums, pilot_variances, pilot_counts;  // the pilot pass's, per light
  const bool measuring = pilot_pass && pilot_pass->measuring;
  if (measuring) {
    pilot_sums.resize(scene.lights.size(), 0.0);
    pilot_variances.resize(scene.lights.size(), 0.0);
    pilot_counts.resize(scene.lights.size(), 0.0);
  }
  if (part && !part->rest) part->light_sums.assign(scene.lights.size(), 0.0);
  for (int i = 0; i < workers; ++i) {
    const ShadingScratch& scratch = *cache->scratch[size_t(i)];
    shadow_ns += scratch.shadow_ns;
    stats.rays_past_own_ball += scratch.rays_past_own_ball;
    stats.rays_decided_by_balls += scratch.rays_decided_by_balls;
    for (size_t l = 0; shading.measure_lights && l < scratch.light_square_sum.size(); ++l)
      part->light_sums[l] += scratch.light_square_sum[l];
    for (size_t l = 0; measuring && l < scratch.pilot_square_sum.size(); ++l) {
      pilot_sums[l] += scratch.pilot_square_sum[l], pilot_variances[l] += scratch.pilot_variance_sum[l];
      pilot_counts[l] += scratch.pilot_count[l];
    }
  }
  // (a part's render() reports when the frame it keeps is done)
  if (progress && !part && !progress(1.0)) throw RenderCancelled();

  stats.ms_tiles = ms_since(t0);
  if (measuring) {
    pilot_pass->mean_square.assign(scene.lights.size(), 0.0);
    pilot_pass->point_variance.assign(scene.lights.size(), 0.0);
    for (size_t l = 0; l < pilot_sums.size(); ++l)
      if (pilot_counts[l] > 0.0) {
        pilot_pass->mean_square[l] = pilot_sums[l] / pilot_counts[l];
        pilot_pass->point_variance[l] = pilot_variances[l] / pilot_counts[l];
      }
  }
  stats.thread_ms_raster = double(raster_ns) * 1e-6;
  stats.thread_ms_shade = double(shade_ns) * 1e-6;
  stats.thread_ms_shadow_rays = double(shadow_ns) * 1e-6;
  if (shading.tracer) {
    cache->bvh_ray_ms += stats.thread_ms_shadow_rays / double(workers);
    cache->ray_ms_served += stats.thread_ms_shadow_rays / double(workers);
  }
  stats.shadow_rays = rays;
  stats.samples = size_t(rs.width) * size_t(rs.height) * size_t(rs.spp);
  stats.ms_total = ms_since(t_start);
  stats.choices = std::move(choices);
  count_memory_kept(scene, *cache, image, stats);
  if (stats_out) *stats_out = stats;
  return image;
}

// A copy of the scene at 1/divisor of its resolution (at least 8 pixels a side, if it has them),
// for the budget's measuring passes. Its spheres keep the frame's tessellations (their tolerances
// in the copy's pixels): the passes and the frame see the same surfaces and share one BVH (each
// pass built its own, 0.3 ms of a 3 ms render for spheres.json at 192²).
static Scene reduced(const Scene& scene, int spp, int divisor = 4) {
  Scene q = scene;
  q.render.width = std::max(std::min(8, scene.render.width), scene.render.width / divisor);
  q.render.height = std::max(std::min(8, scene.render.height), scene.render.height / divisor);
  q.render.spp = spp;
  q.render.automatic_quality = false;
  const float scale = frame_transforms(q).focal_px / frame_transforms(scene).focal_px;
  q.render.tessellation_px *= scale;
  for (Object& o : q.objects)
    if (o.tessellation_px) *o.tessellation_px *= scale;
  return q;
}

// The same for measuring aliasing alone: a pixel's samples spread over kMeasuringFootprint of the
// frame's pixels per axis about its centre (at a quarter of the resolution, on an eighth of the
// frame's area; at half, on half of it). A pixel f times as
// wide errs f^k times as much, k = ½ at edges (f times as many pixels cross them), 1 on smooth
// shading (its variation across the pixel): measured at f = √2, the frame's error is 0.71 to 0.84
// times what is read. (At f = 2, a quarter of the area, 0.5 to 0.71 times: the choices took up to
// twice the samples needed, cornell.json's 35 for 16 at ε = 0.003; at f = 1, a sixteenth of the
// area, too few of the frame's pixels: cornell.json's e₄ read 0.0094 against 0.0108.)
// Without the noise of the area lights' point sets: a
// polygonal light takes its closed form, unshadowed, and its specular lobe the same 4 points at
// every sample; the others become a point light at their centre with their on-axis intensity
// Le·A, casting no shadow (their own surface would hide it). (Soft shadows alias little; what is
// measured is the edges of surfaces, highlights, textures.)
static constexpr float kMeasuringFootprint = 1.41421356f;  // √2
static Scene aliasing_pass(const Scene& scene, int spp, int divisor = 4) {
  Scene q = reduced(scene, spp, divisor);
  q.render.one_light_pattern = true;
  q.render.tile_px = 16;  // (a 24² or 32² pass: 4 tiles, not 1)
  q.render.sample_footprint = kMeasuringFootprint * vec2(float(q.render.width) / float(scene.render.width),
                                                         float(q.render.height) / float(scene.render.height));
  for (Light& l : q.lights) {
    auto* a = std::get_if<AreaLight>(&l.model);
    if (!a) continue;
    if (a->is_planar()) {
      a->method = AreaLight::Method::exact;
      a->samples = std::min(a->samples, 4);
      l.casts_shadows = false;
      continue;
    }
    AreaLight world = *a;
    world.set_frame(mat4(1.0f));
    float area = 0.0f;
    for (int k = 0; k < world.samples; ++k) area += world.sample(k, 0).area;
    PointLight p;
    p.position = vec3(world.frame_from_light * vec4(0.0f, 0.0f, 0.0f, 1.0f));
    p.intensity = a->radiance * area;
    l = Light{LightModel{p}, false};
  }
  return q;
}

// mean L² over an image's pixels and channels.
static double mean_square_of(const Image& image) {
  double sum = 0.0;
  for (float v : image.pixels) sum += double(v) * double(v);
  return image.pixels.empty() ? 0.0 : sum / double(image.pixels.size());
}

// Skips the lights whose contributions are within `budget` of the image (relative RMS, in
// quadrature), the dimmest first: each measured alone in an aliasing pass, without shadows (an
// upper bound), ambient or emission, the fog's colour black (it still dims the light). Returns
// the error so taken (0: none skipped).
static double skip_dim_lights(Scene& scene, const std::vector<size_t>& candidates, double image_mean_square,
                              float budget, std::vector<std::string>& choices) {
  if (!(image_mean_square > 0.0)) return 0.0;
  std::vector<std::pair<double, size_t>> share;  // (relative RMS, light)
  for (size_t l : candidates) {
    Scene alone = aliasing_pass(scene, 1);
    alone.lights = {scene.lights[l]};
    for (Object& o : alone.objects) o.emitter_light = -1;
    alone.ambient = rgb(0.0f);
    for (Material& m : alone.materials) m.emission = rgb(0.0f);
    alone.fog.colour = rgb(0.0f);
    alone.render.shadows = false;
    share.emplace_back(std::sqrt(mean_square_of(render_frame(alone, nullptr, {}, nullptr, {})) / image_mean_square), l);
  }
  std::sort(share.begin(), share.end());
  double spent = 0.0;
  std::vector<bool> skipped(scene.lights.size(), false);
  for (const auto& [r, l] : share) {
    if (spent + r * r > double(budget) * double(budget)) break;
    spent += r * r;
    skipped[l] = true;
    char buf[160];
    std::snprintf(buf, sizeof buf, ": skipped (its contribution's RMS is %.3g of the image's)", r);
    choices.push_back(scene.lights[l].where + buf);
  }
  // Erase them, and renumber the area lights' surfaces.
  std::vector<int> renumbered(scene.lights.size(), -1);
  std::vector<Light> kept;
  for (size_t l = 0; l < scene.lights.size(); ++l)
    if (!skipped[l]) renumbered[l] = int(kept.size()), kept.push_back(scene.lights[l]);
  scene.lights = std::move(kept);
  for (Object& o : scene.objects)
    if (o.emitter_light >= 0) o.emitter_light = renumbered[size_t(o.emitter_light)];
  return std::sqrt(spent);
}

// "<what, with the error>, within <budget>" or "..., over <budget>".
static std::string versus_budget(const char* what, double error, double budget) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%s %.3g, %s %.3g", what, error, error <= budget ? "within" : "over", budget);
  return buf;
}

// The rest of a probed frame (FramePart), its stats added to the probe's in `stats`.
static Image complete_frame(const Scene& scene, FramePart& probe, RenderStats& stats, const ProgressFn& progress,
                            const std::vector<std::string>& choices) {
  if (probe.probed() == probe.tile_sums.size()) return std::move(probe.image);
  probe.rest = true;
  RenderStats rest;
  Image image = render_frame(scene, &rest, progress, nullptr, choices, nullptr, &probe);
  for (auto ms : {&RenderStats::ms_total, &RenderStats::ms_vertex, &RenderStats::ms_setup, &RenderStats::ms_bvh,
                  &RenderStats::ms_tiles, &RenderStats::thread_ms_raster, &RenderStats::thread_ms_shade,
                  &RenderStats::thread_ms_shadow_rays})
    rest.*ms += stats.*ms;
  rest.shadow_rays += stats.shadow_rays, rest.rays_past_own_ball += stats.rays_past_own_ball;
  rest.rays_decided_by_balls += stats.rays_decided_by_balls;
  rest.bvh_built |= stats.bvh_built, rest.bvh_refined |= stats.bvh_refined;
  rest.geometry_built |= stats.geometry_built, rest.setup_built |= stats.setup_built;
  stats = std::move(rest);
  return image;
}

// render()'s report under the budget: its time from `t_start`, of which the kept frame's
// (frame.ms_total) and the budget's (the rest); with `progress`, the frame done (a frame kept from
// parts: no render_frame has said so).
static Image finish(Image image, RenderStats& frame, RenderStats* stats, Clock::time_point t_start,
                    const ProgressFn& progress = {}) {
  if (progress && !progress(1.0)) throw RenderCancelled();
  if (stats) {
    const double frame_ms = frame.ms_total;
    *stats = std::move(frame);
    stats->ms_total = ms_since(t_start);
    stats->ms_budget = stats->ms_total - frame_ms;
  }
  return image;
}

// Each render() call runs its own vertex stage and set-up (RenderCache::GeometrySource).
static void forget_geometry(const Scene& scene) {
  std::unique_lock<std::mutex> lock;
  const std::shared_ptr<RenderCache> cache = acquire_cache(scene, lock);  // (busy: another's, fresh)
  cache->geometry_valid = false;
  cache->setup_source = {0, 0, 0, 0};
}

Image render(const Scene& scene, RenderStats* stats, const ProgressFn& progress) {
  forget_geometry(scene);
  if (!scene.render.automatic_quality) return render_frame(scene, stats, progress, nullptr, {});
  const float budget = scene.render.target_error;
  const auto t_start = Clock::now();
  share_render_cache(scene);  // the copies share the scene's buffers and BVH
  Scene chosen = scene;
  std::vector<std::string> choices;
  // The budget is shared in quadrature: first what Schlick's Fresnel takes (at most 0.4ε, none
  // when every term stays exact), then the rest among the methods the scene uses, in the ratios
  // spheres' facets 0.45, pixels' samples 0.55, area lights' samples 0.55, skipped lights 0.3.
  const float fresnel = choose_fresnel(chosen, 0.4f * budget, choices);
  const bool occluders = anything_can_occlude(scene);
  int sampled = 0;  // lights sampled by the budget's plans (a pilot pass measures them first)
  for (const Light& l : scene.lights) sampled += sampled_by_budget(l, chosen.render, occluders) ? 1 : 0;
  const bool sampled_lights = sampled > 0;
  const bool spheres = has_sphere(scene);
  // Lights that may be skipped: not area lights (their plans spend what they need), and not alone.
  std::vector<size_t> skippable;
  for (size_t l = 0; l < scene.lights.size() && scene.lights.size() > 1; ++l)
    if (!std::holds_alternative<AreaLight>(scene.lights[l].model)) skippable.push_back(l);
  const float rest = std::sqrt(std::max(0.0f, budget * budget - fresnel * fresnel));
  const float norm = std::sqrt(0.55f * 0.55f + (spheres ? 0.45f * 0.45f : 0.0f) +
                               (sampled_lights ? 0.55f * 0.55f : 0.0f) + (skippable.empty() ? 0.0f : 0.3f * 0.3f));
  const float share = rest / norm;
  const FrameTransforms transforms = frame_transforms(scene);  // (the copies' camera and size are the scene's)
  double spheres_error = 0.0;  // what the facets take of their share
  if (spheres) {
    // An emitting sphere's contrast needs the image's level: from a first aliasing pass.
    double mean_square = 0.0;
    if (has_sphere(chosen, true))
      mean_square = mean_square_of(render_frame(aliasing_pass(chosen, 1), nullptr, {}, nullptr, {}));
    spheres_error = choose_tessellation(chosen, transforms, 0.45f * share, mean_square, choices);
  }
  float pixels = 0.55f * share;
  const float lights = sampled_lights ? 0.55f * share : 0.0f;
  // Progress never goes back (the tiles of a probe that is not kept are not taken back).
  double reported = 0.0;
  ProgressFn monotone;
  if (progress) monotone = [&](double f) { return progress(reported = std::max(reported, f)); };
  double image_mean_square = 0.0;
  RenderStats frame_stats;  // the kept frame's, its parts' summed
  Image frame;              // a whole frame at one sample a pixel, once rendered
  std::string over_budget;  // why it was not kept

  // Without lights that the budget samples, the frame first, at one sample a pixel: a probe of
  // an eighth of its tiles (all of a small frame's), whose second differences estimate the frame's
  // error from its own pixels (error_budget.h's one_sample_error); the rest of it unless that is
  // over the pixels' share by more than k tiles of a frame can be wrong, 1 + 8/√k (twice the
  // standard error of a mean of tiles that vary by 4 times their mean: scenes/cornell.json's 5
  // probed tiles at 192², away from its light's hot spot, read 0.098, its 36 tiles 0.029); and the
  // frame kept if the whole frame's estimate is within the share. The pixels take what the facets
  // and the skipped lights leave of their shares. The probe measures each light too: one whose
  // part of the probe alone, spread over the frame, is above the skipped lights' share is not
  // measured by a pass. Else, and with sampled lights, the measuring passes below.
  FramePart probe;
  bool probed = false;
  Scene one;          // the one-sample frame's scene, when probed
  bool finer = false;  // its visible triangles outnumber its pixels
  // Its error at one sample a pixel from second differences over it, the emitters' outlines'
  // against the image's level at least (one_sample_error, emitter_outline_error).
  auto at_one = [&](const SecondDifferences& d) {
    const EmitterOutlines emitters = emitter_outline_error(chosen, transforms, d.mean_square());
    return std::max({one_sample_error(d, finer), emitters.spheres, emitters.polygons});
  };
  if (!sampled_lights && scene.render.width >= 16 && scene.render.height >= 16) {  // (a smaller one: too few differences)
    one = chosen;
    one.render.spp = 1;
    one.render.target_error = lights;  // (as the frame below takes it)
    auto render_probe = [&] {
      probe = FramePart{};
      probe.measure_lights = !skippable.empty();
      probe.image = render_frame(one, &frame_stats, monotone, nullptr, choices, nullptr, &probe);
      image_mean_square = probe.probe_sums().mean_square();
    };
    render_probe();
    probed = true;
    double dim = 0.0;
    std::vector<size_t> dim_candidates;
    const double frame_channels = 3.0 * double(one.render.width) * double(one.render.height);
    for (size_t l : skippable)
      if (!(probe.light_sums[l] / frame_channels > double(0.3f * share) * (0.3f * share) * image_mean_square))
        dim_candidates.push_back(l);
    if (!dim_candidates.empty()) {  // (against the image's level over the whole frame, not the probe's tiles)
      const double level = mean_square_of(render_frame(aliasing_pass(chosen, 1), nullptr, {}, nullptr, {}));
      dim = skip_dim_lights(chosen, dim_candidates, level, 0.3f * share, choices);
      if (chosen.lights.size() != one.lights.size()) {
        one.lights = chosen.lights, one.objects = chosen.objects;  // (renumbered emitters)
        render_probe();
      }
    }
    pixels = float(std::sqrt(std::max(0.0, double(rest) * rest - spheres_error * spheres_error - dim * dim)));
    finer = double(frame_stats.raster_triangles) >= double(one.render.width) * one.render.height;
    // (the emitters' outlines against the image's level: the probe's, then the whole frame's)
    const double probe_error = at_one(probe.probe_sums());
    over_budget = versus_budget("the one-sample probe's second differences put its error at", probe_error, pixels);
    // Not judged by itself: a frame with an object under 2 px wide (which every pixel centre may
    // miss: a sphere between them left a 16² frame black), or a black one.
    const bool whole = probe.probed() == probe.tile_sums.size(), narrow = probe.narrowest_px < 2.0;
    if (narrow) {
      char note[120];
      std::snprintf(note, sizeof note, "an object %.3g px wide, which pixel centres can miss: the one-sample frame "
                    "not judged by itself", probe.narrowest_px);
      over_budget = note;
    } else if (whole || probe_error <= (1.0 + 8.0 / std::sqrt(double(probe.probed()))) * pixels) {
      frame = complete_frame(one, probe, frame_stats, monotone, choices);
      const SecondDifferences all = probe.frame_sums();
      const double error = at_one(all);
      over_budget = all.i2 > 0.0 ? versus_budget("the one-sample frame's second differences put its error at", error, pixels)
                                 : "the one-sample frame black: not judged by itself";
      if (all.i2 > 0.0 && error <= pixels) {
        frame_stats.choices.insert(frame_stats.choices.begin() + std::ptrdiff_t(choices.size()),
                                   "render.spp: 1 (" + over_budget + ")");
        return finish(std::move(frame), frame_stats, stats, t_start, monotone);
      }
    }
  }

  // The aliasing that a quarter-resolution frame shows at 1, 4 and 16 samples; at half the
  // resolution, on 4 times the pixels, where the quarter has fewer than 32² pixels and the
  // difference of the first two rests on a handful of them (its relative standard error over
  // 1/√8: 8 pixels' worth or fewer). A small sphere's outline in a 64 x 48 frame read 0.37, and
  // its e₄ a quarter of the truth; cornell_area.json's 0.41 at 128² is its light's outline, which
  // emitter_outline_error has in closed form: its estimates were right without.
  Aliasing aliasing;
  PilotPass pilot;
  double noise = 0.0;
  const float pooled = std::sqrt(pixels * pixels + lights * lights);
  {
    constexpr double kMostUncertain = 0.35;
    int divisor = 4;
    Image one = render_frame(aliasing_pass(chosen, 1), nullptr, {}, nullptr, {});
    Image four = render_frame(aliasing_pass(chosen, 4), nullptr, {}, nullptr, {});
    if (one.width * one.height < 32 * 32 && one.width < scene.render.width / 2 &&
        difference_uncertainty(one.pixels, four.pixels) > kMostUncertain) {
      divisor = 2;
      one = render_frame(aliasing_pass(chosen, 1, divisor), nullptr, {}, nullptr, {});
      four = render_frame(aliasing_pass(chosen, 4, divisor), nullptr, {}, nullptr, {});
    }
    image_mean_square = mean_square_of(one);
    const Scene sixteen_pass = aliasing_pass(chosen, 16, divisor);  // (the lights the others had)
    if (!skippable.empty() && !probed) skip_dim_lights(chosen, skippable, image_mean_square, 0.3f * share, choices);
    // The area lights' noise, measured by a pilot pass (4 points a sample at a quarter of the
    // resolution): V/level for the worst light, the squared relative error of one point a pixel.
    if (sampled_lights) {
      Scene q = reduced(chosen, 1);
      q.render.automatic_quality = true;  // (its lights take their pilots)
      pilot.measuring = true;
      pilot.image_level = image_mean_square / double(sampled);
      render_frame(q, nullptr, {}, nullptr, {}, &pilot);
      pilot.measuring = false;
      for (size_t l = 0; l < pilot.mean_square.size(); ++l) {
        const double level = pilot.level(l);
        if (level > 0.0) noise = std::max(noise, pilot.point_variance[l] / level);
      }
    }
    // The 16-sample pass where it may change the choice below: at its budget, with the lights'
    // noise (of one point a sample; without sampled lights, `pooled` is the pixels' share).
    const double pass_share = double(one.width) * one.height / (double(scene.render.width) * scene.render.height);
    const Image sixteen = sixteen_samples_needed(one.pixels, four.pixels, pooled, pass_share, noise)
                              ? render_frame(sixteen_pass, nullptr, {}, nullptr, {}) : Image{};
    aliasing = measure_aliasing(one.pixels, four.pixels, sixteen.pixels,
                                emitter_outline_error(chosen, transforms, image_mean_square));
    aliasing.area = double(kMeasuringFootprint) * kMeasuringFootprint / double(divisor * divisor);
  }
  // The passes' frames, at a quarter of the resolution, have denser edges than the frame: their
  // curve ran up to 1.7 times the truth (cornell.json at 192²: e₁ 0.0363 for 0.0221, e₄ 0.0158 for
  // 0.0108; 24 samples where 16 do). Where they ask for 16 samples or more, the whole one-sample
  // frame (completed if only probed: a sixteenth of those samples' time, or less) caps the curve
  // with its own estimate, the truth or over it in every case measured (exact on noise-like
  // detail, 1.15 to 2.8 times it on the scenes' frames): scaled down to it, the same rate.
  // (From 8 samples on, the frame cost the meshes' renders 15-30% where its estimate was the
  // higher, as on most frames of curved surfaces.)
  // The whole one-sample frame's e_d, √2 over on edges and exact on detail as uncorrelated as
  // noise, also bounds the curve from below, where passes of a few hundred pixels read low (the
  // Stanford bunny at 128², 0.24 against 0.34): e₁ is at least e_d over √2, e₄ at least a quarter
  // of it. (Not a probe's: a few tiles, the busiest or the darkest, may read several times the
  // frame's.)
  const bool capped = probed && probe.narrowest_px >= 2.0 && fewest_samples(aliasing, pixels) >= 16;
  if (capped && frame.pixels.empty()) frame = complete_frame(one, probe, frame_stats, monotone, choices);
  if (!frame.pixels.empty()) {
    const SecondDifferences all = probe.frame_sums();
    const double own = at_one(all);
    if (capped && all.i2 > 0.0 && own < aliasing.e1) {
      const double scale = own / aliasing.e1;
      aliasing.e1 *= scale, aliasing.e4 *= scale;
      char note[120];
      std::snprintf(note, sizeof note, "; the curve scaled by %.3g to the one-sample frame's own estimate, %.3g", scale,
                    own);
      over_budget += note;
    }
    const double least = one_sample_error(all, true) / std::sqrt(2.0);  // (e_d's)
    if (least > aliasing.e1) {
      aliasing.e1 = least;
      if (aliasing.e4 > 0.0) aliasing.e4 = std::max(aliasing.e4, 0.25 * least);
      char note[80];
      std::snprintf(note, sizeof note, " (one sample's error taken as %.3g: that over √2)", least);
      over_budget += note;
    }
  }
  // Samples per pixel and the lights' points together: the pixels' and the lights' shares pooled,
  // the cheapest spp·(1 + n) of n = 1 or 2 points a sample within them, unless each on its own
  // share, the lights adaptively, costs less: spp·(1 + 2·4), the pilot's 4 points and at most as
  // many again where refined.
  const int alone = fewest_samples(aliasing, pixels);
  int spp = 0, points = 0;
  for (int n = 1; sampled_lights && n <= 2; ++n) {
    const int s = fewest_samples(aliasing, pooled, noise / n);
    if (s > 0 && s * (1 + n) < alone * 9 && (spp == 0 || s * (1 + n) < spp * (1 + points))) spp = s, points = n;
  }
  if (spp > 0) {
    const double a = aliasing.at(spp);
    chosen.render.target_error = float(std::sqrt(std::max(double(pooled) * pooled - a * a, 1e-12)));
  } else {
    spp = alone;
    chosen.render.target_error = lights;  // the area lights' share (shading.cpp)
  }
  chosen.render.spp = spp;
  const std::string spp_choice = "render.spp: " + describe(aliasing, spp) + (over_budget.empty() ? "" : "; " + over_budget);
  if (probed && spp == 1) {  // the passes keep the one-sample frame (completed, if only probed)
    if (frame.pixels.empty()) frame = complete_frame(chosen, probe, frame_stats, monotone, choices);
    frame_stats.choices.insert(frame_stats.choices.begin() + std::ptrdiff_t(choices.size()), spp_choice);
    return finish(std::move(frame), frame_stats, stats, t_start, monotone);
  }
  choices.push_back(spp_choice);
  RenderStats final_stats;
  Image image = render_frame(chosen, &final_stats, monotone, nullptr, std::move(choices),
                             sampled_lights ? &pilot : nullptr);
  return finish(std::move(image), final_stats, stats, t_start);
}

ShadowRayRate replay_shadow_rays(const Scene& scene, int repeats) {
  std::vector<std::vector<ShadowRay>> recorded;
  RenderStats stats;
  forget_geometry(scene);
  render_frame(scene, &stats, {}, &recorded, {});
  ShadowRayRate rate;
  rate.threads = stats.threads;
  std::vector<ShadowRay> rays;  // (a worker's rays are those of the tiles it took: unequal counts)
  for (const auto& r : recorded) rays.insert(rays.end(), r.begin(), r.end());
  rate.rays = rays.size();
  std::unique_lock<std::mutex> lock;
  const std::shared_ptr<RenderCache> cache = acquire_cache(scene, lock);
  if (rate.rays == 0) return rate;
  if (!cache->tracer) throw std::runtime_error("replay_shadow_rays: another render of this scene holds its BVH");
  const ShadowRayTracer& tracer = *cache->tracer;
  std::vector<uint8_t> visible(rays.size());
  const size_t threads = size_t(std::max(1, stats.threads));
  const size_t run = (rays.size() / threads + 15) / 16 * 16;  // (whole packets)
  for (int k = 0; k < std::max(1, repeats); ++k) {
    const auto t0 = Clock::now();
    parallel_for(threads, int(threads), [&](size_t t, int) {
      const size_t begin = std::min(rays.size(), t * run), end = t + 1 == threads ? rays.size() : std::min(rays.size(), begin + run);
      tracer.trace(rays.data() + begin, end - begin, visible.data() + begin);
    });
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    rate.seconds = k == 0 ? s : std::min(rate.seconds, s);
  }
  return rate;
}

}  // namespace lumen
