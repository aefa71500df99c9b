// Shadow rays through Embree: the only file that calls Embree (3.13 or 4; the two APIs differ in
// headers and in the arguments of the ray queries, and the difference stays in shadow_rays.cpp).
// The BVH is built over the frame's view-space triangles, shared with the vertex stage (no copy).
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "types.h"

namespace lumen {

struct ShadowRay {
  vec3 origin;     // already offset off the surface (ray_offset.h)
  vec3 direction;  // unit, toward the light
  float tfar;      // distance to the light (infinity for a directional light)
  uint32_t ignored_group = 0;  // 1 + the index of a triangle group this ray passes through
  float tnear = 0.0f;          // where it starts being traced through the main BVH (own_ball.h)
};

// Shadow rays in packets of 16, as the batched lights make them (shading.cpp), in the layout of
// Embree's RTCRay16 (which shadow_rays.cpp checks), so that a packet is traced where it lies:
// ray i, lane i % 16 of packet i / 16, is traced where its tfar >= 0, from its tnear through the
// main BVH (and from 0 through the planar occluders'), and comes back with tfar < 0 where it is
// occluded (or was not traced). A SIMD group of rays stored from ray i stays in one
// packet when its width divides 16 and i. The packets only grow.
struct ShadowRayBatch {
  struct alignas(64) Packet {
    float ox[16], oy[16], oz[16], tnear[16], dx[16], dy[16], dz[16], time[16], tfar[16];
    uint32_t mask[16], id[16], flags[16];
  };
  std::vector<Packet> packets;
  uint32_t ignored_group = 0;  // of every ray (ShadowRay::ignored_group)
  // Per packet, the lanes known to meet nothing in the main BVH (ball_shadows.h), which only the
  // planar occluders' is asked for; read by the next trace(), which empties it.
  std::vector<uint16_t> clear_of_main;
  void reserve(size_t count);  // room for `count` rays
  float* ox(size_t i) { return &packets[i / 16].ox[i % 16]; }
  float* oy(size_t i) { return &packets[i / 16].oy[i % 16]; }
  float* oz(size_t i) { return &packets[i / 16].oz[i % 16]; }
  float* dx(size_t i) { return &packets[i / 16].dx[i % 16]; }
  float* dy(size_t i) { return &packets[i / 16].dy[i % 16]; }
  float* dz(size_t i) { return &packets[i / 16].dz[i % 16]; }
  float* tnear(size_t i) { return &packets[i / 16].tnear[i % 16]; }
  float* tfar(size_t i) { return &packets[i / 16].tfar[i % 16]; }
  float tfar_of(size_t i) const { return packets[i / 16].tfar[i % 16]; }
  ShadowRay ray(size_t i) const;  // (with the batch's group)
};

// A run of triangles that some rays pass through: an area light's own surface, which must not
// shadow the light's own samples (it would, where the tessellation cuts inside the true shape).
struct TriangleGroup {
  size_t first, count;
  bool operator==(const TriangleGroup& o) const { return first == o.first && count == o.count; }
};

// How the BVH is built: `low`, Embree's Morton-code builder, fast to build; `medium`, its binned
// SAH builder, 1.2-2.4 times as long to build for rays 11-14% faster (the bench's scene, 11k to
// 1M triangles, 2 cores). The same rays find the same answers through either.
enum class BvhQuality { low, medium };

class ShadowRayTracer {
 public:
  // `positions` must hold vertex_count + 1 elements (Embree reads 16 bytes per vertex) and stay
  // alive as long as the tracer. `objects`: runs of triangles outside the groups (the scene's
  // objects) that may be planar occluders (planar_occluders.h): those that are go into a BVH of
  // their own, which a ray passes through only where it may meet them.
  ShadowRayTracer(const vec3* positions, size_t vertex_count, const uvec3* triangles,
                  size_t triangle_count, const std::vector<TriangleGroup>& groups = {},
                  BvhQuality quality = BvhQuality::low, const std::vector<TriangleGroup>& objects = {});
  size_t planar_occluders() const;  // how many of `objects` were
  size_t bytes() const;  // the memory it holds: Embree's BVHs (its device's memory monitor) and its own
  bool in_planar_bvh(size_t first_triangle) const;  // whether the object starting there is one
  ~ShadowRayTracer();
  ShadowRayTracer(const ShadowRayTracer&) = delete;
  ShadowRayTracer& operator=(const ShadowRayTracer&) = delete;

  // visible[i] = 1 when nothing lies between rays[i].origin and rays[i].tfar, else 0. Rays are
  // traced in packets of 16; give them in a coherent order (neighbouring pixels together).
  void trace(const ShadowRay* rays, size_t count, uint8_t* visible) const;
  // The same for a batch: its first `count` rays, 16 consecutive ones per packet.
  void trace(ShadowRayBatch& rays, size_t count) const;
  // One ray at a time through rtcOccluded1, for comparison with the packets.
  void trace_single(const ShadowRay* rays, size_t count, uint8_t* visible) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lumen
