// Own balls (own_ball.h): the ball about an object that no other object of the BVH enters, and
// shadow rays started past it. Checked where it matters: rays from random points of the hull
// faces of spheres and boxes packed close together above a floor answer the same through the
// tracer from their tnear as from 0 (packets, batches and single rays), and the skipped part of
// each segment touches no triangle, in double; most rays do start past their ball, and some of
// them are still occluded beyond it (the test is not vacuous).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "lumen/own_ball.h"
#include "lumen/primitives.h"
#include "lumen/ray_offset.h"
#include "lumen/shadow_rays.h"
#include "placed_objects.h"

using namespace lumen;

namespace {

using one = simd::stdx::simd<float, simd::stdx::simd_abi::scalar>;

}  // namespace

TEST(OwnBall, TheBallStopsShortOfTheNearestOtherObject) {
  Placed s;
  const Mesh sphere = make_uv_sphere(24);
  s.add(sphere, glm::translate(mat4(1.0f), vec3(0.0f, 0.0f, -10.0f)));                               // A: r 1
  s.add(sphere, glm::scale(glm::translate(mat4(1.0f), vec3(5.0f, 0.0f, -10.0f)), vec3(0.5f)));      // B: r 0.5
  s.add(sphere, glm::scale(glm::translate(mat4(1.0f), vec3(5.0f, 0.4f, -10.0f)), vec3(0.5f)));      // C: past B's centre
  s.add(make_rectangle(), glm::scale(glm::translate(mat4(1.0f), vec3(0.0f, -1.5f, -10.0f)), vec3(50.0f)));  // (not in the BVH)
  const std::vector<OwnBall> balls = own_balls(s.positions, s.triangles, s.first, s.clearance, {1, 1, 1, 0});
  ASSERT_EQ(balls.size(), 4u);
  // A's ball reaches to B's sphere (nearer than C's, 4.52), short of it by its margins; B's and
  // C's spheres hold each other's centre: neither has one; nor has the floor.
  EXPECT_NEAR(balls[0].radius, 4.5f, 1e-3f);
  EXPECT_LT(balls[0].radius * balls[0].radius, balls[0].reach2);
  EXPECT_LT(balls[0].reach2, 4.5f * 4.5f);
  EXPECT_NEAR(balls[0].cz, -10.0f, 1e-6f);
  EXPECT_EQ(balls[1].radius, 0.0f);
  EXPECT_EQ(balls[2].radius, 0.0f);
  EXPECT_EQ(balls[3].radius, 0.0f);
  // With C out of the BVH too, B's ball reaches to A.
  const std::vector<OwnBall> without_c = own_balls(s.positions, s.triangles, s.first, s.clearance, {1, 1, 0, 0});
  EXPECT_NEAR(without_c[1].radius, 4.0f, 1e-3f);
  EXPECT_NEAR(without_c[0].radius, 4.5f, 1e-3f);
}

TEST(OwnBall, RaysStartedPastTheirBallFindWhatTheyFoundFromTheStart) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Placed s;
  std::vector<vec3> centres;
  for (int i = 0; i < 12; ++i) {  // spheres and boxes 2.2-3 apart, up to 2.4 across, over a floor
    const vec3 c(2.6f * float(i % 4) - 4.0f + 0.4f * u(rng), 0.3f * u(rng), -12.0f - 2.6f * float(i / 4));
    const mat4 by = glm::rotate(glm::scale(glm::translate(mat4(1.0f), c), vec3(0.4f + 0.3f * u(rng))), 3.0f * u(rng),
                                glm::normalize(vec3(u(rng), u(rng), u(rng)) + vec3(0.1f)));
    s.add(i % 3 == 0 ? make_box() : make_uv_sphere(12 + 4 * i), by);
    centres.push_back(c);
  }
  s.add(make_rectangle(), glm::rotate(glm::scale(glm::translate(mat4(1.0f), vec3(0.0f, -1.05f, -14.0f)), vec3(40.0f)),
                                      -glm::half_pi<float>(), vec3(1.0f, 0.0f, 0.0f)));
  const PlacedTracer placed(s);
  const ShadowRayTracer& tracer = *placed.tracer;
  ASSERT_EQ(tracer.planar_occluders(), 1u);
  const std::vector<OwnBall>& balls = placed.balls;

  // Rays from random points of random faces toward random lights above or beyond a neighbour
  // (some from behind their face, some grazing it, some to a light at infinity).
  std::vector<ShadowRay> rays;
  size_t past = 0;
  for (int k = 0; k < 60000; ++k) {
    const size_t o = size_t(u(rng) * 12.0f) % 12;
    const size_t t = s.first[o] + size_t(u(rng) * float(s.first[o + 1] - s.first[o])) % (s.first[o + 1] - s.first[o]);
    const vec3 a = s.positions[s.triangles[t].x], b = s.positions[s.triangles[t].y], c = s.positions[s.triangles[t].z];
    float x = u(rng), y = u(rng);
    if (x + y > 1.0f) x = 1.0f - x, y = 1.0f - y;
    const vec3 n = glm::normalize(glm::cross(b - a, c - a));
    const vec3 p = a + x * (b - a) + y * (c - a);
    const vec3 start = offset_ray_origin(p + (k % 3 == 0 ? 0.05f * u(rng) : 0.0f) * n, k % 7 == 0 ? -n : n);
    vec3 light = centres[o] + vec3(8.0f * u(rng) - 4.0f, 1.0f + 6.0f * u(rng), 8.0f * u(rng) - 4.0f) +
                 (k % 11 == 0 ? 3.0f * (u(rng) - 0.5f) * n : vec3(0.0f));
    if (k % 4 == 0) {  // beyond a neighbour, which may hide it
      const vec3 other = centres[(o + 1 + size_t(k / 4) % 3) % 12];
      light = other + (other - p) * (0.5f + u(rng)) + vec3(0.6f * u(rng) - 0.3f);
    }
    ShadowRay r;
    r.origin = start;
    r.direction = glm::normalize(light - start);
    r.tfar = k % 13 == 0 ? INFINITY : glm::length(light - start) * (1.0f - 1e-5f);
    const OwnBall& ball = balls[o];
    if (s.hull_face[t] && ball.radius > 0.0f) {
      const FacePlane plane = view_face_plane(s.objects[o], t);
      r.tnear = tnear_past_own_ball<one>(r.origin.x, r.origin.y, r.origin.z, r.direction.x, r.direction.y,
                                         r.direction.z, r.tfar, plane.nx, plane.ny, plane.nz, plane.offset, ball.cx,
                                         ball.cy, ball.cz, ball.radius, ball.reach2, ball.clearance,
                                         one::mask_type(true))[0];
    }
    past += r.tnear > 0.0f;
    rays.push_back(r);
  }
  EXPECT_GT(past, rays.size() / 4);
  std::vector<ShadowRay> from_start = rays;
  for (ShadowRay& r : from_start) r.tnear = 0.0f;
  std::vector<uint8_t> seen(rays.size()), seen_single(rays.size()), truth(rays.size());
  tracer.trace(rays.data(), rays.size(), seen.data());
  tracer.trace_single(rays.data(), rays.size(), seen_single.data());
  tracer.trace(from_start.data(), from_start.size(), truth.data());
  ShadowRayBatch batch;
  batch.reserve(rays.size());
  for (size_t k = 0; k < rays.size(); ++k) {
    *batch.ox(k) = rays[k].origin.x, *batch.oy(k) = rays[k].origin.y, *batch.oz(k) = rays[k].origin.z;
    *batch.dx(k) = rays[k].direction.x, *batch.dy(k) = rays[k].direction.y, *batch.dz(k) = rays[k].direction.z;
    *batch.tnear(k) = rays[k].tnear, *batch.tfar(k) = rays[k].tfar;
  }
  tracer.trace(batch, rays.size());
  size_t hidden_past = 0;
  for (size_t k = 0; k < rays.size(); ++k) {
    ASSERT_EQ(seen[k], truth[k]) << "ray " << k << " tnear " << rays[k].tnear;
    ASSERT_EQ(seen_single[k], truth[k]) << "ray " << k;
    ASSERT_EQ(batch.tfar_of(k) >= 0.0f, truth[k] == 1) << "ray " << k;
    hidden_past += rays[k].tnear > 0.0f && !truth[k];
  }
  EXPECT_GT(hidden_past, 100u);
  // The part skipped touches nothing in the BVH (the first 3,000 rays past their ball, in
  // double): the floor, in its own, is traced from the start.
  for (size_t k = 0, checked = 0; k < rays.size() && checked < 3000; ++k) {
    if (!(rays[k].tnear > 0.0f)) continue;
    ++checked;
    const dvec3 o(rays[k].origin), d(rays[k].direction);
    ASSERT_FALSE(segment_touches(s, s.first[12], o, o + double(rays[k].tnear) * d)) << "ray " << k;
  }
}

TEST(OwnBall, NoRayStartsPastItsBallFromBehindItsFaceOrOutsideTheBall) {
  OwnBall ball;
  ball.cx = 0.0f, ball.cy = 0.0f, ball.cz = -10.0f, ball.radius = 2.0f, ball.reach2 = 4.01f, ball.clearance = 1e-5f;
  const FacePlane plane{0.0f, 1.0f, 0.0f, 1.0f};  // a hull face in y = 1, facing +y
  const auto tnear = [&](vec3 o, vec3 d, float tfar) -> float {
    d = glm::normalize(d);
    return tnear_past_own_ball<one>(o.x, o.y, o.z, d.x, d.y, d.z, tfar, plane.nx, plane.ny, plane.nz, plane.offset,
                                    ball.cx, ball.cy, ball.cz, ball.radius, ball.reach2, ball.clearance,
                                    one::mask_type(true))[0];
  };
  const vec3 above(0.0f, 1.001f, -10.0f);
  EXPECT_NEAR(tnear(above, {0.0f, 1.0f, 0.0f}, 100.0f), 0.999f, 1e-4f);  // straight up: to the ball's edge
  EXPECT_NEAR(tnear(above, {0.0f, 1.0f, 0.0f}, 0.5f), 0.5f, 1e-6f);      // the light inside the ball
  // At 45°: (s, 1.001 + s) on the circle of radius 2, t = s·√2.
  const float s45 = (-2.002f + std::sqrt(2.002f * 2.002f + 8.0f * (4.0f - 1.002001f))) / 4.0f;
  EXPECT_NEAR(tnear(above, {1.0f, 1.0f, 0.0f}, 100.0f), s45 * std::sqrt(2.0f), 1e-4f);
  EXPECT_EQ(tnear(above, {0.0f, -1.0f, 0.0f}, 100.0f), 0.0f);            // into the face
  EXPECT_EQ(tnear(above, {1.0f, 0.0f, 0.0f}, 100.0f), 0.0f);             // along it
  EXPECT_EQ(tnear({0.0f, 0.999f, -10.0f}, {0.0f, 1.0f, 0.0f}, 100.0f), 0.0f);  // from behind it
  EXPECT_EQ(tnear({0.0f, 1.000001f, -10.0f}, {0.0f, 1.0f, 0.0f}, 100.0f), 0.0f);  // within its clearance
  EXPECT_EQ(tnear({0.0f, 2.5f, -10.0f}, {0.0f, 1.0f, 0.0f}, 100.0f), 0.0f);    // outside the ball
  EXPECT_EQ(tnear(above, {0.0f, 1.0f, 0.0f}, -1.0f), 0.0f);                    // not traced
  EXPECT_EQ(tnear(above, {0.0f, NAN, 0.0f}, 100.0f), 0.0f);
}
