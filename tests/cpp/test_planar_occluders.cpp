// Planar occluders (planar_occluders.h): which runs of triangles are planar, and that a segment
// the test lets pass truly stays off the plane's triangles, checked in double over random
// segments near, along and through rotated squares; and that it lets most segments on one side
// pass (the test is not vacuous).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "lumen/planar_occluders.h"

using namespace lumen;

namespace {

// A square of side 2·size about `centre`, rotated by `rotation`, as two triangles (and a curved
// variant: its centre lifted by `bulge` along its normal, as four triangles).
struct Patch {
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
};

Patch square(const mat4& rotation, vec3 centre, float size, float bulge = 0.0f) {
  Patch p;
  for (vec2 c : {vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, 1)})
    p.positions.push_back(centre + vec3(rotation * vec4(size * c.x, size * c.y, 0.0f, 0.0f)));
  if (bulge == 0.0f) {
    p.triangles = {{0, 1, 2}, {0, 2, 3}};
  } else {
    p.positions.push_back(centre + vec3(rotation * vec4(0.0f, 0.0f, bulge, 0.0f)));
    p.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  }
  return p;
}

// Whether the segment o → e crosses (or touches) one of the patch's triangles, in double.
bool segment_touches(const Patch& p, dvec3 o, dvec3 e) {
  for (const uvec3& t : p.triangles) {
    const dvec3 a(p.positions[t.x]), b(p.positions[t.y]), c(p.positions[t.z]);
    const dvec3 n = glm::normalize(glm::cross(b - a, c - a));
    const double s0 = glm::dot(n, o - a), s1 = glm::dot(n, e - a);
    if ((s0 > 0.0) == (s1 > 0.0) && s0 != 0.0 && s1 != 0.0) continue;  // does not cross this plane
    const double t01 = s0 / (s0 - s1);
    const dvec3 q = o + t01 * (e - o);  // where it crosses: inside the triangle?
    const dvec3 w0 = glm::cross(b - a, q - a), w1 = glm::cross(c - b, q - b), w2 = glm::cross(a - c, q - c);
    if (glm::dot(w0, n) >= 0.0 && glm::dot(w1, n) >= 0.0 && glm::dot(w2, n) >= 0.0) return true;
  }
  return false;
}

}  // namespace

TEST(PlanarOccluders, APlaneIsFoundAndACurvedPatchIsNot) {
  const mat4 r = glm::rotate(mat4(1.0f), 0.7f, glm::normalize(vec3(1.0f, 2.0f, 3.0f)));
  const Patch flat = square(r, vec3(3.0f, -2.0f, -9.0f), 5.0f);
  const auto p = fit_planar_occluder(flat.positions.data(), flat.triangles.data(), 0, 2);
  ASSERT_TRUE(p.has_value());
  const vec3 n = vec3(r * vec4(0, 0, 1, 0));
  EXPECT_NEAR(std::fabs(p->nx * n.x + p->ny * n.y + p->nz * n.z), 1.0, 1e-6);
  EXPECT_LT(p->thickness, 1e-5f);  // (float vertices, 10 units across)
  EXPECT_GE(p->radius, 5.0f * std::sqrt(2.0f));
  const Patch curved = square(r, vec3(3.0f, -2.0f, -9.0f), 5.0f, 0.01f);
  EXPECT_FALSE(fit_planar_occluder(curved.positions.data(), curved.triangles.data(), 0, 4).has_value());
  const Patch none = square(r, vec3(0.0f), 0.0f);  // (no area)
  EXPECT_FALSE(fit_planar_occluder(none.positions.data(), none.triangles.data(), 0, 2).has_value());
}

TEST(PlanarOccluders, ASegmentLetPassNeverTouchesTheTriangles) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), log_gap(-7.0f, 0.0f);
  size_t passed = 0, apart = 0, wrong = 0;
  using one = simd::stdx::simd<float, simd::stdx::simd_abi::scalar>;
  for (int patch = 0; patch < 20; ++patch) {
    const mat4 r = glm::rotate(mat4(1.0f), 3.0f * u(rng), glm::normalize(vec3(u(rng), u(rng), u(rng)) + 0.01f));
    const vec3 centre = 10.0f * vec3(u(rng), u(rng), u(rng));
    const float size = 4.0f + 3.0f * u(rng);
    const Patch sq = square(r, centre, size);
    const auto p = fit_planar_occluder(sq.positions.data(), sq.triangles.data(), 0, 2);
    ASSERT_TRUE(p.has_value());
    const vec3 n = vec3(r * vec4(0, 0, 1, 0)), a = vec3(r * vec4(1, 0, 0, 0)), b = vec3(r * vec4(0, 1, 0, 0));
    for (int i = 0; i < 5000; ++i) {
      // An origin over (or beside) the square, at a gap from 1e-7 to 1 on either side; a ray
      // toward a point light or along a direction, that may cross the plane.
      const float side = i % 3 == 0 ? -1.0f : 1.0f, gap = side * std::pow(10.0f, log_gap(rng));
      const vec3 o = centre + 1.5f * size * (u(rng) * a + u(rng) * b) + gap * n;
      const vec3 d = glm::normalize(vec3(u(rng), u(rng), u(rng)) + (i % 2 ? 0.8f : 0.0f) * side * n);
      const bool directional = i % 5 == 0;
      const float tfar = directional ? INFINITY : 30.0f * (0.5f + 0.5f * u(rng));
      const Segments<one> s = shadow_segments(one(o.x), one(o.y), one(o.z), one(d.x), one(d.y), one(d.z), one(tfar),
                                              vec3(p->cx, p->cy, p->cz), p->radius);
      if (!segments_miss(*p, s)[0]) continue;
      ++passed;
      const dvec3 end = dvec3(o) + double(directional ? 1e4f : tfar) * dvec3(d);
      if (segment_touches(sq, dvec3(o), end)) ++wrong;
      apart += std::fabs(gap) > 1e-3f;
    }
  }
  EXPECT_EQ(wrong, 0u);
  EXPECT_GT(passed, 30000u);  // of 100,000: most segments that do not cross the plane
  EXPECT_GT(apart, 20000u);
}
