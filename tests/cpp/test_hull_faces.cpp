// Hull faces (hull_faces.h): every face of a convex solid is one, under rotation, scaling and
// translation (whose rounding leaves flat quads' corners a few ULPs off each other's planes);
// on dented spheres and a torus the tree's answer is the brute-force one face by face, and both
// kinds of faces occur (the test is not vacuous).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/gtc/matrix_transform.hpp>

#include "lumen/hull_faces.h"
#include "lumen/primitives.h"

using namespace lumen;

namespace {

Mesh transformed(Mesh m, const mat4& by) {
  for (vec3& p : m.positions) p = vec3(by * vec4(p, 1.0f));
  return m;
}

// Face by face over every vertex, in double, with the same tolerance.
std::vector<uint8_t> brute_force(const Mesh& m, double tolerance) {
  std::vector<uint8_t> hull(m.triangles.size(), 0);
  for (size_t t = 0; t < m.triangles.size(); ++t) {
    const dvec3 p0(m.positions[m.triangles[t].x]), p1(m.positions[m.triangles[t].y]), p2(m.positions[m.triangles[t].z]);
    const dvec3 cross = glm::cross(p1 - p0, p2 - p0);
    if (!(glm::length(cross) > 0.0)) continue;
    const dvec3 n = cross / glm::length(cross);
    bool behind = true;
    for (const vec3& v : m.positions) behind = behind && glm::dot(n, dvec3(v) - p0) <= tolerance;
    hull[t] = behind;
  }
  return hull;
}

Mesh torus(int around, int tube) {
  Mesh m;
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      const float u = 2.0f * glm::pi<float>() * float(i) / float(around), v = 2.0f * glm::pi<float>() * float(j) / float(tube);
      m.positions.push_back(vec3((1.0f + 0.4f * std::cos(v)) * std::cos(u), 0.4f * std::sin(v), (1.0f + 0.4f * std::cos(v)) * std::sin(u)));
    }
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      const auto at = [&](int a, int b) { return uint32_t((a % around) * tube + b % tube); };
      m.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j)});
      m.triangles.push_back({at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
    }
  return m;
}

}  // namespace

TEST(HullFaces, EveryFaceOfAConvexSolidIsOne) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int trial = 0; trial < 12; ++trial) {
    const mat4 by = glm::scale(glm::rotate(glm::translate(mat4(1.0f), vec3(40.0f * u(rng), 40.0f * u(rng), 40.0f * u(rng))),
                                           3.0f * u(rng), glm::normalize(vec3(u(rng), u(rng), u(rng)) + vec3(0.01f))),
                               vec3(1.5f + u(rng), 1.5f + u(rng), 1.5f + u(rng)));
    for (const Mesh& m : {transformed(make_box(), by), transformed(make_uv_sphere(16 << (trial % 4)), by)}) {
      const HullFaces hull = find_hull_faces(m.positions, m.triangles);
      ASSERT_EQ(hull.of_triangle.size(), m.triangles.size());
      for (uint8_t h : hull.of_triangle) ASSERT_EQ(h, 1);
      EXPECT_GT(hull.tolerance, 0.0);
    }
  }
}

TEST(HullFaces, DentedSpheresAndATorusAgreeWithBruteForce) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Mesh> meshes{torus(40, 16)};
  for (int trial = 0; trial < 6; ++trial) {
    Mesh m = make_uv_sphere(24 + 8 * trial);
    for (vec3& p : m.positions)
      if (u(rng) < 0.05f) p *= 0.8f + 0.2f * u(rng);  // (a dent; the seam's copies may differ)
    meshes.push_back(m);
  }
  for (const Mesh& m : meshes) {
    const HullFaces hull = find_hull_faces(m.positions, m.triangles);
    const std::vector<uint8_t> truth = brute_force(m, hull.tolerance);
    ASSERT_EQ(hull.of_triangle.size(), m.triangles.size());
    size_t on = 0;
    for (size_t t = 0; t < truth.size(); ++t) {
      ASSERT_EQ(hull.of_triangle[t], truth[t]) << "triangle " << t;
      on += truth[t];
    }
    EXPECT_GT(on, 0u);
    EXPECT_LT(on, truth.size());
  }
}

TEST(HullFaces, AFlatMeshHasThemAllAndOneTurnedInsideOutNone) {
  // (a flat mesh lies in each face's plane: nothing behind it can be met again, on either side)
  const Mesh flat = make_rectangle();
  EXPECT_EQ(find_hull_faces(flat.positions, flat.triangles).of_triangle, std::vector<uint8_t>(flat.triangles.size(), 1));
  Mesh inside_out = make_uv_sphere(32);
  for (uvec3& t : inside_out.triangles) std::swap(t.y, t.z);
  EXPECT_TRUE(find_hull_faces(inside_out.positions, inside_out.triangles).of_triangle.empty());
  EXPECT_TRUE(find_hull_faces({}, {}).of_triangle.empty());
}
