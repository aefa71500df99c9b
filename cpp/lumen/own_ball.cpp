#include "own_ball.h"

#include <algorithm>
#include <cmath>

namespace lumen {

std::vector<OwnBall> own_balls(const std::vector<vec3>& positions, const std::vector<uvec3>& triangles,
                               const std::vector<size_t>& first, const std::vector<float>& clearance,
                               const std::vector<uint8_t>& in_bvh) {
  const size_t objects = first.empty() ? 0 : first.size() - 1;
  std::vector<OwnBall> balls(objects);
  // Each object's bounding sphere about its box's centre (in double, from the float vertices).
  std::vector<dvec3> centre(objects);
  std::vector<double> bound(objects, -1.0);  // (< 0: not in the BVH, or no triangles)
  for (size_t o = 0; o < objects; ++o) {
    if (!in_bvh[o] || first[o] == first[o + 1]) continue;
    dvec3 lo(INFINITY), hi(-INFINITY);
    for (size_t t = first[o]; t < first[o + 1]; ++t)
      for (int k = 0; k < 3; ++k) lo = glm::min(lo, dvec3(positions[triangles[t][k]])), hi = glm::max(hi, dvec3(positions[triangles[t][k]]));
    centre[o] = 0.5 * (lo + hi);
    double r2 = 0.0;
    for (size_t t = first[o]; t < first[o + 1]; ++t)
      for (int k = 0; k < 3; ++k) {
        const dvec3 q = dvec3(positions[triangles[t][k]]) - centre[o];
        r2 = std::max(r2, glm::dot(q, q));
      }
    bound[o] = std::sqrt(r2) * (1.0 + 1e-9);
    OwnBall& b = balls[o];
    b.cx = float(centre[o].x), b.cy = float(centre[o].y), b.cz = float(centre[o].z);
    b.bound = float(bound[o] * (1.0 + 1e-6) + glm::length(centre[o]) * 1e-6);
  }
  // The others, by their centre's x: an object's nearest are found walking out from it.
  std::vector<uint32_t> by_x;
  double widest = 0.0;
  for (size_t o = 0; o < objects; ++o)
    if (bound[o] >= 0.0) by_x.push_back(uint32_t(o)), widest = std::max(widest, bound[o]);
  std::sort(by_x.begin(), by_x.end(), [&](uint32_t a, uint32_t b) { return centre[a].x < centre[b].x; });
  constexpr double kFar = 1e18;  // (alone: the ball is still finite, its square a float)
  for (size_t i = 0; i < by_x.size(); ++i) {
    const uint32_t o = by_x[i];
    if (!(clearance[o] >= 0.0f)) continue;
    double free = kFar;
    const auto visit = [&](size_t j) {
      const uint32_t q = by_x[j];
      if (std::fabs(centre[q].x - centre[o].x) - widest >= free) return false;
      free = std::min(free, glm::length(centre[q] - centre[o]) - bound[q]);
      return true;
    };
    for (size_t j = i; j-- > 0 && visit(j);) {}
    for (size_t j = i + 1; j < by_x.size() && visit(j);) ++j;
    // Short of the free ball: room for the rounding of an exit point and of its distance (reach2),
    // and more again for the exit computed in float (radius).
    const double scale = glm::length(centre[o]) + free;
    const double reach = free - std::ldexp(scale, -18), radius = free - std::ldexp(scale, -17);
    if (!(radius > 0.0) || !std::isfinite(scale)) continue;
    OwnBall& b = balls[o];
    b.radius = float(radius), b.reach2 = float(reach * reach);
    b.clearance = clearance[o];
  }
  return balls;
}

FacePlane view_face_plane(const OwnBallObject& o, size_t triangle) {
  const uvec3 t = o.mesh->triangles[triangle - o.first_triangle];
  const dvec3 a(o.mesh->positions[t.x]), b(o.mesh->positions[t.y]), c(o.mesh->positions[t.z]);
  const dvec3 n = glm::normalize(o.normal_from_model * glm::cross(b - a, c - a));
  const dvec3 p = dvec3(o.view_from_model * dvec4(a, 1.0));
  return {float(n.x), float(n.y), float(n.z), float(glm::dot(n, p))};
}

float inner_radius(const OwnBallObject& o, const OwnBall& ball) {
  const dvec3 c(ball.cx, ball.cy, ball.cz);
  double inner = INFINITY;
  for (size_t t = 0; t < o.mesh->triangles.size(); ++t) {
    const FacePlane p = view_face_plane(o, o.first_triangle + t);
    inner = std::min(inner, double(p.offset) - glm::dot(dvec3(p.nx, p.ny, p.nz), c));
  }
  inner -= double(ball.clearance) + std::ldexp(glm::length(c) + double(ball.bound), -17);
  return inner > 0.0 ? float(inner) : 0.0f;
}

}  // namespace lumen
