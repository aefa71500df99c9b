#include "hull_faces.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "parallel.h"
#include "simd.h"

namespace lumen {
namespace {

using simd::floats;
constexpr size_t kLeaf = 128;  // vertices a leaf holds: whole SIMD groups

// A binary tree over the vertices: node k holds the vertices [begin, end) of the sorted copy
// (x, y, z, padded with copies of a leaf's first vertex to whole leaves), its children are 2k + 1
// and 2k + 2 (the halves at the median of its box's longest axis) down to leaves of kLeaf
// vertices. Two bounds on max n·v over a node's vertices v: its box's corner farthest along n,
// and, from the node's extent along m, its direction from the mesh's centre,
//   n·v = m·v + (n - m)·c + (n - m)·(v - c) <= max m·v + (n - m)·c + |n - m|·ρ
// (c its vertices' centre, ρ their largest distance from it), which is tight where n is near m:
// at the nodes around a face of a convex mesh, which the box's corner overshoots most.
struct VertexTree {
  std::vector<float> lo, hi;  // 3 per node
  struct Cone {
    dvec3 m, c;
    double reach, rho;  // max m·v, max |v - c|
  };
  std::vector<Cone> cone;
  dvec3 centre{0.0};
  std::vector<std::pair<uint32_t, uint32_t>> range;
  std::vector<float> x, y, z;
  std::vector<uint32_t> order;
  const std::vector<vec3>& p;

  explicit VertexTree(const std::vector<vec3>& positions) : p(positions) {
    order.resize(p.size());
    std::iota(order.begin(), order.end(), 0u);
    size_t leaves = 1;
    while (leaves * kLeaf < p.size()) leaves *= 2;
    const size_t nodes = 2 * leaves - 1;
    lo.resize(3 * nodes), hi.resize(3 * nodes), range.assign(nodes, {0u, 0u}), cone.resize(nodes);
    for (const vec3& v : p) centre += dvec3(v);
    centre /= double(p.size());
    x.reserve(leaves * kLeaf), y.reserve(leaves * kLeaf), z.reserve(leaves * kLeaf);
    build(0, 0, uint32_t(p.size()));
  }
  bool leaf(size_t k) const { return 2 * k + 2 >= range.size() || range[k].second - range[k].first <= kLeaf; }
  void build(size_t k, uint32_t begin, uint32_t end) {
    vec3 a(INFINITY), b(-INFINITY);
    for (uint32_t i = begin; i < end; ++i) a = glm::min(a, p[order[i]]), b = glm::max(b, p[order[i]]);
    for (int c = 0; c < 3; ++c) lo[3 * k + c] = a[c], hi[3 * k + c] = b[c];
    Cone& q = cone[k];
    q.c = dvec3(0.0);
    for (uint32_t i = begin; i < end; ++i) q.c += dvec3(p[order[i]]);
    q.c /= double(std::max(1u, end - begin));
    const double away = glm::length(q.c - centre);
    q.m = away > 0.0 ? (q.c - centre) / away : dvec3(0.0, 0.0, 1.0);
    q.reach = -INFINITY, q.rho = 0.0;
    for (uint32_t i = begin; i < end; ++i)
      q.reach = std::max(q.reach, glm::dot(q.m, dvec3(p[order[i]]))), q.rho = std::max(q.rho, glm::length(dvec3(p[order[i]]) - q.c));
    if (2 * k + 2 >= range.size() || end - begin <= kLeaf) {
      range[k] = {uint32_t(x.size()), uint32_t(x.size() + (end - begin))};
      for (uint32_t i = begin; i < end; ++i) x.push_back(p[order[i]].x), y.push_back(p[order[i]].y), z.push_back(p[order[i]].z);
      const vec3 first = p[order[begin]];
      while (x.size() % kLeaf != 0) x.push_back(first.x), y.push_back(first.y), z.push_back(first.z);
      range[k].second = uint32_t(x.size());
      return;
    }
    const vec3 size = b - a;
    const int axis = size.x >= size.y && size.x >= size.z ? 0 : size.y >= size.z ? 1 : 2;
    const uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](uint32_t u, uint32_t v) { return p[u][axis] < p[v][axis]; });
    build(2 * k + 1, begin, mid);
    build(2 * k + 2, mid, end);
    range[k] = {range[2 * k + 1].first, range[2 * k + 2].second};
  }
  // Whether every vertex v has n·v <= limit. In float where that is clear by `margin` (more than
  // the float evaluation's rounding), else in double.
  bool all_behind(const dvec3& n, double limit, float margin) const {
    const float nx = float(n.x), ny = float(n.y), nz = float(n.z);
    const float below = float(limit) - margin;
    size_t stack[64], top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const size_t k = stack[--top];
      const float* l = &lo[3 * k];
      const float* h = &hi[3 * k];
      if ((nx > 0.0f ? nx * h[0] : nx * l[0]) + (ny > 0.0f ? ny * h[1] : ny * l[1]) +
              (nz > 0.0f ? nz * h[2] : nz * l[2]) <= below)
        continue;
      const Cone& q = cone[k];
      if (q.reach + glm::dot(n - q.m, q.c) + glm::length(n - q.m) * q.rho * (1.0 + 1e-12) <= limit) continue;
      if (!leaf(k)) {
        stack[top++] = 2 * k + 1, stack[top++] = 2 * k + 2;
        continue;
      }
      for (uint32_t i = range[k].first; i < range[k].second; i += uint32_t(floats::size())) {
        const floats d = nx * simd::load(&x[i]) + ny * simd::load(&y[i]) + nz * simd::load(&z[i]);
        if (simd::stdx::all_of(d <= below)) continue;
        for (size_t j = 0; j < floats::size(); ++j)
          if (d[j] > below && n.x * double(x[i + j]) + n.y * double(y[i + j]) + n.z * double(z[i + j]) > limit) return false;
      }
    }
    return true;
  }
};

}  // namespace

HullFaces find_hull_faces(const std::vector<vec3>& positions, const std::vector<uvec3>& triangles, int threads) {
  HullFaces hull;
  if (positions.size() < 4 || triangles.empty()) return hull;
  double largest = 0.0;
  for (const vec3& p : positions) largest = std::max({largest, std::fabs(double(p.x)), std::fabs(double(p.y)), std::fabs(double(p.z))});
  if (!(largest > 0.0) || !std::isfinite(largest)) return hull;
  hull.tolerance = std::ldexp(largest, -20);
  // n·v in float is off by at most a few roundings of |v|₁ <= 3·largest (2^-24 each): 3 tolerances.
  const float margin = float(3.0 * hull.tolerance);
  const VertexTree tree(positions);
  hull.of_triangle.assign(triangles.size(), 0);
  constexpr size_t kChunk = 4096;
  std::vector<uint8_t> any((triangles.size() + kChunk - 1) / kChunk, 0);
  parallel_for(any.size(), resolve_thread_count(threads), [&](size_t c, int) {
    for (size_t t = c * kChunk; t < std::min(triangles.size(), (c + 1) * kChunk); ++t) {
      const dvec3 p0(positions[triangles[t].x]), p1(positions[triangles[t].y]), p2(positions[triangles[t].z]);
      const dvec3 cross = glm::cross(p1 - p0, p2 - p0);
      const double length = glm::length(cross);
      if (!(length > 0.0) || !std::isfinite(length)) continue;
      const dvec3 n = cross / length;
      hull.of_triangle[t] = tree.all_behind(n, glm::dot(n, p0) + hull.tolerance, margin);
      any[c] |= hull.of_triangle[t];
    }
  });
  if (std::find(any.begin(), any.end(), 1) == any.end()) hull.of_triangle.clear();
  return hull;
}

}  // namespace lumen
