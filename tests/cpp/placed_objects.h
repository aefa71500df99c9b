// Test scenes of meshes placed one after another in view space, as the vertex stage lays out a
// frame's objects, with what the renderer finds for their own balls (renderer.cpp's
// find_own_balls), and a segment test in double (test_own_ball.cpp, test_ball_shadows.cpp).
#pragma once
#include <cmath>
#include <deque>
#include <memory>
#include <vector>

#include "lumen/hull_faces.h"
#include "lumen/mesh.h"
#include "lumen/own_ball.h"
#include "lumen/shadow_rays.h"

namespace lumen {

// Meshes placed one after another, as the vertex stage lays out a frame's objects, with their
// clearance and transforms as the renderer finds them (renderer.cpp's find_own_balls).
struct Placed {
  std::deque<Mesh> meshes;
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
  std::vector<size_t> first{0};
  std::vector<float> clearance;
  std::vector<OwnBallObject> objects;
  std::vector<uint8_t> hull_face;
  void add(const Mesh& m, const mat4& by) {
    const Mesh& mesh = meshes.emplace_back(m);
    const uint32_t base = uint32_t(positions.size());
    for (const vec3& p : m.positions) positions.push_back(vec3(by * vec4(p, 1.0f)));
    for (const uvec3& t : m.triangles) triangles.push_back(t + base);
    const HullFaces faces = find_hull_faces(m.positions, m.triangles);
    const dmat3 a(by);
    const double stretch = std::sqrt(glm::dot(a[0], a[0]) + glm::dot(a[1], a[1]) + glm::dot(a[2], a[2]));
    const double rounding = std::ldexp(stretch * std::sqrt(3.0) * std::ldexp(faces.tolerance, 20) + glm::length(dvec3(by[3])), -21);
    clearance.push_back(faces.of_triangle.empty() ? -1.0f : float(stretch * faces.tolerance + 4.0 * rounding));
    objects.push_back({&mesh, first.back(), dmat4(by), glm::transpose(glm::inverse(a))});
    hull_face.insert(hull_face.end(), faces.of_triangle.begin(), faces.of_triangle.end());
    first.push_back(triangles.size());
    hull_face.resize(triangles.size(), 0);
  }
};

// The scene in a tracer as the renderer builds one (each object a run; the planar ones in a BVH
// of their own), and its objects' balls (without inner balls).
struct PlacedTracer {
  std::vector<vec3> padded;  // the positions and the element Embree reads past them
  std::unique_ptr<ShadowRayTracer> tracer;
  std::vector<OwnBall> balls;
  explicit PlacedTracer(const Placed& s) : padded(s.positions) {
    padded.push_back(vec3(0.0f));
    std::vector<TriangleGroup> runs;
    for (size_t o = 0; o + 1 < s.first.size(); ++o) runs.push_back({s.first[o], s.first[o + 1] - s.first[o]});
    tracer = std::make_unique<ShadowRayTracer>(padded.data(), s.positions.size(), s.triangles.data(),
                                               s.triangles.size(), std::vector<TriangleGroup>{}, BvhQuality::low, runs);
    std::vector<uint8_t> in_bvh;
    for (const TriangleGroup& r : runs) in_bvh.push_back(!tracer->in_planar_bvh(r.first));
    balls = own_balls(s.positions, s.triangles, s.first, s.clearance, in_bvh);
  }
};

// Whether the segment o → e touches one of the triangles [0, end), in double.
inline bool segment_touches(const Placed& s, size_t end, dvec3 o, dvec3 e) {
  for (size_t k = 0; k < end; ++k) {
    const uvec3& t = s.triangles[k];
    const dvec3 a(s.positions[t.x]), b(s.positions[t.y]), c(s.positions[t.z]);
    const dvec3 n = glm::cross(b - a, c - a);
    const double s0 = glm::dot(n, o - a), s1 = glm::dot(n, e - a);
    if ((s0 > 0.0 && s1 > 0.0) || (s0 < 0.0 && s1 < 0.0)) continue;
    const double w = s0 - s1;
    const dvec3 q = w != 0.0 ? o + (s0 / w) * (e - o) : o;
    if (glm::dot(glm::cross(b - a, q - a), n) >= 0.0 && glm::dot(glm::cross(c - b, q - b), n) >= 0.0 &&
        glm::dot(glm::cross(a - c, q - c), n) >= 0.0)
      return true;
  }
  return false;
}

}  // namespace lumen
