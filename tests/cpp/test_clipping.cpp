// Homogeneous clipping (clipping.h): each of the six planes, the near plane with a vertex behind
// the eye, barycentric bookkeeping, clipped areas against closed forms, outcodes.
#include <gtest/gtest.h>

#include <bitset>
#include <cmath>
#include <vector>

#include "lumen/camera.h"
#include "lumen/clipping.h"

#include <glm/gtc/matrix_transform.hpp>

using namespace lumen;

namespace {

// Every vertex of a clipped polygon lies in the view volume (up to rounding) with w > 0.
void expect_inside_volume(const ClipVertex* v, int n, float eps = 1e-5f) {
  for (int i = 0; i < n; ++i) {
    const vec4& c = v[i].clip;
    EXPECT_GT(c.w, 0.0f) << "vertex " << i;
    const float tol = eps * std::max(1.0f, std::fabs(c.w));
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(c[k], -c.w - tol) << "vertex " << i << " coordinate " << k;
      EXPECT_LE(c[k], c.w + tol) << "vertex " << i << " coordinate " << k;
    }
  }
}

// The barycentrics carried by each output vertex reproduce its clip position from the input.
void expect_bary_consistent(const ClipVertex* in, const ClipVertex* out, int n, float eps = 1e-5f) {
  for (int i = 0; i < n; ++i) {
    const vec3 b = out[i].bary;
    EXPECT_NEAR(b.x + b.y + b.z, 1.0f, 1e-6f) << "vertex " << i;
    for (int k = 0; k < 3; ++k) EXPECT_GE(b[k], -1e-6f) << "vertex " << i;
    const vec4 expect = b.x * in[0].clip + b.y * in[1].clip + b.z * in[2].clip;
    for (int k = 0; k < 4; ++k) {
      const float scale = std::max({1.0f, std::fabs(in[0].clip[k]), std::fabs(in[1].clip[k]),
                                    std::fabs(in[2].clip[k])});
      EXPECT_NEAR(out[i].clip[k], expect[k], eps * scale) << "vertex " << i << " component " << k;
    }
  }
}

// Signed area (shoelace) of the polygon in NDC, projected on coordinates a and b.
double ndc_area(const ClipVertex* v, int n, int a, int b) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const vec4& p = v[i].clip;
    const vec4& q = v[(i + 1) % n].clip;
    s += double(p[a] / p.w) * double(q[b] / q.w) - double(q[a] / q.w) * double(p[b] / p.w);
  }
  return 0.5 * s;
}

ClipVertex cv(vec4 c, int i) {
  vec3 b(0.0f);
  b[i] = 1.0f;
  return {c, b};
}

}  // namespace

TEST(Clipping, TriangleInsideIsUnchanged) {
  ClipVertex in[3] = {{{0, 0, 0, 1}, {1, 0, 0}}, {{0.5f, 0, 0, 1}, {0, 1, 0}}, {{0, 0.5f, 0, 1}, {0, 0, 1}}};
  ClipVertex out[kMaxClippedVertices];
  ASSERT_EQ(clip_polygon_homogeneous(in, 3, out), 3);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i].clip, in[i].clip);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i].bary, in[i].bary);
}

// Points on a plane are inside: a vertex on x = w, or a whole edge in it, is kept unchanged.
TEST(Clipping, VerticesOnThePlanesAreKept) {
  const vec4 tris[][3] = {
      {{1, 0, 0, 1}, {0, 0.5f, 0, 1}, {-0.5f, -0.5f, 0, 1}},       // a vertex on x = w
      {{1, -0.5f, 0, 1}, {1, 0.5f, 0, 1}, {0, 0, 0, 1}},           // an edge in x = w
      {{-1, -1, 0, 1}, {1, -1, 0, 1}, {1, 1, 0, 1}},               // corners of the square
      {{0, 0, -1, 1}, {0.5f, 0, -1, 1}, {0, 0.5f, 1, 1}},          // on near and far
      {{-2, -2, -2, 2}, {2, -2, 2, 2}, {0, 2, 0, 2}},               // the same at w = 2
  };
  for (const auto& t : tris) {
    ClipVertex in[3] = {cv(t[0], 0), cv(t[1], 1), cv(t[2], 2)};
    ClipVertex out[3 + 6];
    ASSERT_EQ(clip_polygon_homogeneous(in, 3, out), 3) << t[0].x << " " << t[0].y;
    for (int i = 0; i < 3; ++i) {
      // The same vertices, possibly rotated in order.
      bool found = false;
      for (int j = 0; j < 3; ++j) found = found || (out[j].clip == in[i].clip && out[j].bary == in[i].bary);
      EXPECT_TRUE(found) << "vertex " << i;
    }
    for (const vec4& p : t) EXPECT_EQ(clip_outcode(p), 0u);
  }
}

// A right triangle with legs 3 (along axis a, towards the plane a = s·w) and 1 (along axis b):
// u = s·a ∈ [0, 3], v = b + ½ ∈ [0, 1], u/3 + v ≤ 1. Clipping at u ≤ 1 leaves a quadrilateral of
// area ∫₀¹ (1 - u/3) du = 5/6 (of the original 3/2).
TEST(Clipping, EachOfTheSixPlanesCutsTheAnalyticArea) {
  struct Case { int axis, other; float sign; };
  const Case cases[] = {{0, 1, +1}, {0, 1, -1}, {1, 0, +1}, {1, 0, -1}, {2, 0, +1}, {2, 0, -1}};
  for (const Case& c : cases) {
    SCOPED_TRACE(testing::Message() << "axis " << c.axis << " sign " << c.sign);
    vec4 p0(0, 0, 0, 1), p1(0, 0, 0, 1), p2(0, 0, 0, 1);
    p0[c.other] = -0.5f;
    p1[c.axis] = 3.0f * c.sign;
    p1[c.other] = -0.5f;
    p2[c.other] = 0.5f;
    ClipVertex in[3] = {cv(p0, 0), cv(p1, 1), cv(p2, 2)};
    // Exactly one plane is crossed: p1 is outside it alone.
    unsigned code = clip_outcode(p1);
    EXPECT_EQ(std::bitset<32>(code).count(), 1u);
    EXPECT_EQ(clip_outcode(p0), 0u);
    EXPECT_EQ(clip_outcode(p2), 0u);

    ClipVertex out[3 + 6];
    int n = clip_polygon_homogeneous(in, 3, out);
    ASSERT_EQ(n, 4);
    expect_inside_volume(out, n);
    expect_bary_consistent(in, out, n);
    EXPECT_NEAR(std::fabs(ndc_area(out, n, c.axis, c.other)), 5.0 / 6.0, 1e-6);
    // The two new vertices lie on the plane a = s·w.
    int on_plane = 0;
    for (int i = 0; i < n; ++i)
      if (std::fabs(out[i].clip[c.axis] - c.sign * out[i].clip.w) < 1e-6f) ++on_plane;
    EXPECT_EQ(on_plane, 2);
  }
}

// A triangle far larger than the view volume, in the z = 0 plane, clips to the square [-1, 1]².
TEST(Clipping, HugeTriangleClipsToTheViewSquare) {
  ClipVertex in[3] = {cv({-10, -10, 0, 1}, 0), cv({30, -10, 0, 1}, 1), cv({-10, 30, 0, 1}, 2)};
  ClipVertex out[3 + 6];
  int n = clip_polygon_homogeneous(in, 3, out);
  ASSERT_EQ(n, 4);
  expect_inside_volume(out, n);
  expect_bary_consistent(in, out, n);
  EXPECT_NEAR(ndc_area(out, n, 0, 1), 4.0, 1e-5);  // orientation is kept: counter-clockwise
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(std::fabs(out[i].clip.x), 1.0f, 1e-6f);
    EXPECT_NEAR(std::fabs(out[i].clip.y), 1.0f, 1e-6f);
  }
}

// A triangle across the near plane with one vertex behind the eye (w < 0): after clipping every
// vertex has w > 0 and lies in the volume; the kept part is the part with z_view ≤ -near.
TEST(Clipping, NearPlaneWithVertexBehindTheEye) {
  Camera cam;
  cam.near = 0.1f;
  cam.far = 100.0f;
  const mat4 P = clip_from_view(cam, 64, 64);
  const vec3 view[3] = {{-0.5f, -0.3f, -4.0f}, {0.6f, -0.2f, -2.0f}, {0.1f, 0.2f, 3.0f}};  // the last behind
  ClipVertex in[3];
  for (int i = 0; i < 3; ++i) in[i] = cv(P * vec4(view[i], 1.0f), i);
  ASSERT_LT(in[2].clip.w, 0.0f);
  ClipVertex out[3 + 6];
  int n = clip_polygon_homogeneous(in, 3, out);
  ASSERT_GE(n, 3);
  expect_inside_volume(out, n);
  expect_bary_consistent(in, out, n);
  // The new vertices are on z = -w, i.e. at view depth -near (interpolating the view positions).
  int on_near = 0;
  for (int i = 0; i < n; ++i) {
    const vec3 b = out[i].bary;
    const vec3 pv = b.x * view[0] + b.y * view[1] + b.z * view[2];
    EXPECT_LE(pv.z, -cam.near + 1e-5f) << "vertex " << i;
    if (std::fabs(out[i].clip.z + out[i].clip.w) < 1e-5f) {
      ++on_near;
      EXPECT_NEAR(pv.z, -cam.near, 1e-5f);
      EXPECT_NEAR(out[i].clip.w, cam.near, 1e-5f);
    }
  }
  EXPECT_GE(on_near, 1);
}

// The same with only the near plane crossed: the vertex behind the eye lies close to the view
// axis, so the crossings at view depth -near (where w = near) project inside the side planes.
// A quadrilateral results, with two vertices on the near plane at the parameters of the view-space
// crossings (clip space is affine in view space, so the parameter is the same).
TEST(Clipping, NearPlaneOnlyGivesAQuadrilateral) {
  Camera cam;
  cam.near = 0.1f;
  cam.far = 100.0f;
  const mat4 P = clip_from_view(cam, 64, 64);
  const vec3 view[3] = {{0.01f, 0.01f, -1.0f}, {-0.02f, 0.0f, -2.0f}, {0.0f, -0.005f, 0.5f}};
  ClipVertex in[3];
  for (int i = 0; i < 3; ++i) in[i] = cv(P * vec4(view[i], 1.0f), i);
  ASSERT_LT(in[2].clip.w, 0.0f);
  ClipVertex out[3 + 6];
  int n = clip_polygon_homogeneous(in, 3, out);
  ASSERT_EQ(n, 4);
  expect_inside_volume(out, n);
  expect_bary_consistent(in, out, n);
  int on_near = 0;
  for (int i = 0; i < n; ++i)
    if (std::fabs(out[i].clip.z + out[i].clip.w) < 1e-6f) {
      ++on_near;
      EXPECT_NEAR(out[i].clip.w, cam.near, 1e-6f);
    }
  EXPECT_EQ(on_near, 2);
  // Edge 0→2 reaches z = -0.1 at t = 0.9 / 1.5, edge 1→2 at t = 1.9 / 2.5.
  auto has = [&](int i, int j, float t) {
    for (int k = 0; k < n; ++k)
      if (std::fabs(out[k].bary[i] - (1 - t)) < 1e-5f && std::fabs(out[k].bary[j] - t) < 1e-5f) return true;
    return false;
  };
  EXPECT_TRUE(has(0, 2, 0.6f));
  EXPECT_TRUE(has(1, 2, 0.76f));
}

// Two vertices behind the eye, the third in front: a polygon remains, all w > 0, all of it at
// view depth ≤ -near.
TEST(Clipping, TwoVerticesBehindTheEye) {
  Camera cam;
  cam.near = 0.5f;
  const mat4 P = clip_from_view(cam, 32, 32);
  const vec3 view[3] = {{0.0f, 0.0f, -3.0f}, {2.0f, 0.0f, 1.0f}, {0.0f, 2.0f, 2.0f}};
  ClipVertex in[3];
  for (int i = 0; i < 3; ++i) in[i] = cv(P * vec4(view[i], 1.0f), i);
  ClipVertex out[3 + 6];
  int n = clip_polygon_homogeneous(in, 3, out);
  ASSERT_GE(n, 3);
  expect_inside_volume(out, n);
  expect_bary_consistent(in, out, n);
  for (int i = 0; i < n; ++i) {
    const vec3 b = out[i].bary;
    EXPECT_LE((b.x * view[0] + b.y * view[1] + b.z * view[2]).z, -cam.near + 1e-5f);
  }
}

// A vertex exactly at the eye (view (0,0,0): w = 0, z = -2fn/(f-n) < 0) is clipped away by the
// near plane; nothing divides by zero.
TEST(Clipping, VertexAtTheEyeIsClippedAway) {
  Camera cam;
  const mat4 P = clip_from_view(cam, 32, 32);
  const vec4 eye = P * vec4(0, 0, 0, 1);
  ASSERT_EQ(eye.w, 0.0f);
  ClipVertex in[3] = {cv(eye, 0), cv(P * vec4(0.5f, 0, -3, 1), 1), cv(P * vec4(0, 0.5f, -3, 1), 2)};
  ClipVertex out[3 + 6];
  int n = clip_polygon_homogeneous(in, 3, out);
  ASSERT_GE(n, 3);
  expect_inside_volume(out, n);
  expect_bary_consistent(in, out, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(std::isfinite(out[i].clip[k] / out[i].clip.w));
}

TEST(Clipping, FullyOutsideGivesNothing) {
  const vec4 tris[][3] = {
      {{2, 0, 0, 1}, {3, 0, 0, 1}, {2, 1, 0, 1}},        // right of x = w
      {{-2, 0, 0, 1}, {-3, 0, 0, 1}, {-2, 1, 0, 1}},     // left
      {{0, 2, 0, 1}, {0.5f, 3, 0, 1}, {0, 2, 0.5f, 1}},  // above
      {{0, -2, 0, 1}, {0.5f, -3, 0, 1}, {0, -2, 0.5f, 1}},
      {{0, 0, 2, 1}, {0.5f, 0, 3, 1}, {0, 0.5f, 2, 1}},  // beyond far
      {{0, 0, -2, 1}, {0.5f, 0, -3, 1}, {0, 0.5f, -2, 1}},
      {{0, 0, 0, -1}, {0.5f, 0, 0, -1}, {0, 0.5f, 0, -1}},  // all behind the eye
      // Outside no single plane at every vertex, yet outside the volume: across a corner.
      {{3, 0.5f, 0, 1}, {0.5f, 3, 0, 1}, {3, 3, 0, 1}},
  };
  for (const auto& t : tris) {
    ClipVertex in[3] = {cv(t[0], 0), cv(t[1], 1), cv(t[2], 2)};
    ClipVertex out[3 + 6];
    EXPECT_EQ(clip_polygon_homogeneous(in, 3, out), 0) << t[0].x << " " << t[0].y << " " << t[0].z;
  }
}

// A polygon crossing all six planes: at most n + 6 vertices and all of them inside.
TEST(Clipping, CrossingAllSixPlanes) {
  ClipVertex in[3] = {cv({-3, -0.2f, -3, 1}, 0), cv({3, -3, 3, 1}, 1), cv({0.2f, 3, 0.5f, 1}, 2)};
  ClipVertex out[3 + 6];
  int n = clip_polygon_homogeneous(in, 3, out);
  ASSERT_GE(n, 3);
  ASSERT_LE(n, kMaxClippedVertices);
  expect_inside_volume(out, n);
  expect_bary_consistent(in, out, n);
}

// Two triangles sharing an edge that crosses a plane get the same crossing point, bit for bit,
// whichever direction each of them walks the edge (no cracks along clipped shared edges).
TEST(Clipping, SharedEdgeGivesTheSameCrossingPoint) {
  const vec4 A(-0.3f, -0.7f, 0.1f, 1.0f), B(2.7f, 0.45f, -0.2f, 1.3f);  // B outside x = w
  const vec4 C(0.1f, 0.8f, 0.0f, 1.0f), D(0.2f, -0.9f, 0.3f, 1.1f);
  ClipVertex t1[3] = {cv(A, 0), cv(B, 1), cv(C, 2)};
  ClipVertex t2[3] = {cv(B, 0), cv(A, 1), cv(D, 2)};
  ClipVertex o1[3 + 6], o2[3 + 6];
  int n1 = clip_polygon_homogeneous(t1, 3, o1), n2 = clip_polygon_homogeneous(t2, 3, o2);
  ASSERT_GE(n1, 3);
  ASSERT_GE(n2, 3);
  // The point on segment AB with x = w.
  int found = 0;
  for (int i = 0; i < n1; ++i) {
    if (std::fabs(o1[i].bary.z) > 0.0f) continue;  // on AB: no weight on the third vertex
    if (o1[i].clip == A) continue;
    for (int j = 0; j < n2; ++j)
      if (o2[j].bary.z == 0.0f && o2[j].clip == o1[i].clip) ++found;
  }
  EXPECT_EQ(found, 1);
}

TEST(Clipping, OutcodesOnePerPlane) {
  EXPECT_EQ(clip_outcode({0, 0, 0, 1}), 0u);
  EXPECT_EQ(clip_outcode({1, 1, 1, 1}), 0u);     // on the boundary is inside
  EXPECT_EQ(clip_outcode({-1, -1, -1, 1}), 0u);
  EXPECT_EQ(clip_outcode({0.5f, -0.5f, 0.9f, 1}), 0u);
  const vec4 single[6] = {{2, 0, 0, 1}, {-2, 0, 0, 1}, {0, 2, 0, 1}, {0, -2, 0, 1}, {0, 0, 2, 1}, {0, 0, -2, 1}};
  unsigned all = 0;
  for (const vec4& p : single) {
    unsigned c = clip_outcode(p);
    EXPECT_EQ(std::bitset<32>(c).count(), 1u) << p.x << " " << p.y << " " << p.z;
    EXPECT_EQ(all & c, 0u) << "two planes share a bit";
    all |= c;
  }
  EXPECT_EQ(std::bitset<32>(all).count(), 6u);
  EXPECT_LT(all, 1u << 6);
  // Outside two planes: the union of their bits.
  EXPECT_EQ(clip_outcode({2, 2, 0, 1}), clip_outcode({2, 0, 0, 1}) | clip_outcode({0, 2, 0, 1}));
  EXPECT_EQ(clip_outcode({-2, 0, -2, 1}), clip_outcode({-2, 0, 0, 1}) | clip_outcode({0, 0, -2, 1}));
  // Behind the eye, w < 0 at the origin: outside all six.
  EXPECT_EQ(clip_outcode({0, 0, 0, -1}), all);
  // Scaling by w > 0 does not change the code (homogeneous).
  EXPECT_EQ(clip_outcode({6, 0, 0, 3}), clip_outcode({2, 0, 0, 1}));
  EXPECT_EQ(clip_outcode({2.9f, 0, 0, 3}), 0u);
}

// Clipped in double, a triangle whose vertices lie 1e6 before and behind the eye keeps the points
// it makes on the near plane there, at w = near (in float they were ~0.05 off, w below 0).
TEST(Clipping, InDoubleTheNearPlanesPointsOfAFarTriangleKeepTheirW) {
  const double near = 0.01;
  const dmat4 P = glm::perspective(glm::radians(40.0), 1.0, near, 1000.0);
  // the plane y = 0 through the eye: two vertices 1e6 behind, one 1e6 ahead
  const dvec3 view[3] = {{-1e6, 0.0, 1e6}, {1e6, 0.0, 1e6}, {0.3, 0.0, -1e6}};
  ClipVertexD in[3];
  for (int k = 0; k < 3; ++k) in[k].clip = P * dvec4(view[k], 1.0), in[k].bary = dvec3(0.0), in[k].bary[k] = 1.0;
  ClipVertexD out[kMaxClippedVertices];
  const int n = clip_polygon_homogeneous(in, 3, out);
  ASSERT_GE(n, 3);
  int on_near = 0;
  for (int i = 0; i < n; ++i) {
    EXPECT_GT(out[i].clip.w, 0.0) << "vertex " << i;
    EXPECT_EQ(out[i].source, -1) << "vertex " << i;  // (every input vertex is outside)
    if (std::fabs(out[i].clip.z + out[i].clip.w) < 1e-9) {
      ++on_near;
      EXPECT_NEAR(out[i].clip.w, near, 1e-9) << "vertex " << i;
    }
  }
  EXPECT_EQ(on_near, 2);
}
