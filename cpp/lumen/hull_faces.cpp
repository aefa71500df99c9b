#include "hull_faces.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lumen {
namespace {

// A binary tree of boxes over the vertices: node k holds vertices order[begin, end) and its
// children are 2k + 1 and 2k + 2 (split at the median of the box's longest axis) down to leaves
// of kLeaf vertices.
constexpr size_t kLeaf = 8;

struct VertexTree {
  std::vector<dvec3> lo, hi;
  std::vector<uint32_t> order;
  std::vector<std::pair<uint32_t, uint32_t>> range;
  const std::vector<vec3>* positions;

  explicit VertexTree(const std::vector<vec3>& p) : positions(&p) {
    order.resize(p.size());
    std::iota(order.begin(), order.end(), 0u);
    size_t nodes = 1;
    while (nodes * kLeaf < p.size()) nodes *= 2;
    nodes = 2 * nodes - 1;
    lo.resize(nodes), hi.resize(nodes), range.assign(nodes, {0u, 0u});
    build(0, 0, uint32_t(p.size()));
  }
  void build(size_t k, uint32_t begin, uint32_t end) {
    range[k] = {begin, end};
    dvec3 a(INFINITY), b(-INFINITY);
    for (uint32_t i = begin; i < end; ++i) a = glm::min(a, dvec3((*positions)[order[i]])), b = glm::max(b, dvec3((*positions)[order[i]]));
    lo[k] = a, hi[k] = b;
    if (2 * k + 2 >= lo.size() || end - begin <= kLeaf) return;
    const dvec3 size = b - a;
    const int axis = size.x >= size.y && size.x >= size.z ? 0 : size.y >= size.z ? 1 : 2;
    const uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](uint32_t u, uint32_t v) { return (*positions)[u][axis] < (*positions)[v][axis]; });
    build(2 * k + 1, begin, mid);
    build(2 * k + 2, mid, end);
  }
  // Whether every vertex v has n·v <= limit.
  bool all_behind(const dvec3& n, double limit) const {
    size_t stack[64], top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const size_t k = stack[--top];
      if (range[k].first == range[k].second) continue;
      const dvec3 corner(n.x > 0.0 ? hi[k].x : lo[k].x, n.y > 0.0 ? hi[k].y : lo[k].y, n.z > 0.0 ? hi[k].z : lo[k].z);
      if (glm::dot(n, corner) <= limit) continue;
      if (2 * k + 2 >= lo.size() || range[k].second - range[k].first <= kLeaf) {
        for (uint32_t i = range[k].first; i < range[k].second; ++i)
          if (glm::dot(n, dvec3((*positions)[order[i]])) > limit) return false;
        continue;
      }
      stack[top++] = 2 * k + 1, stack[top++] = 2 * k + 2;
    }
    return true;
  }
};

}  // namespace

HullFaces find_hull_faces(const std::vector<vec3>& positions, const std::vector<uvec3>& triangles) {
  HullFaces hull;
  if (positions.size() < 4 || triangles.empty()) return hull;
  double largest = 0.0;
  for (const vec3& p : positions) largest = std::max({largest, std::fabs(double(p.x)), std::fabs(double(p.y)), std::fabs(double(p.z))});
  hull.tolerance = std::ldexp(largest, -20);
  const VertexTree tree(positions);
  hull.of_triangle.assign(triangles.size(), 0);
  bool any = false;
  for (size_t t = 0; t < triangles.size(); ++t) {
    const dvec3 p0(positions[triangles[t].x]), p1(positions[triangles[t].y]), p2(positions[triangles[t].z]);
    const dvec3 cross = glm::cross(p1 - p0, p2 - p0);
    const double length = glm::length(cross);
    if (!(length > 0.0) || !std::isfinite(length)) continue;
    const dvec3 n = cross / length;
    hull.of_triangle[t] = tree.all_behind(n, glm::dot(n, p0) + hull.tolerance);
    any = any || hull.of_triangle[t];
  }
  if (!any) hull.of_triangle.clear();
  return hull;
}

}  // namespace lumen
