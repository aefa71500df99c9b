// Shadow rays through Embree (shadow_rays.h): what a ray between two points finds, the triangle
// groups that rays of their own light pass through, and the same answers from every way of
// tracing them, from both BVH qualities, and with a planar occluder in a BVH of its own.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "lumen/shadow_rays.h"

using namespace lumen;

namespace {

// A unit square in the plane z = 0 (two triangles), and the padding element Embree reads past.
struct Square {
  std::vector<vec3> positions{{-0.5f, -0.5f, 0.0f}, {0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.0f}, {-0.5f, 0.5f, 0.0f},
                              {0.0f, 0.0f, 0.0f}};
  std::vector<uvec3> triangles{{0, 1, 2}, {0, 2, 3}};
};

ShadowRay between(vec3 from, vec3 to, uint32_t group = 0) {
  const vec3 d = to - from;
  return {from, glm::normalize(d), glm::length(d), group};
}

// Ray r as ray k of a batch.
void put(ShadowRayBatch& batch, size_t k, const ShadowRay& r) {
  *batch.ox(k) = r.origin.x, *batch.oy(k) = r.origin.y, *batch.oz(k) = r.origin.z;
  *batch.dx(k) = r.direction.x, *batch.dy(k) = r.direction.y, *batch.dz(k) = r.direction.z;
  *batch.tfar(k) = r.tfar;
}

}  // namespace

TEST(ShadowRays, ASquareHidesWhatIsBehindItAndNothingBeside) {
  Square s;
  const ShadowRayTracer tracer(s.positions.data(), 4, s.triangles.data(), 2);
  const std::vector<ShadowRay> rays{
      between({0.0f, 0.0f, -1.0f}, {0.0f, 0.0f, 1.0f}),    // through its centre
      between({0.4f, -0.3f, 1.0f}, {0.4f, -0.3f, -2.0f}),  // through it, the other way
      between({0.7f, 0.0f, -1.0f}, {0.7f, 0.0f, 1.0f}),    // beside it
      between({0.0f, 0.0f, -1.0f}, {0.0f, 0.0f, -0.1f}),   // short of it
  };
  std::vector<uint8_t> visible(rays.size(), 7);
  tracer.trace(rays.data(), rays.size(), visible.data());
  EXPECT_EQ(visible, (std::vector<uint8_t>{0, 0, 1, 1}));
  tracer.trace_single(rays.data(), rays.size(), visible.data());
  EXPECT_EQ(visible, (std::vector<uint8_t>{0, 0, 1, 1}));
}

TEST(ShadowRays, AGroupsOwnRaysPassThroughIt) {
  Square s;
  const ShadowRayTracer tracer(s.positions.data(), 4, s.triangles.data(), 2, {{0, 2}});  // group 1
  const std::vector<ShadowRay> rays{between({0.0f, 0.0f, -1.0f}, {0.0f, 0.0f, 1.0f}, 0),
                                    between({0.0f, 0.0f, -1.0f}, {0.0f, 0.0f, 1.0f}, 1),
                                    between({0.0f, 0.0f, -1.0f}, {0.0f, 0.0f, 1.0f}, 2)};
  std::vector<uint8_t> visible(rays.size());
  tracer.trace(rays.data(), rays.size(), visible.data());
  EXPECT_EQ(visible, (std::vector<uint8_t>{0, 1, 0}));
}

// 300 random triangles in a cube and 4000 rays between random points (a quarter through a group
// of 50 of them): both BVH builds, and packets, batches and single rays, give the same answers,
// with occluded and visible rays among them. (renderer.cpp rebuilds a BVH at medium quality: the
// images stay the same to the bit.)
TEST(ShadowRays, EveryWayOfTracingAndEitherBvhGivesTheSameAnswers) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto point = [&] { return vec3(u(rng), u(rng), u(rng)); };
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
  for (uint32_t t = 0; t < 300; ++t) {
    const vec3 c = point();
    for (int k = 0; k < 3; ++k) positions.push_back(c + 0.15f * point());
    triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  positions.emplace_back(0.0f);  // (the padding element)
  const size_t vertices = positions.size() - 1;
  const std::vector<TriangleGroup> groups{{100, 50}};
  std::vector<ShadowRay> rays;
  for (int i = 0; i < 4000; ++i) rays.push_back(between(point(), point(), i % 4 == 0 ? 1u : 0u));

  const ShadowRayTracer low(positions.data(), vertices, triangles.data(), triangles.size(), groups, BvhQuality::low);
  const ShadowRayTracer medium(positions.data(), vertices, triangles.data(), triangles.size(), groups,
                               BvhQuality::medium);
  std::vector<uint8_t> packets(rays.size()), single(rays.size()), refined(rays.size());
  low.trace(rays.data(), rays.size(), packets.data());
  low.trace_single(rays.data(), rays.size(), single.data());
  medium.trace(rays.data(), rays.size(), refined.data());
  EXPECT_EQ(packets, single);
  EXPECT_EQ(packets, refined);
  size_t visible = 0;
  for (uint8_t v : packets) visible += v;
  EXPECT_GT(visible, rays.size() / 10);
  EXPECT_LT(visible, rays.size() * 9 / 10);

  // The same rays as a batch: tfar < 0 where occluded (and where not traced: none here).
  for (uint32_t group : {0u, 1u}) {
    ShadowRayBatch batch;
    batch.reserve(rays.size());
    batch.ignored_group = group;
    std::vector<size_t> index;
    for (size_t i = 0; i < rays.size(); ++i) {
      if (rays[i].ignored_group != group) continue;
      put(batch, index.size(), rays[i]);
      index.push_back(i);
    }
    medium.trace(batch, index.size());
    for (size_t k = 0; k < index.size(); ++k) EXPECT_EQ(batch.tfar_of(k) >= 0.0f, packets[index[k]] == 1) << k;
  }
}

// A floor (a planar occluder, in a BVH of its own) under 200 random triangles: a tracer told of
// it gives every ray the answer of one that is not, through packets, batches and single rays:
// rays from the floor up (as its own samples' rays leave it, a few hundred ulps above), from
// just under it, across it, along it, and toward a light at infinity.
TEST(ShadowRays, APlanarOccluderInItsOwnBvhChangesNoAnswer) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), log_gap(-6.0f, 0.0f);
  auto point = [&] { return vec3(u(rng), u(rng), u(rng)); };
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
  for (uint32_t t = 0; t < 200; ++t) {
    const vec3 c = point() + vec3(0.0f, 1.2f, 0.0f);
    for (int k = 0; k < 3; ++k) positions.push_back(c + 0.2f * point());
    triangles.push_back({3 * t, 3 * t + 1, 3 * t + 2});
  }
  const float y = -0.4f;  // the floor, tilted a little
  const uint32_t f = uint32_t(positions.size());
  for (vec2 c : {vec2(-3, -3), vec2(3, -3), vec2(3, 3), vec2(-3, 3)}) positions.emplace_back(c.x, y + 0.01f * c.x, c.y);
  triangles.push_back({f, f + 2, f + 1}), triangles.push_back({f, f + 3, f + 2});
  positions.emplace_back(0.0f);  // (the padding element)
  const size_t vertices = positions.size() - 1;
  const std::vector<TriangleGroup> objects{{0, 200}, {200, 2}};
  std::vector<ShadowRay> rays;
  for (int i = 0; i < 4000; ++i) {
    const vec2 at(2.5f * u(rng), 2.5f * u(rng));
    const float floor_y = y + 0.01f * at.x;
    const float gap = (i % 4 == 0 ? -1.0f : 1.0f) * std::pow(10.0f, log_gap(rng));
    const vec3 from(at.x, floor_y + gap, at.y);
    if (i % 7 == 0) {  // toward a light at infinity, up or down
      const vec3 d = glm::normalize(point() + vec3(0.0f, i % 2 ? 1.0f : -0.2f, 0.0f));
      rays.push_back({from, d, INFINITY, 0u});
    } else {
      rays.push_back(between(from, i % 5 == 0 ? vec3(3.0f * u(rng), y, 3.0f * u(rng)) : 3.0f * point() + vec3(0, 1.5f, 0)));
    }
  }
  const ShadowRayTracer plain(positions.data(), vertices, triangles.data(), triangles.size());
  const ShadowRayTracer culled(positions.data(), vertices, triangles.data(), triangles.size(), {}, BvhQuality::low,
                               objects);
  EXPECT_EQ(plain.planar_occluders(), 0u);
  EXPECT_EQ(culled.planar_occluders(), 1u);  // (the random triangles are not planar)
  std::vector<uint8_t> want(rays.size()), packets(rays.size()), single(rays.size());
  plain.trace(rays.data(), rays.size(), want.data());
  culled.trace(rays.data(), rays.size(), packets.data());
  culled.trace_single(rays.data(), rays.size(), single.data());
  EXPECT_EQ(packets, want);
  EXPECT_EQ(single, want);
  ShadowRayBatch batch;
  batch.reserve(rays.size());
  for (size_t k = 0; k < rays.size(); ++k) put(batch, k, rays[k]);
  culled.trace(batch, rays.size());
  size_t differ = 0, visible = 0;
  for (size_t k = 0; k < rays.size(); ++k) differ += (batch.tfar_of(k) >= 0.0f) != (want[k] == 1), visible += want[k];
  EXPECT_EQ(differ, 0u);
  EXPECT_GT(visible, rays.size() / 5);  // (both kinds of answer among them)
  EXPECT_LT(visible, rays.size() * 4 / 5);
}

// A tracer's bytes are what Embree's memory monitor counted for its BVH (and its own few): they
// grow with the triangles, about in proportion, and a tracer built while another is alive counts
// only its own.
TEST(ShadowRays, ATracersBytesAreItsBvhsAndGrowWithItsTriangles) {
  // A height field of n x n quads (2n² triangles), random heights.
  const auto field = [](int n, std::vector<vec3>& p, std::vector<uvec3>& t) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> height(0.0f, 0.1f);
    for (int y = 0; y <= n; ++y)
      for (int x = 0; x <= n; ++x) p.push_back({float(x) / float(n), float(y) / float(n), height(rng)});
    p.push_back(vec3(0.0f));  // (the padding)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const uint32_t a = uint32_t(y * (n + 1) + x), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
        t.push_back({a, b, d}), t.push_back({a, d, c});
      }
  };
  std::vector<vec3> p1, p4;
  std::vector<uvec3> t1, t4;
  field(100, p1, t1), field(200, p4, t4);
  const auto tracer = [](const std::vector<vec3>& p, const std::vector<uvec3>& t) {
    return std::make_unique<ShadowRayTracer>(p.data(), p.size() - 1, t.data(), t.size());
  };
  const size_t large_alone = tracer(p4, t4)->bytes();
  const auto small = tracer(p1, t1);
  const auto large = tracer(p4, t4);  // (while `small` is alive)
  const double per_small = double(small->bytes()) / double(t1.size());
  const double per_large = double(large->bytes()) / double(t4.size());
  // (a BVH of triangles holds at least their vertices, 36 B, and at most a few times as much)
  EXPECT_GE(per_small, 36.0);
  EXPECT_LE(per_small, 400.0);
  EXPECT_NEAR(per_large / per_small, 1.0, 0.3) << per_small << " B against " << per_large << " B a triangle";
  EXPECT_NEAR(double(large->bytes()) / double(large_alone), 1.0, 0.02);
}
