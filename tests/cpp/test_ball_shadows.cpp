// Shadow rays decided by the objects' balls (ball_shadows.h): batches of rays from random points of
// spheres, boxes, a dented sphere (no inner ball) and a floor, toward point lights and a
// directional one, answer the same decided and then traced as traced alone (packets, with the
// own balls' tnear as the renderer gives it); in double, every ray decided occluded does touch a
// triangle and every ray decided clear touches none of the main BVH's; and each kind of answer
// occurs (the test is not vacuous).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "lumen/ball_shadows.h"
#include "lumen/primitives.h"
#include "lumen/ray_offset.h"
#include "placed_objects.h"

using namespace lumen;

namespace {

using one = simd::stdx::simd<float, simd::stdx::simd_abi::scalar>;

void put(ShadowRayBatch& batch, size_t k, const ShadowRay& r) {
  *batch.ox(k) = r.origin.x, *batch.oy(k) = r.origin.y, *batch.oz(k) = r.origin.z;
  *batch.dx(k) = r.direction.x, *batch.dy(k) = r.direction.y, *batch.dz(k) = r.direction.z;
  *batch.tnear(k) = r.tnear, *batch.tfar(k) = r.tfar;
}

}  // namespace

TEST(BallShadows, DecidedRaysAnswerAsTracedOnes) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Placed s;
  std::vector<vec3> centres;
  for (int i = 0; i < 16; ++i) {  // 2.2 apart, up to 1.8 across (a box: 1.6 across its diagonal)
    const vec3 c(2.2f * float(i % 4) - 3.3f, 0.2f * u(rng), -10.0f - 2.2f * float(i / 4));
    const mat4 by = glm::rotate(glm::scale(glm::translate(mat4(1.0f), c), vec3(0.45f + 0.2f * u(rng))), 3.0f * u(rng),
                                glm::normalize(vec3(u(rng), u(rng), u(rng)) + vec3(0.1f)));
    Mesh m = i % 4 == 1 ? make_box() : make_uv_sphere(10 + 2 * i);
    if (i % 5 == 3)  // dented: not convex, no inner ball
      for (size_t v = 0; v < m.positions.size(); v += 7) m.positions[v] *= 0.85f;
    s.add(m, by);
    centres.push_back(c);
  }
  s.add(make_rectangle(), glm::rotate(glm::scale(glm::translate(mat4(1.0f), vec3(0.0f, -1.0f, -13.0f)), vec3(30.0f)),
                                      -glm::half_pi<float>(), vec3(1.0f, 0.0f, 0.0f)));
  const size_t objects = centres.size() + 1, in_main = s.first[centres.size()];
  const PlacedTracer placed(s);
  const ShadowRayTracer& tracer = *placed.tracer;
  ASSERT_EQ(tracer.planar_occluders(), 1u);
  std::vector<OwnBall> balls = placed.balls;
  size_t inner = 0;
  for (size_t o = 0; o < centres.size(); ++o) {
    bool convex = s.clearance[o] >= 0.0f;
    for (size_t t = s.first[o]; t < s.first[o + 1]; ++t) convex = convex && s.hull_face[t];
    if (convex) balls[o].inner = inner_radius(s.objects[o], balls[o]);
    inner += balls[o].inner > 0.0f;
  }
  EXPECT_GE(inner, 10u);

  BallDecisions all;
  size_t rays = 0, checked = 0;
  std::vector<uint32_t> candidates;
  for (int batch = 0; batch < 120; ++batch) {
    // A batch's rays start near one another (a tile's), on the objects about one and on the floor.
    const size_t near = size_t(u(rng) * 16.0f) % 16;
    const bool directional = batch % 6 == 5;
    const vec3 light = directional ? glm::normalize(vec3(u(rng) - 0.5f, 1.0f, u(rng) - 0.5f))
                                   : centres[near] + vec3(8.0f * u(rng) - 4.0f, 2.0f + 6.0f * u(rng), 8.0f * u(rng) - 4.0f);
    std::vector<ShadowRay> list;
    for (int k = 0; k < 256; ++k) {
      const size_t o = k % 3 == 0 ? centres.size() : (near + size_t(u(rng) * 2.0f) * (1 + size_t(u(rng) * 4.0f))) % 16;
      vec3 p, n;
      size_t t;
      if (o == centres.size()) {  // the floor about the object
        p = centres[near] + vec3(3.0f * u(rng) - 1.5f, 0.0f, 3.0f * u(rng) - 1.5f);
        p.y = -1.0f, n = vec3(0.0f, 1.0f, 0.0f), t = 0;
      } else {
        t = s.first[o] + size_t(u(rng) * float(s.first[o + 1] - s.first[o])) % (s.first[o + 1] - s.first[o]);
        const vec3 a = s.positions[s.triangles[t].x], b = s.positions[s.triangles[t].y], c = s.positions[s.triangles[t].z];
        float x = u(rng), y = u(rng);
        if (x + y > 1.0f) x = 1.0f - x, y = 1.0f - y;
        p = a + x * (b - a) + y * (c - a), n = glm::normalize(glm::cross(b - a, c - a));
      }
      ShadowRay r;
      r.origin = offset_ray_origin(p, n);
      r.direction = directional ? light : glm::normalize(light - r.origin);
      r.tfar = directional ? INFINITY : glm::length(light - r.origin) * (1.0f - 1e-5f);
      if (o < centres.size() && s.hull_face[t] && balls[o].radius > 0.0f) {
        const FacePlane plane = view_face_plane(s.objects[o], t);
        const OwnBall& b = balls[o];
        r.tnear = tnear_past_own_ball<one>(r.origin.x, r.origin.y, r.origin.z, r.direction.x, r.direction.y,
                                           r.direction.z, r.tfar, plane.nx, plane.ny, plane.nz, plane.offset, b.cx,
                                           b.cy, b.cz, b.radius, b.reach2, b.clearance, one::mask_type(true))[0];
      }
      list.push_back(r);
    }
    if (batch % 10 == 9) list[7].tfar = -1.0f;  // (not traced: stays so)
    ShadowRayBatch alone, decided;
    alone.reserve(list.size()), decided.reserve(list.size());
    for (size_t k = 0; k < list.size(); ++k) put(alone, k, list[k]), put(decided, k, list[k]);
    tracer.trace(alone, list.size());
    const BallDecisions d = decide_by_balls(balls.data(), objects, light, directional, decided, list.size(), candidates);
    all.occluded += d.occluded, all.clear += d.clear, rays += list.size();
    std::vector<uint8_t> clear(list.size());
    for (size_t k = 0; k < list.size(); ++k) clear[k] = (decided.clear_of_main[k / 16] >> (k % 16)) & 1;
    std::vector<float> tfar_decided(list.size());
    for (size_t k = 0; k < list.size(); ++k) tfar_decided[k] = decided.tfar_of(k);
    tracer.trace(decided, list.size());
    for (size_t k = 0; k < list.size(); ++k) {
      ASSERT_EQ(decided.tfar_of(k) >= 0.0f, alone.tfar_of(k) >= 0.0f) << "batch " << batch << " ray " << k;
      if (checked >= 3000 || !(list[k].tfar >= 0.0f)) continue;
      const dvec3 o(list[k].origin), dir(list[k].direction);
      const double end = std::isinf(list[k].tfar) ? 60.0 : double(list[k].tfar);
      const bool touches = segment_touches(s, in_main, o + double(list[k].tnear) * dir, o + end * dir);
      if (tfar_decided[k] < 0.0f) {
        ++checked;
        ASSERT_TRUE(touches) << "ray " << k << ", decided occluded";
      } else if (clear[k]) {
        ++checked;
        ASSERT_FALSE(touches) << "ray " << k << ", decided clear";
      }
    }
    EXPECT_TRUE(decided.clear_of_main.empty());  // (the trace empties it)
  }
  EXPECT_GT(all.occluded, rays / 40);
  EXPECT_GT(all.clear, rays / 5);
  EXPECT_LT(all.occluded + all.clear, rays);
}
