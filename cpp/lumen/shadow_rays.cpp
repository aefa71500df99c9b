#include "shadow_rays.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include "memory_use.h"
#include "planar_occluders.h"

#if LUMEN_EMBREE_MAJOR >= 4
#include <embree4/rtcore.h>
#else
#include <embree3/rtcore.h>
#endif

namespace lumen {
namespace {

// One device for the process. Its error callback only records the message (an exception must
// not cross Embree's C frames); callers check after each build.
std::mutex g_error_mutex;
std::string g_error;

void record_error(void*, RTCError code, const char* message) {
  std::lock_guard<std::mutex> lock(g_error_mutex);
  g_error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
}

// The bytes the device holds: its memory monitor is told of every allocation (bytes > 0, before
// it) and release (bytes < 0), and of an allocation that failed (its bytes back, after it).
std::atomic<int64_t> g_device_bytes{0};

bool count_bytes(void*, ssize_t bytes, bool) {
  g_device_bytes += int64_t(bytes);
  return true;
}
// Held while a tracer is built or released: a build's change in the device's bytes is its own.
std::mutex g_build_mutex;

RTCDevice device() {
  static RTCDevice dev = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) throw std::runtime_error("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(d, record_error, nullptr);
    rtcSetDeviceMemoryMonitorFunction(d, count_bytes, nullptr);
    return d;
  }();
  return dev;
}

void throw_if_error(const char* what) {
  std::lock_guard<std::mutex> lock(g_error_mutex);
  if (!g_error.empty()) {
    std::string msg = std::string(what) + ": " + g_error;
    g_error.clear();
    throw std::runtime_error(msg);
  }
}

// Rejects the hits of rays that pass through this group (their id is the group's 1-based index).
void pass_through_own_group(const RTCFilterFunctionNArguments* args) {
  const unsigned group = *static_cast<const unsigned*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] == -1 && RTCRayN_id(args->ray, args->N, i) == group) args->valid[i] = 0;
}

}  // namespace

struct ShadowRayTracer::Impl {
  RTCScene scene = nullptr;
  std::vector<unsigned> group_ids;  // user data of the group geometries (stable addresses)
  std::vector<PlanarOccluder> planes;
  std::vector<size_t> plane_firsts;  // their objects' first triangles
  RTCScene planes_scene = nullptr;  // their triangles (null without any)
  size_t bvh_bytes = 0;             // what Embree holds for both scenes
  vec3 planes_centre{0.0f};         // a sphere holding them all
  float planes_radius = 0.0f;
  // Which of the rays in lanes may meet a planar occluder (and so must pass through planes_scene
  // too).
  template <class F>
  LUMEN_KERNEL typename F::mask_type may_meet_planes(const F& ox, const F& oy, const F& oz, const F& dx, const F& dy,
                                                     const F& dz, const F& tfar) const {
    const Segments<F> s = shadow_segments(ox, oy, oz, dx, dy, dz, tfar, planes_centre, planes_radius);
    typename F::mask_type missed(true);
    for (const PlanarOccluder& p : planes) missed = missed && segments_miss(p, s);
    return !missed;
  }
  // The query's context (Embree 3: an argument of its own; Embree 4: none).
  struct Context {
#if LUMEN_EMBREE_MAJOR < 4
    RTCIntersectContext context;
    explicit Context(bool coherent) {
      rtcInitIntersectContext(&context);
      if (coherent) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    }
#else
    explicit Context(bool) {}
#endif
  };
  void occluded1(RTCScene s, RTCRay& ray, Context& c) const {
#if LUMEN_EMBREE_MAJOR >= 4
    (void)c;
    rtcOccluded1(s, &ray, nullptr);
#else
    rtcOccluded1(s, &c.context, &ray);
#endif
  }
  void occluded16(const int* valid, RTCScene s, RTCRay16& ray, Context& c) const {
#if LUMEN_EMBREE_MAJOR >= 4
    (void)c;
    rtcOccluded16(valid, s, &ray, nullptr);
#else
    rtcOccluded16(valid, s, &c.context, &ray);
#endif
  }
  // The packet's valid rays through the main BVH (but those of `clear`), then those still
  // unoccluded that may meet a planar occluder through theirs (an occluded ray comes back with
  // tfar = -inf).
  void occluded16(int* valid, RTCRay16& ray, Context& c, uint16_t clear = 0) const {
    if (clear == 0) {
      occluded16(valid, scene, ray, c);
    } else {
      alignas(64) int main[16];
      bool any_main = false;
      for (size_t i = 0; i < 16; ++i) main[i] = (clear >> i) & 1 ? 0 : valid[i], any_main = any_main || main[i];
      if (any_main) occluded16(main, scene, ray, c);
    }
    if (!planes_scene) return;
    using simd::floats;
    using ints = simd::int32s;
    bool any = false;
    for (size_t i = 0; i < 16; i += floats::size()) {
      const auto load = [&](const float* v) { return simd::load(v + i); };
      const floats tfar = load(ray.tfar);
      const auto meet = may_meet_planes(load(ray.org_x), load(ray.org_y), load(ray.org_z), load(ray.dir_x),
                                        load(ray.dir_y), load(ray.dir_z), tfar) &&
                        tfar >= 0.0f;
      // (-1 where it was valid, and still unoccluded, may meet them; else 0)
      const ints again = ints(valid + i, simd::stdx::element_aligned) &
                         -simd::stdx::static_simd_cast<ints>(simd::select(meet, 1.0f, 0.0f));
      again.copy_to(valid + i, simd::stdx::element_aligned);
      any = any || simd::stdx::any_of(again != 0);
    }
    if (!any) return;
    std::fill(ray.tnear, ray.tnear + 16, 0.0f);  // (own balls hold none of them: from the start)
    occluded16(valid, planes_scene, ray, c);
  }
};

namespace {

void attach(RTCDevice dev, RTCScene scene, const vec3* positions, size_t vertex_count, const uvec3* triangles,
            size_t first, size_t count, const unsigned* group_id, RTCBuildQuality quality) {
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, positions, 0,
                             sizeof(vec3), vertex_count);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, triangles,
                             first * sizeof(uvec3), sizeof(uvec3), count);
  rtcSetGeometryBuildQuality(geom, quality);
  if (group_id) {
    rtcSetGeometryUserData(geom, const_cast<unsigned*>(group_id));
    rtcSetGeometryOccludedFilterFunction(geom, pass_through_own_group);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
}

}  // namespace

ShadowRayTracer::ShadowRayTracer(const vec3* positions, size_t vertex_count, const uvec3* triangles,
                                 size_t triangle_count, const std::vector<TriangleGroup>& groups,
                                 BvhQuality bvh_quality, const std::vector<TriangleGroup>& objects)
    : impl_(new Impl) {
  std::lock_guard<std::mutex> lock(g_build_mutex);
  RTCDevice dev = device();
  const int64_t bytes_before = g_device_bytes;
  impl_->scene = rtcNewScene(dev);
  const RTCBuildQuality quality = bvh_quality == BvhQuality::medium ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_LOW;
  rtcSetSceneBuildQuality(impl_->scene, quality);
  // The runs of triangles: each group as its own geometry with the pass-through filter, the
  // planar occluders (of the objects outside the groups) into their own scene, the rest as one
  // geometry per run between them.
  struct Run {
    size_t first, count;
    int group;  // 1-based, 0: none, -1: a planar occluder
  };
  std::vector<Run> runs;
  impl_->group_ids.resize(groups.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    impl_->group_ids[g] = unsigned(g + 1);
    if (groups[g].count > 0) runs.push_back({groups[g].first, groups[g].count, int(g + 1)});
  }
  const auto in_a_group = [&](const TriangleGroup& o) {
    for (const TriangleGroup& g : groups)
      if (o.first < g.first + g.count && g.first < o.first + o.count) return true;
    return false;
  };
  for (const TriangleGroup& o : objects) {
    if (o.count == 0 || o.first + o.count > triangle_count || in_a_group(o)) continue;
    if (auto plane = fit_planar_occluder(positions, triangles, o.first, o.count)) {
      impl_->planes.push_back(*plane);
      impl_->plane_firsts.push_back(o.first);
      runs.push_back({o.first, o.count, -1});
    }
  }
  std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.first < b.first; });
  if (!impl_->planes.empty()) {
    dvec3 lo(impl_->planes[0].cx, impl_->planes[0].cy, impl_->planes[0].cz), hi = lo;
    for (const PlanarOccluder& p : impl_->planes)
      lo = glm::min(lo, dvec3(p.cx, p.cy, p.cz) - double(p.radius)), hi = glm::max(hi, dvec3(p.cx, p.cy, p.cz) + double(p.radius));
    const dvec3 centre = 0.5 * (lo + hi);
    double radius = 0.0;
    for (const PlanarOccluder& p : impl_->planes)
      radius = std::max(radius, glm::length(dvec3(p.cx, p.cy, p.cz) - centre) + double(p.radius));
    impl_->planes_centre = vec3(centre);
    impl_->planes_radius = float(radius * (1.0 + 1e-6)) + float(glm::length(centre) * 1e-6);
    impl_->planes_scene = rtcNewScene(dev);
    rtcSetSceneBuildQuality(impl_->planes_scene, quality);
  }
  size_t at = 0;
  for (size_t r = 0; r <= runs.size(); ++r) {
    const size_t end = r < runs.size() ? runs[r].first : triangle_count;
    if (end > at) attach(dev, impl_->scene, positions, vertex_count, triangles, at, end - at, nullptr, quality);
    if (r == runs.size()) break;
    const Run& run = runs[r];
    if (run.group > 0)
      attach(dev, impl_->scene, positions, vertex_count, triangles, run.first, run.count,
             &impl_->group_ids[size_t(run.group - 1)], quality);
    else
      attach(dev, impl_->planes_scene, positions, vertex_count, triangles, run.first, run.count, nullptr, quality);
    at = std::max(at, run.first + run.count);
  }
  rtcCommitScene(impl_->scene);
  if (impl_->planes_scene) rtcCommitScene(impl_->planes_scene);
  impl_->bvh_bytes = size_t(std::max<int64_t>(0, g_device_bytes - bytes_before));
  throw_if_error("building the shadow-ray BVH");
}

ShadowRayTracer::~ShadowRayTracer() {
  std::lock_guard<std::mutex> lock(g_build_mutex);
  if (impl_->scene) rtcReleaseScene(impl_->scene);
  if (impl_->planes_scene) rtcReleaseScene(impl_->planes_scene);
}

size_t ShadowRayTracer::planar_occluders() const { return impl_->planes.size(); }

size_t ShadowRayTracer::bytes() const {
  return impl_->bvh_bytes + heap_bytes(impl_->group_ids, impl_->planes, impl_->plane_firsts);
}

bool ShadowRayTracer::in_planar_bvh(size_t first_triangle) const {
  return std::find(impl_->plane_firsts.begin(), impl_->plane_firsts.end(), first_triangle) != impl_->plane_firsts.end();
}

void ShadowRayTracer::trace_single(const ShadowRay* rays, size_t count, uint8_t* visible) const {
  Impl::Context context(false);
  for (size_t i = 0; i < count; ++i) {
    const ShadowRay& r = rays[i];
    RTCRay ray;
    ray.org_x = r.origin.x;
    ray.org_y = r.origin.y;
    ray.org_z = r.origin.z;
    ray.dir_x = r.direction.x;
    ray.dir_y = r.direction.y;
    ray.dir_z = r.direction.z;
    ray.tnear = r.tnear;
    ray.tfar = r.tfar;
    ray.time = 0.0f;
    ray.mask = 0xffffffffu;
    ray.id = r.ignored_group;
    ray.flags = 0;
    impl_->occluded1(impl_->scene, ray, context);
    using one = simd::stdx::simd<float, simd::stdx::simd_abi::scalar>;
    if (impl_->planes_scene && ray.tfar >= 0.0f &&
        impl_->may_meet_planes(one(ray.org_x), one(ray.org_y), one(ray.org_z), one(ray.dir_x), one(ray.dir_y),
                               one(ray.dir_z), one(ray.tfar))[0]) {
      ray.tnear = 0.0f;
      impl_->occluded1(impl_->planes_scene, ray, context);
    }
    visible[i] = ray.tfar >= 0.0f ? 1 : 0;
  }
}

void ShadowRayTracer::trace(const ShadowRay* rays, size_t count, uint8_t* visible) const {
  Impl::Context context(true);
  for (size_t base = 0; base < count; base += 16) {
    const size_t n = std::min<size_t>(16, count - base);
    alignas(64) RTCRay16 packet;
    alignas(64) int valid[16];
    for (size_t i = 0; i < 16; ++i) {
      const ShadowRay& r = rays[base + std::min(i, n - 1)];
      valid[i] = i < n ? -1 : 0;
      packet.org_x[i] = r.origin.x;
      packet.org_y[i] = r.origin.y;
      packet.org_z[i] = r.origin.z;
      packet.dir_x[i] = r.direction.x;
      packet.dir_y[i] = r.direction.y;
      packet.dir_z[i] = r.direction.z;
      packet.tnear[i] = r.tnear;
      packet.tfar[i] = r.tfar;
      packet.time[i] = 0.0f;
      packet.mask[i] = 0xffffffffu;
      packet.id[i] = r.ignored_group;
      packet.flags[i] = 0;
    }
    impl_->occluded16(valid, packet, context);
    for (size_t i = 0; i < n; ++i) visible[base + i] = packet.tfar[i] >= 0.0f ? 1 : 0;
  }
}

// A batch's packet is traced as an RTCRay16.
static_assert(sizeof(ShadowRayBatch::Packet) == sizeof(RTCRay16) && alignof(ShadowRayBatch::Packet) >= alignof(RTCRay16));
static_assert(offsetof(ShadowRayBatch::Packet, ox) == offsetof(RTCRay16, org_x) &&
              offsetof(ShadowRayBatch::Packet, oy) == offsetof(RTCRay16, org_y) &&
              offsetof(ShadowRayBatch::Packet, oz) == offsetof(RTCRay16, org_z) &&
              offsetof(ShadowRayBatch::Packet, tnear) == offsetof(RTCRay16, tnear) &&
              offsetof(ShadowRayBatch::Packet, dx) == offsetof(RTCRay16, dir_x) &&
              offsetof(ShadowRayBatch::Packet, dy) == offsetof(RTCRay16, dir_y) &&
              offsetof(ShadowRayBatch::Packet, dz) == offsetof(RTCRay16, dir_z) &&
              offsetof(ShadowRayBatch::Packet, time) == offsetof(RTCRay16, time) &&
              offsetof(ShadowRayBatch::Packet, tfar) == offsetof(RTCRay16, tfar) &&
              offsetof(ShadowRayBatch::Packet, mask) == offsetof(RTCRay16, mask) &&
              offsetof(ShadowRayBatch::Packet, id) == offsetof(RTCRay16, id) &&
              offsetof(ShadowRayBatch::Packet, flags) == offsetof(RTCRay16, flags));

void ShadowRayBatch::reserve(size_t count) {
  const size_t n = (count + 15) / 16;
  if (packets.size() >= n) return;
  const size_t old = packets.size();
  packets.resize(n);
  for (size_t p = old; p < n; ++p)
    for (size_t i = 0; i < 16; ++i) {
      Packet& k = packets[p];
      k.tnear[i] = k.time[i] = 0.0f;
      k.mask[i] = 0xffffffffu;
      k.flags[i] = 0;
    }
}

ShadowRay ShadowRayBatch::ray(size_t i) const {
  const Packet& k = packets[i / 16];
  const size_t j = i % 16;
  return {vec3(k.ox[j], k.oy[j], k.oz[j]), vec3(k.dx[j], k.dy[j], k.dz[j]), k.tfar[j], ignored_group, k.tnear[j]};
}

void ShadowRayTracer::trace(ShadowRayBatch& rays, size_t count) const {
  Impl::Context context(true);
  const std::vector<uint16_t>& clear = rays.clear_of_main;
  for (size_t base = 0; base < count; base += 16) {
    ShadowRayBatch::Packet& packet = rays.packets[base / 16];
    alignas(64) int valid[16];
    bool any = false;
    for (size_t i = 0; i < 16; ++i) {
      valid[i] = base + i < count && packet.tfar[i] >= 0.0f ? -1 : 0;
      any = any | (valid[i] != 0);
      packet.id[i] = rays.ignored_group;
    }
    if (!any) continue;
    impl_->occluded16(valid, *reinterpret_cast<RTCRay16*>(&packet), context,
                      base / 16 < clear.size() ? clear[base / 16] : uint16_t(0));
  }
  rays.clear_of_main.clear();
}

}  // namespace lumen
