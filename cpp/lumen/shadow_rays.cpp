#include "shadow_rays.h"

#include <cmath>
#include <cstddef>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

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

RTCDevice device() {
  static RTCDevice dev = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    if (!d) throw std::runtime_error("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(d, record_error, nullptr);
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
                                 BvhQuality bvh_quality)
    : impl_(new Impl) {
  static std::mutex device_mutex;
  std::lock_guard<std::mutex> lock(device_mutex);
  RTCDevice dev = device();
  impl_->scene = rtcNewScene(dev);
  const RTCBuildQuality quality = bvh_quality == BvhQuality::medium ? RTC_BUILD_QUALITY_MEDIUM : RTC_BUILD_QUALITY_LOW;
  rtcSetSceneBuildQuality(impl_->scene, quality);
  // The triangles outside the groups as one geometry (the runs between groups), each group as
  // its own geometry with the pass-through filter.
  impl_->group_ids.resize(groups.size());
  size_t at = 0;
  for (size_t g = 0; g <= groups.size(); ++g) {
    size_t end = g < groups.size() ? groups[g].first : triangle_count;
    if (end > at) attach(dev, impl_->scene, positions, vertex_count, triangles, at, end - at, nullptr, quality);
    if (g == groups.size()) break;
    impl_->group_ids[g] = unsigned(g + 1);
    if (groups[g].count > 0)
      attach(dev, impl_->scene, positions, vertex_count, triangles, groups[g].first, groups[g].count,
             &impl_->group_ids[g], quality);
    at = groups[g].first + groups[g].count;
  }
  rtcCommitScene(impl_->scene);
  throw_if_error("building the shadow-ray BVH");
}

ShadowRayTracer::~ShadowRayTracer() {
  if (impl_->scene) rtcReleaseScene(impl_->scene);
}

void ShadowRayTracer::trace_single(const ShadowRay* rays, size_t count, uint8_t* visible) const {
#if LUMEN_EMBREE_MAJOR < 4
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
#endif
  for (size_t i = 0; i < count; ++i) {
    const ShadowRay& r = rays[i];
    RTCRay ray;
    ray.org_x = r.origin.x;
    ray.org_y = r.origin.y;
    ray.org_z = r.origin.z;
    ray.dir_x = r.direction.x;
    ray.dir_y = r.direction.y;
    ray.dir_z = r.direction.z;
    ray.tnear = 0.0f;
    ray.tfar = r.tfar;
    ray.time = 0.0f;
    ray.mask = 0xffffffffu;
    ray.id = r.ignored_group;
    ray.flags = 0;
#if LUMEN_EMBREE_MAJOR >= 4
    rtcOccluded1(impl_->scene, &ray, nullptr);
#else
    rtcOccluded1(impl_->scene, &context, &ray);
#endif
    visible[i] = ray.tfar >= 0.0f ? 1 : 0;
  }
}

void ShadowRayTracer::trace(const ShadowRay* rays, size_t count, uint8_t* visible) const {
#if LUMEN_EMBREE_MAJOR < 4
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
#endif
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
      packet.tnear[i] = 0.0f;
      packet.tfar[i] = r.tfar;
      packet.time[i] = 0.0f;
      packet.mask[i] = 0xffffffffu;
      packet.id[i] = r.ignored_group;
      packet.flags[i] = 0;
    }
#if LUMEN_EMBREE_MAJOR >= 4
    rtcOccluded16(valid, impl_->scene, &packet, nullptr);
#else
    rtcOccluded16(valid, impl_->scene, &context, &packet);
#endif
    // An occluded ray comes back with tfar = -inf.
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
  return {vec3(k.ox[j], k.oy[j], k.oz[j]), vec3(k.dx[j], k.dy[j], k.dz[j]), k.tfar[j], ignored_group};
}

void ShadowRayTracer::trace(ShadowRayBatch& rays, size_t count) const {
#if LUMEN_EMBREE_MAJOR < 4
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
#endif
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
    // (an occluded ray comes back with tfar = -inf)
    RTCRay16* ray16 = reinterpret_cast<RTCRay16*>(&packet);
#if LUMEN_EMBREE_MAJOR >= 4
    rtcOccluded16(valid, impl_->scene, ray16, nullptr);
#else
    rtcOccluded16(valid, impl_->scene, &context, ray16);
#endif
  }
}

}  // namespace lumen
