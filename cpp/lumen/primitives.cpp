#include "primitives.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/constants.hpp>

namespace lumen {

Mesh make_rectangle() {
  Mesh m;
  m.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  m.normals.assign(4, vec3(0, 0, 1));
  m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  m.tangents.assign(4, vec3(1, 0, 0));
  return m;
}

Mesh make_box() {
  Mesh m;
  // Each face: its outward normal n and two in-plane axes u, v with u × v = n (CCW from outside).
  const vec3 axes[6][3] = {{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                           {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
                           {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}};
  for (const auto& f : axes) {
    uint32_t base = uint32_t(m.positions.size());
    const vec2 corners[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (vec2 c : corners) {
      m.positions.push_back(f[0] + c.x * f[1] + c.y * f[2]);
      m.normals.push_back(f[0]);
      m.uvs.push_back(0.5f * (c + 1.0f));
      m.tangents.push_back(f[1]);
    }
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 2, base + 3});
  }
  m.closed = true;  // (encloses_volume(), tests/cpp/test_mesh_topology.cpp)
  return m;
}

Mesh make_uv_sphere(int segments) {
  Mesh m;
  const int rings = std::max(2, segments / 2);
  const float pi = glm::pi<float>();
  for (int i = 0; i <= rings; ++i) {
    float theta = pi * float(i) / float(rings);
    for (int j = 0; j <= segments; ++j) {
      float phi = 2.0f * pi * float(j) / float(segments);
      vec3 p(std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi));
      m.positions.push_back(p);
      m.normals.push_back(p);
      m.uvs.push_back({float(j) / float(segments), 1.0f - float(i) / float(rings)});
      m.tangents.push_back(vec3(-std::sin(phi), 0.0f, -std::cos(phi)));  // dP/du: along the parallels
    }
  }
  const uint32_t row = uint32_t(segments + 1);
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      uint32_t a = uint32_t(i) * row + uint32_t(j), b = a + row, c = b + 1, d = a + 1;
      if (i > 0) m.triangles.push_back({a, b, d});          // none at the top pole: zero area
      if (i < rings - 1) m.triangles.push_back({d, b, c});  // none at the bottom pole
    }
  m.closed = true;  // (encloses_volume(), tests/cpp/test_mesh_topology.cpp)
  m.shrink_to_fit();
  return m;
}

int sphere_segments(float radius_px, float tolerance_px) {
  const int lo = 16, hi = 1024;
  if (!(radius_px > tolerance_px)) return lo;
  double c = std::sqrt(1.0 - double(tolerance_px) / double(radius_px));
  double n = std::ceil(glm::pi<double>() / std::acos(c));
  int segments = int(std::min(n, double(hi)));
  segments += segments & 1;
  return std::clamp(segments, lo, hi);
}

}  // namespace lumen
