#include "area_light.h"

#include <cmath>

#include <glm/gtc/constants.hpp>

#include "../primitives.h"
#include "../sample_pattern.h"

namespace lumen {

void AreaLight::set_frame(const mat4& frame_from_world) {
  frame_from_light = frame_from_world * world_from_light;
  mat3 m(frame_from_light);
  normal_matrix = glm::transpose(glm::inverse(m));
  det = std::fabs(glm::determinant(m));
  emitter_normal = glm::normalize(normal_matrix * vec3(0, 0, 1));
  outline.clear();
  if (is_planar()) {
    outline.resize(kMaxIrradiancePolygon);
    outline.resize(size_t(polygon(outline.data(), kMaxIrradiancePolygon)));
  }
}

float AreaLight::model_area() const {
  const float pi = glm::pi<float>();
  switch (shape) {
    case Shape::rectangle: return 4.0f;
    case Shape::disk: return pi;
    default: return 4.0f * pi;  // sphere: 4π·1²; tube: 2π·1 around · 2 long
  }
}

// Shirley & Chiu, "A low distortion map between disk and square" (1997): area-preserving, so a
// stratified square pattern stays stratified on the disk.
static vec2 concentric_disk(vec2 u) {
  vec2 o = 2.0f * u - 1.0f;
  if (o.x == 0.0f && o.y == 0.0f) return vec2(0.0f);
  const float q = glm::quarter_pi<float>();
  float r, phi;
  if (std::fabs(o.x) > std::fabs(o.y)) {
    r = o.x;
    phi = q * (o.y / o.x);
  } else {
    r = o.y;
    phi = 2.0f * q - q * (o.x / o.y);
  }
  return r * vec2(std::cos(phi), std::sin(phi));
}

std::shared_ptr<const AreaLight::Pattern> AreaLight::draw_pattern(uint64_t seed, int samples, int sets) {
  if (samples > 1024 || samples < 1) return nullptr;  // that many sets of that many points would not pay
  auto out = std::make_shared<Pattern>();
  out->seed = seed, out->samples = samples, out->sets = std::max(1, sets);
  out->points.resize(size_t(out->sets) * size_t(samples));
  for (int set = 0; set < out->sets; ++set) {
    uint32_t p = pattern_hash(samples, set, 0x5eed, seed);
    for (int k = 0; k < samples; ++k) out->points[size_t(set) * size_t(samples) + size_t(k)] = stratified_sample(k, samples, p);
  }
  return out;
}

AreaLight::Point AreaLight::sample(int k, uint32_t hash) const {
  vec2 u = pattern && pattern->samples == samples
               ? pattern->points[size_t(hash % uint32_t(pattern->sets)) * size_t(samples) + size_t(k)]
               : stratified_sample(k, samples, hash);
  vec3 p, n;
  const float two_pi = glm::two_pi<float>();
  switch (shape) {
    case Shape::rectangle:
      p = vec3(2.0f * u.x - 1.0f, 2.0f * u.y - 1.0f, 0.0f);
      n = vec3(0, 0, 1);
      break;
    case Shape::disk:
      p = vec3(concentric_disk(u), 0.0f);
      n = vec3(0, 0, 1);
      break;
    case Shape::sphere: {  // uniform in z and φ: uniform in area (Archimedes)
      float z = 1.0f - 2.0f * u.x, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = two_pi * u.y;
      p = vec3(r * std::cos(phi), r * std::sin(phi), z);
      n = p;
      break;
    }
    default: {  // tube
      float phi = two_pi * u.y;
      p = vec3(2.0f * u.x - 1.0f, std::cos(phi), std::sin(phi));
      n = vec3(0.0f, std::cos(phi), std::sin(phi));
    }
  }
  vec3 nw = normal_matrix * n;
  float len = glm::length(nw);
  // The transformed area element: dA' = |det M| · |M^-T n| · dA.
  return {vec3(frame_from_light * vec4(p, 1.0f)), nw / len, model_area() * det * len / float(samples)};
}

int AreaLight::polygon(vec3* out, int segments) const {
  if (shape == Shape::rectangle) {
    const vec2 c[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (int i = 0; i < 4; ++i) out[i] = vec3(frame_from_light * vec4(c[i], 0.0f, 1.0f));
    return 4;
  }
  for (int i = 0; i < segments; ++i) {
    float phi = glm::two_pi<float>() * float(i) / float(segments);
    out[i] = vec3(frame_from_light * vec4(std::cos(phi), std::sin(phi), 0.0f, 1.0f));
  }
  return segments;
}

Mesh make_area_light_mesh(AreaLight::Shape shape, int segments) {
  switch (shape) {
    case AreaLight::Shape::rectangle: return make_rectangle();
    case AreaLight::Shape::sphere: return make_uv_sphere(segments);
    case AreaLight::Shape::disk: {
      Mesh m;
      m.positions.push_back(vec3(0.0f));
      m.uvs.push_back(vec2(0.5f));
      for (int i = 0; i < segments; ++i) {
        float phi = glm::two_pi<float>() * float(i) / float(segments);
        m.positions.push_back(vec3(std::cos(phi), std::sin(phi), 0.0f));
        m.uvs.push_back(0.5f * vec2(std::cos(phi), std::sin(phi)) + 0.5f);
      }
      m.normals.assign(m.positions.size(), vec3(0, 0, 1));
      for (int i = 0; i < segments; ++i)
        m.triangles.push_back({0u, uint32_t(1 + i), uint32_t(1 + (i + 1) % segments)});
      return m;
    }
    default: {  // tube: the open cylinder, normals outward
      Mesh m;
      for (int i = 0; i <= segments; ++i) {
        float phi = glm::two_pi<float>() * float(i) / float(segments);
        vec3 r(0.0f, std::cos(phi), std::sin(phi));
        for (float x : {-1.0f, 1.0f}) {
          m.positions.push_back(vec3(x, r.y, r.z));
          m.normals.push_back(r);
          m.uvs.push_back(vec2(0.5f * (x + 1.0f), float(i) / float(segments)));
        }
      }
      for (int i = 0; i < segments; ++i) {
        uint32_t a = uint32_t(2 * i), b = a + 1, c = a + 2, d = a + 3;
        m.triangles.push_back({a, c, b});  // counter-clockwise seen from outside
        m.triangles.push_back({b, c, d});
      }
      return m;
    }
  }
}

}  // namespace lumen
