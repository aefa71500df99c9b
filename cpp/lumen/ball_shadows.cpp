#include "ball_shadows.h"

#include <algorithm>
#include <cmath>

#include "simd.h"

namespace lumen {

// The rounding of a distance |p - c + t·d| found in float: a few ULPs of |p - c|₁ + t (with room).
constexpr float kRounding = 1.0f / (1 << 20);

BallDecisions decide_by_balls(const OwnBall* balls, size_t objects, vec3 light, bool directional,
                              ShadowRayBatch& rays, size_t count, std::vector<uint32_t>& candidates) {
  using namespace simd;
  BallDecisions decided;
  const size_t packets = (count + 15) / 16;
  rays.clear_of_main.assign(packets, 0);
  // The box of the traced rays' starts (and toward a directional light, their one direction).
  floats lx(INFINITY), ly(INFINITY), lz(INFINITY), hx(-INFINITY), hy(-INFINITY), hz(-INFINITY);
  vec3 along_light(0.0f);
  for (size_t i = 0; i < count; i += kWidth) {
    const mask traced = load(rays.tfar(i)) >= 0.0f && first_lanes(count - i);
    if (!stdx::any_of(traced)) continue;
    const floats ox = load(rays.ox(i)), oy = load(rays.oy(i)), oz = load(rays.oz(i));
    lx = select(traced && ox < lx, ox, lx), ly = select(traced && oy < ly, oy, ly), lz = select(traced && oz < lz, oz, lz);
    hx = select(traced && ox > hx, ox, hx), hy = select(traced && oy > hy, oy, hy), hz = select(traced && oz > hz, oz, hz);
    const size_t j = size_t(stdx::find_first_set(traced));
    along_light = vec3(*rays.dx(i + j), *rays.dy(i + j), *rays.dz(i + j));
  }
  const vec3 lo(stdx::hmin(lx), stdx::hmin(ly), stdx::hmin(lz)), hi(stdx::hmax(hx), stdx::hmax(hy), stdx::hmax(hz));
  if (!(lo.x <= hi.x)) return decided;
  const dvec3 a = 0.5 * (dvec3(lo) + dvec3(hi));
  const double width = 0.5 * glm::length(dvec3(hi) - dvec3(lo));
  dvec3 axis = directional ? dvec3(along_light) : dvec3(light) - a;
  const double length = directional ? INFINITY : glm::length(axis);
  if (!(glm::length(axis) > 0.0)) return decided;
  axis /= glm::length(axis);
  // (in float lanes of objects, widened by the rounding of the test's terms)
  candidates.clear();
  const vec3 af(a), xf(axis);
  const float lf = float(length), wf = float(width) * 1.00001f;
  for (size_t q = 0; q < objects; q += kWidth) {
    const auto field = [&](float OwnBall::*f, float none) {
      return floats([&](auto j) { return q + j < objects ? balls[q + j].*f : none; });
    };
    const floats bound = field(&OwnBall::bound, -1.0f);
    const floats px = field(&OwnBall::cx, 0.0f) - af.x, py = field(&OwnBall::cy, 0.0f) - af.y,
                 pz = field(&OwnBall::cz, 0.0f) - af.z;
    floats along = px * xf.x + py * xf.y + pz * xf.z;
    along = select(along < 0.0f, 0.0f, along);
    along = select(along > lf, lf, along);
    const floats ex = px - along * xf.x, ey = py - along * xf.y, ez = pz - along * xf.z;
    const floats r = bound + wf + kRounding * (stdx::abs(px) + stdx::abs(py) + stdx::abs(pz) + along);
    const mask near = bound >= 0.0f && ex * ex + ey * ey + ez * ez <= r * r;
    for (size_t j = 0; j < kWidth && stdx::any_of(near); ++j)
      if (near[j]) candidates.push_back(uint32_t(q + j));
  }
  // Each group of rays against each candidate: the segment's point nearest the centre, o + t·d for
  // t in [tnear, tfar], and the start's distance (with kRounding's slack).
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
