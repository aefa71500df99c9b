#include "ball_shadows.h"

#include <algorithm>
#include <cmath>

#include "simd.h"

namespace lumen {

namespace {

using namespace simd;

// The rounding of a distance |p + t·u| found in float: a few ULPs of |p|₁ + t (with room).
constexpr float kRounding = 1.0f / (1 << 20);

// The point of the segment p + t·u, t in [t0, t1] (u a unit vector), nearest the origin: its t,
// its squared distance, and that distance's rounding.
struct Nearest {
  floats t, distance2, rounding;
};
LUMEN_KERNEL Nearest nearest_to_origin(const floats& px, const floats& py, const floats& pz, const floats& ux,
                                       const floats& uy, const floats& uz, const floats& t0, const floats& t1) {
  const floats along = -(px * ux + py * uy + pz * uz);
  floats t = select(along < t0, t0, along);
  t = select(t < t1, t, t1);
  const floats ex = px + t * ux, ey = py + t * uy, ez = pz + t * uz;
  return {t, ex * ex + ey * ey + ez * ez, kRounding * (stdx::abs(px) + stdx::abs(py) + stdx::abs(pz) + t)};
}

}  // namespace

BallDecisions decide_by_balls(const OwnBall* balls, size_t objects, vec3 light, bool directional,
                              ShadowRayBatch& rays, size_t count, std::vector<uint32_t>& candidates) {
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
  const double length = glm::length(axis);
  if (!(length > 0.0)) return decided;
  axis /= length;
  // (in float lanes of objects, the capsule's axis about each centre)
  candidates.clear();
  const vec3 af(a), xf(axis);
  const floats reach(directional ? INFINITY : float(length));
  const float wf = float(width) * 1.00001f;
  for (size_t q = 0; q < objects; q += kWidth) {
    const auto field = [&](float OwnBall::*f, float none) {
      return floats([&](auto j) { return q + j < objects ? balls[q + j].*f : none; });
    };
    const floats bound = field(&OwnBall::bound, -1.0f);
    const Nearest e = nearest_to_origin(af.x - field(&OwnBall::cx, 0.0f), af.y - field(&OwnBall::cy, 0.0f),
                                        af.z - field(&OwnBall::cz, 0.0f), xf.x, xf.y, xf.z, 0.0f, reach);
    const floats r = bound + wf + e.rounding;
    const mask near = bound >= 0.0f && e.distance2 <= r * r;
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
      const Nearest e = nearest_to_origin(qx, qy, qz, dx, dy, dz, t0, t1);
      const floats sx = qx + t0 * dx, sy = qy + t0 * dy, sz = qz + t0 * dz;
      const floats start2 = sx * sx + sy * sy + sz * sz;
      const floats out = b.bound + e.rounding, in = b.inner - e.rounding;
      may_meet = may_meet || e.distance2 <= out * out;
      occluded = occluded || (in > 0.0f && e.distance2 < in * in && start2 > out * out);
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
