// Shadow-ray origins (ray_offset.h): Wächter & Binder's offset along the geometric normal (and
// its SIMD twin in light_group.h), and Hanika's terminator-safe lift of the shading point.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "lumen/light_group.h"
#include "lumen/ray_offset.h"

using namespace lumen;

namespace {

vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (;;) {
    vec3 v(g(rng), g(rng), g(rng));
    float l = glm::length(v);
    if (l > 1e-3f) return v / l;
  }
}

}  // namespace

// Random points of magnitude 1e-3 … 1e4 and random normals: the origin moves to the side the
// normal points to, by a distance small next to the point's magnitude.
TEST(RayOffset, MovesToTheNormalSideBySmallDistance) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> log_mag(-3.0f, 4.0f);
  int wrong_side = 0, too_far = 0;
  double worst_ratio = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const vec3 p = random_unit(rng) * std::pow(10.0f, log_mag(rng));
    const vec3 n = random_unit(rng);
    const vec3 out = offset_ray_origin(p, n);
    const dvec3 d = dvec3(out) - dvec3(p);
    const double along = glm::dot(d, dvec3(n));
    const double scale = std::max(double(glm::length(p)), 1.0);
    if (!(along > 0.0)) ++wrong_side;
    if (!(glm::length(d) < 1e-4 * scale)) ++too_far;
    worst_ratio = std::max(worst_ratio, glm::length(d) / scale);
    for (int k = 0; k < 3; ++k) ASSERT_TRUE(std::isfinite(out[k]));
  }
  EXPECT_EQ(wrong_side, 0);
  EXPECT_EQ(too_far, 0) << "worst |out - p| / max(|p|, 1) = " << worst_ratio;
}

// Each coordinate moves in the direction of its normal component (never against it).
TEST(RayOffset, EachCoordinateMovesWithTheNormal) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> log_mag(-3.0f, 4.0f);
  for (int i = 0; i < 100000; ++i) {
    const vec3 p = random_unit(rng) * std::pow(10.0f, log_mag(rng));
    const vec3 n = random_unit(rng);
    const vec3 out = offset_ray_origin(p, n);
    for (int k = 0; k < 3; ++k) {
      const double dk = double(out[k]) - double(p[k]);
      ASSERT_GE(dk * n[k], 0.0) << "p " << p[k] << " n " << n[k];
    }
  }
}

// Axis-aligned normals: 256 float ULPs of the coordinate (here 3 ∈ [2, 4): ULP 2⁻²², so 2⁻¹⁴), or
// 1/65536 for coordinates below 1/32; the other coordinates do not move.
TEST(RayOffset, AxisAlignedSteps) {
  const vec3 z(0, 0, 1);
  vec3 out = offset_ray_origin(vec3(5.0f, -7.0f, 3.0f), z);
  EXPECT_EQ(out.x, 5.0f);
  EXPECT_EQ(out.y, -7.0f);
  EXPECT_EQ(out.z, 3.0f + std::ldexp(1.0f, -14));
  out = offset_ray_origin(vec3(5.0f, -7.0f, -3.0f), z);
  EXPECT_EQ(out.z, -3.0f + std::ldexp(1.0f, -14));
  out = offset_ray_origin(vec3(5.0f, -7.0f, 3.0f), -z);
  EXPECT_EQ(out.z, 3.0f - std::ldexp(1.0f, -14));
  out = offset_ray_origin(vec3(0.0f, 0.0f, 0.0f), z);
  EXPECT_EQ(out, vec3(0.0f, 0.0f, 1.0f / 65536.0f));
  out = offset_ray_origin(vec3(0.01f, 0.0f, -0.01f), vec3(-1, 0, 0));
  EXPECT_EQ(out, vec3(0.01f - 1.0f / 65536.0f, 0.0f, -0.01f));
  // Large coordinates: the step grows with the ULP (relative ≈ 256 · 2⁻²³ ≈ 3e-5).
  out = offset_ray_origin(vec3(0.0f, 3000.0f, 0.0f), vec3(0, 1, 0));
  EXPECT_GT(out.y - 3000.0f, 0.0f);
  EXPECT_LT(out.y - 3000.0f, 3000.0f * 1e-4f);
  EXPECT_EQ(out.y, 3000.0f + 256.0f * std::ldexp(1.0f, 11 - 23));
}

// A triangle whose normals all equal its face normal is not moved (the shading point is on it).
TEST(RayOffset, TerminatorLeavesFlatTriangleUnchanged) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  // In the plane z = 2 with n = +z: p.z = 2 exactly, so the test is exact.
  const vec3 pv[3] = {{-1.0f, -0.5f, 2.0f}, {1.5f, 0.0f, 2.0f}, {0.0f, 1.2f, 2.0f}};
  const vec3 nz[3] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  for (int i = 0; i < 1000; ++i) {
    float a = u(rng), b = u(rng);
    if (a + b > 1.0f) a = 1.0f - a, b = 1.0f - b;
    const vec3 bary(1.0f - a - b, a, b);
    vec3 p = bary.x * pv[0] + bary.y * pv[1] + bary.z * pv[2];
    p.z = 2.0f;
    ASSERT_EQ(terminator_safe_point(p, pv, nz, bary), p);
  }
  // A tilted triangle: unchanged up to the rounding of p onto its plane.
  const vec3 tv[3] = {{0.3f, -1.0f, 4.0f}, {2.0f, 0.5f, 3.0f}, {-0.7f, 1.1f, 5.5f}};
  const vec3 ng = glm::normalize(glm::cross(tv[1] - tv[0], tv[2] - tv[0]));
  const vec3 nt[3] = {ng, ng, ng};
  for (int i = 0; i < 1000; ++i) {
    float a = u(rng), b = u(rng);
    if (a + b > 1.0f) a = 1.0f - a, b = 1.0f - b;
    const vec3 bary(1.0f - a - b, a, b);
    const vec3 p = bary.x * tv[0] + bary.y * tv[1] + bary.z * tv[2];
    const vec3 q = terminator_safe_point(p, tv, nt, bary);
    ASSERT_LT(glm::distance(p, q), 1e-6f * 6.0f);
  }
}

// With vertex normals tilted away from the face normal (a convex, curved surface), the point is
// lifted outward only: never below the triangle's plane, never moved when it is already above
// every vertex's tangent plane.
TEST(RayOffset, TerminatorOnlyMovesOutward) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), c(-2.0f, 2.0f), tilt(-0.6f, 0.6f);
  for (int i = 0; i < 20000; ++i) {
    vec3 pv[3];
    for (vec3& v : pv) v = vec3(c(rng), c(rng), c(rng));
    vec3 ng = glm::cross(pv[1] - pv[0], pv[2] - pv[0]);
    if (glm::length(ng) < 1e-2f) continue;
    ng = glm::normalize(ng);
    vec3 nv[3];
    for (vec3& n : nv) n = glm::normalize(ng + tilt(rng) * random_unit(rng));
    float a = u(rng), b = u(rng);
    if (a + b > 1.0f) a = 1.0f - a, b = 1.0f - b;
    const vec3 bary(1.0f - a - b, a, b);
    const vec3 p = bary.x * pv[0] + bary.y * pv[1] + bary.z * pv[2];
    const vec3 q = terminator_safe_point(p, pv, nv, bary);
    ASSERT_GE(glm::dot(q - p, ng), -1e-6f) << i;
    // The displacement is a non-negative blend of the vertex normals: along each n_i it is the
    // sum of b_i·max(0, -d_i) terms. Recompute it in double.
    dvec3 expect(0.0);
    for (int k = 0; k < 3; ++k) {
      double d = glm::dot(dvec3(p) - dvec3(pv[k]), dvec3(nv[k]));
      if (d < 0.0) expect -= double(bary[k]) * d * dvec3(nv[k]);
    }
    ASSERT_LT(glm::distance(dvec3(q) - dvec3(p), expect), 1e-5) << i;
  }
  // Above every tangent plane: not moved.
  const vec3 pv[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const vec3 nv[3] = {glm::normalize(vec3(1, 1, 1)), glm::normalize(vec3(-1, 0, 1)), glm::normalize(vec3(0, -1, 1))};
  // Concave normals (tilted inward): p is above their tangent planes.
  const vec3 p(0.25f, 0.25f, 0.0f), b(0.5f, 0.25f, 0.25f);
  EXPECT_GE(glm::dot(p - pv[0], nv[0]), 0.0f);
  EXPECT_GE(glm::dot(p - pv[1], nv[1]), 0.0f);
  EXPECT_GE(glm::dot(p - pv[2], nv[2]), 0.0f);
  EXPECT_EQ(terminator_safe_point(p, pv, nv, b), p);
}

// On a sphere facet (normals = positions), the lifted point is nearer the sphere than the flat
// point, and outward: |q| ≥ |p|.
TEST(RayOffset, TerminatorLiftsTowardTheSphere) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 5000; ++i) {
    const vec3 c = random_unit(rng);
    const float size = 0.01f + 0.3f * u(rng);  // facet size, radians
    vec3 pv[3];
    for (vec3& v : pv) v = glm::normalize(c + size * random_unit(rng));
    if (glm::length(glm::cross(pv[1] - pv[0], pv[2] - pv[0])) < 1e-4f * size * size) continue;
    float a = u(rng), b = u(rng);
    if (a + b > 1.0f) a = 1.0f - a, b = 1.0f - b;
    const vec3 bary(1.0f - a - b, a, b);
    const vec3 p = bary.x * pv[0] + bary.y * pv[1] + bary.z * pv[2];
    const vec3 q = terminator_safe_point(p, pv, pv, bary);
    ASSERT_GE(glm::length(q), glm::length(p) - 1e-6f) << i;
    ASSERT_LE(std::fabs(glm::length(q) - 1.0f), std::fabs(glm::length(p) - 1.0f) + 1e-6f) << i;
  }
}

// light_group.h's offset_ray_coordinates(), in SIMD lanes, gives offset_ray_coordinate()'s bits:
// random coordinates of both signs from 1e-6 to 1e6 (across the absolute step's threshold 1/32),
// ±0 and the threshold itself, with random normal components and ±1, 0.
TEST(RayOffset, TheLanesOffsetAsTheScalarDoes) {
  using simd::floats;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> log_mag(-6.0f, 6.0f), unit(-1.0f, 1.0f);
  std::vector<float> p, n;
  for (float special : {0.0f, -0.0f, kOffsetOrigin, -kOffsetOrigin, std::nextafter(kOffsetOrigin, 0.0f)})
    for (float c : {1.0f, -1.0f, 0.0f, 0.3f}) p.push_back(special), n.push_back(c);
  for (int i = 0; i < 20000; ++i) {
    p.push_back((rng() & 1 ? -1.0f : 1.0f) * std::pow(10.0f, log_mag(rng)));
    n.push_back(i % 7 == 0 ? float(int(rng() % 3) - 1) : unit(rng));
  }
  while (p.size() % floats::size()) p.push_back(1.0f), n.push_back(1.0f);
  size_t differ = 0;
  for (size_t i = 0; i < p.size(); i += floats::size()) {
    alignas(64) float out[simd::kMaxWidth];
    simd::store(offset_ray_coordinates(simd::load(&p[i]), simd::load(&n[i])), out);
    for (size_t j = 0; j < floats::size(); ++j) {
      const float want = offset_ray_coordinate(p[i + j], n[i + j]);
      if (std::memcmp(&want, &out[j], sizeof want) != 0 && ++differ <= 5)
        ADD_FAILURE() << "p " << p[i + j] << " n " << n[i + j] << ": lanes " << out[j] << ", scalar " << want;
    }
  }
  EXPECT_EQ(differ, 0u);
}
