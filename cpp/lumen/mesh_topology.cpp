#include "mesh_topology.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace lumen {

// Each position's welded vertex: positions in the same cell of a grid 1e-6 of the extent wide.
static std::vector<uint32_t> weld(const std::vector<vec3>& positions, vec3 lower, float extent) {
  struct CellHash {
    size_t operator()(const std::array<int64_t, 3>& c) const {
      return size_t(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
    }
  };
  std::unordered_map<std::array<int64_t, 3>, uint32_t, CellHash> cells;
  cells.reserve(positions.size());
  std::vector<uint32_t> id(positions.size());
  const double cell = 1e-6 * double(extent);
  for (size_t i = 0; i < positions.size(); ++i) {
    const dvec3 q = glm::round(dvec3(positions[i] - lower) / cell);
    id[i] = cells.emplace(std::array<int64_t, 3>{int64_t(q.x), int64_t(q.y), int64_t(q.z)}, uint32_t(cells.size()))
                .first->second;
  }
  return id;
}

static uint32_t find_root(std::vector<uint32_t>& parent, uint32_t v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

bool encloses_volume(const Mesh& m) {
  if (m.triangles.size() < 4 || m.positions.empty()) return false;
  vec3 lower = m.positions[0], upper = m.positions[0];
  for (const vec3& p : m.positions) lower = glm::min(lower, p), upper = glm::max(upper, p);
  const vec3 size = upper - lower;
  const float extent = std::max({size.x, size.y, size.z});
  if (!(extent > 0.0f)) return false;
  const std::vector<uint32_t> id = weld(m.positions, lower, extent);
  const size_t nv = size_t(*std::max_element(id.begin(), id.end())) + 1;

  // The directed edges a→b of the triangles that welding leaves whole, by their first vertex.
  std::vector<uvec3> faces;
  faces.reserve(m.triangles.size());
  for (const uvec3& t : m.triangles) {
    const uvec3 w(id[t.x], id[t.y], id[t.z]);
    if (w.x != w.y && w.y != w.z && w.z != w.x) faces.push_back(w);
  }
  if (faces.size() < 4) return false;  // (a tetrahedron is the least solid)
  std::vector<uint32_t> start(nv + 1, 0), to(faces.size() * 3);
  for (const uvec3& f : faces)
    for (int k = 0; k < 3; ++k) ++start[f[k] + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (const uvec3& f : faces)
    for (int k = 0; k < 3; ++k) to[fill[f[k]]++] = f[(k + 1) % 3];
  for (size_t v = 0; v < nv; ++v) std::sort(to.begin() + start[v], to.begin() + start[v + 1]);
  // Each edge once in each direction: a→b is unique among a's edges, and b→a among b's.
  auto count = [&](uint32_t a, uint32_t b) {
    auto range = std::equal_range(to.begin() + start[a], to.begin() + start[a + 1], b);
    return range.second - range.first;
  };
  std::vector<uint32_t> parent(nv);
  std::iota(parent.begin(), parent.end(), 0u);
  for (uint32_t a = 0; a < nv; ++a)
    for (uint32_t k = start[a]; k < start[a + 1]; ++k) {
      const uint32_t b = to[k];
      if ((k > start[a] && to[k - 1] == b) || count(b, a) != 1) return false;
      parent[find_root(parent, a)] = find_root(parent, b);
    }

  // Each connected piece's signed volume ⅙ Σ p_a · (p_b × p_c), about the box's centre.
  std::vector<dvec3> where(nv);
  for (size_t i = 0; i < m.positions.size(); ++i) where[id[i]] = dvec3(m.positions[i]) - dvec3(lower + 0.5f * size);
  std::unordered_map<uint32_t, double> volume;
  for (const uvec3& f : faces)
    volume[find_root(parent, f.x)] += glm::dot(where[f.x], glm::cross(where[f.y], where[f.z])) / 6.0;
  // (clearly positive: a flat closed pillow, as a quad with both windings, has none)
  const double least = 1e-6 * double(extent) * double(extent) * double(extent);
  for (const auto& piece : volume)
    if (!(piece.second > least)) return false;
  return true;
}

}  // namespace lumen
