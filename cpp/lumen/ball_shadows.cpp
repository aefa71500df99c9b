#include "ball_shadows.h"

#include <algorithm>
#include <cmath>

#include "simd.h"

namespace lumen {

BallDecisions decide_by_balls(const OwnBall* balls, size_t objects, vec3 light, bool directional,
                              ShadowRayBatch& rays, size_t count, std::vector<uint32_t>& candidates) {
  using namespace simd;
  BallDecisions decided;
  const size_t packets = (count + 15) / 16;
  rays.clear_of_main.assign(packets, 0);
  // The box of the traced rays' starts (and toward a directional light, their one direction).
  vec3 lo(INFINITY), hi(-INFINITY), along_light(0.0f);
  for (size_t i = 0; i < count; ++i)
    if (rays.tfar_of(i) >= 0.0f) {
      const vec3 o(*rays.ox(i), *rays.oy(i), *rays.oz(i));
      lo = glm::min(lo, o), hi = glm::max(hi, o), along_light = vec3(*rays.dx(i), *rays.dy(i), *rays.dz(i));
    }
  if (!(lo.x <= hi.x)) return decided;
  const dvec3 a = 0.5 * (dvec3(lo) + dvec3(hi));
  const double width = 0.5 * glm::length(dvec3(hi) - dvec3(lo));
  dvec3 axis = directional ? dvec3(along_light) : dvec3(light) - a;
  const double length = directional ? INFINITY : glm::length(axis);
  if (!(glm::length(axis) > 0.0)) return decided;
  axis /= glm::length(axis);
  candidates.clear();
  for (size_t q = 0; q < objects; ++q) {
    if (!(balls[q].bound >= 0.0f)) continue;
    const dvec3 c = dvec3(balls[q].cx, balls[q].cy, balls[q].cz) - a;
    const double along = std::clamp(glm::dot(c, axis), 0.0, length);
    if (glm::length(c - along * axis) <= double(balls[q].bound) + width * (1.0 + 1e-6) + 1e-6 * glm::length(c))
      candidates.push_back(uint32_t(q));
  }
  // Each group of rays against each candidate: the segment's point nearest the centre, o + t·d for
  // t in [tnear, tfar], and the start's distance; the rounding of e = o - c + t·d is a few ULPs
  // of |o - c|₁ + t, on the distance (kRounding of that, with room).
  constexpr float kRounding = 1.0f / (1 << 20);
  for (size_t i = 0; i < count; i += kWidth) {
    const floats ox = load(rays.ox(i)), oy = load(rays.oy(i)), oz = load(rays.oz(i));
    const floats dx = load(rays.dx(i)), dy = load(rays.dy(i)), dz = load(rays.dz(i));
    const floats t0 = load(rays.tnear(i)), t1 = load(rays.tfar(i));
    const mask traced = t1 >= 0.0f && first_lanes(count - i);
    if (!stdx::any_of(traced)) continue;
    mask may_meet(false), occluded(false);
    for (uint32_t q : candidates) {
      const OwnBall& b = balls[q];
      const floats qx = ox - b.cx, qy = oy - b.cy, qz = oz - b.cz;
      const floats along = -(qx * dx + qy * dy + qz * dz);
      floats t = select(along < t0, t0, along);
      t = select(t < t1, t, t1);
      const floats ex = qx + t * dx, ey = qy + t * dy, ez = qz + t * dz;
      const floats near2 = ex * ex + ey * ey + ez * ez;
      const floats sx = qx + t0 * dx, sy = qy + t0 * dy, sz = qz + t0 * dz;
      const floats start2 = sx * sx + sy * sy + sz * sz;
      const floats slack = kRounding * (stdx::abs(qx) + stdx::abs(qy) + stdx::abs(qz) + t);
      const floats out = b.bound + slack, in = b.inner - slack;
      may_meet = may_meet || near2 <= out * out;
      occluded = occluded || (in > 0.0f && near2 < in * in && start2 > out * out);
    }
    occluded = occluded && traced;
    const mask clear = traced && !may_meet;
    store(select(occluded, -INFINITY, t1), rays.tfar(i));
    uint16_t bits = 0;
    for (size_t j = 0; j < kWidth; ++j) bits = uint16_t(bits | (clear[j] ? 1u << ((i + j) % 16) : 0u));
    rays.clear_of_main[i / 16] = uint16_t(rays.clear_of_main[i / 16] | bits);
    decided.occluded += size_t(stdx::popcount(occluded)), decided.clear += size_t(stdx::popcount(clear));
  }
  return decided;
}

}  // namespace lumen
