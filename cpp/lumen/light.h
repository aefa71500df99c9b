// The scene's lights: a std::variant of the light models, and what a light gives a surface point.
// Every light is a set of point-like samples (one for point, spot, goniometric and directional
// lights; `samples` for area lights, SPEC.md); sample k gives a point p the direction L toward
// it, the distance a shadow ray must cover (infinite for directional lights) and the irradiance
// at normal incidence E⊥ (so that the reflected radiance is f·max(0, N·L)·E⊥).
#pragma once
#include <cmath>
#include <limits>
#include <string>
#include <variant>

#include "lights/area_light.h"
#include "lights/directional_light.h"
#include "lights/goniometric_light.h"
#include "lights/point_light.h"
#include "lights/spot_light.h"

namespace lumen {

using LightModel = std::variant<PointLight, DirectionalLight, SpotLight, AreaLight, GoniometricLight>;

struct Light {
  LightModel model;
  bool casts_shadows = true;  // "shadows": false per light, as engines allow
  std::string where;          // JSON path, for messages: "lights[1]"
};

struct LightSample {
  vec3 L;
  float distance;
  rgb E_perp;
};

// A point of a light: its position (the light's own for point-like lights), and for area
// lights the surface normal there and the area the point stands for.
using LightPoint = AreaLight::Point;

// The same light with its position/direction moved into view space, ready to be sampled.
struct ViewLight {
  LightModel model;
  bool casts_shadows;

  int sample_count() const {
    const auto* a = std::get_if<AreaLight>(&model);
    return a ? a->samples : 1;
  }

  // Point k of sample_count(); `pattern` decorrelates the area lights' point sets between
  // shading samples (sample_pattern.h). Directional lights have none (unused).
  LightPoint point(int k = 0, uint32_t pattern = 0) const {
    if (const auto* al = std::get_if<AreaLight>(&model)) return al->sample(k, pattern);
    vec3 position = std::visit([](const auto& l) -> vec3 {
      using T = std::decay_t<decltype(l)>;
      if constexpr (std::is_same_v<T, PointLight> || std::is_same_v<T, SpotLight> || std::is_same_v<T, GoniometricLight>)
        return l.position;
      else
        return vec3(0.0f);
    }, model);
    return {position, vec3(0.0f), 0.0f};
  }

  // What the light point x gives the surface point p.
  LightSample sample_from(vec3 p, const LightPoint& x) const {
    if (const auto* dl = std::get_if<DirectionalLight>(&model))
      return {-dl->direction, std::numeric_limits<float>::infinity(), dl->irradiance};
    vec3 to = x.position - p;
    float d2 = glm::dot(to, to);
    float d = std::sqrt(d2);
    vec3 L = d > 0.0f ? to / d : vec3(0.0f, 0.0f, 1.0f);
    if (const auto* al = std::get_if<AreaLight>(&model)) {
      if (!(d > 0.0f)) return {L, 0.0f, rgb(0.0f)};
      float cos_light = glm::dot(x.normal, -L);
      if (al->two_sided) cos_light = std::fabs(cos_light);
      if (cos_light <= 0.0f) return {L, d, rgb(0.0f)};
      // Near field: d² floored at the point's own area (the point-set model's 1/d² pole).
      return {L, d, al->radiance * (cos_light * x.area / std::max(d2, x.area))};
    }
    if (const auto* pl = std::get_if<PointLight>(&model)) return {L, d, pl->intensity * pl->attenuation(d)};
    if (const auto* sl = std::get_if<SpotLight>(&model))
      return {L, d, sl->intensity * (sl->falloff(L) * sl->attenuation(d))};
    const auto& gl = std::get<GoniometricLight>(model);
    return {L, d, gl.intensity_toward(-L) * gl.attenuation(d)};
  }

  LightSample sample(vec3 p, int k = 0, uint32_t pattern = 0) const { return sample_from(p, point(k, pattern)); }
};

inline ViewLight to_view(const Light& light, const mat4& view_from_world) {
  ViewLight v{light.model, light.casts_shadows};
  const mat3 rot(view_from_world);
  std::visit([&](auto& l) {
    using T = std::decay_t<decltype(l)>;
    if constexpr (std::is_same_v<T, DirectionalLight>) {
      l.direction = glm::normalize(rot * l.direction);
    } else if constexpr (std::is_same_v<T, AreaLight>) {
      l.set_frame(view_from_world);
    } else {
      l.position = vec3(view_from_world * vec4(l.position, 1.0f));
      if constexpr (std::is_same_v<T, SpotLight>) l.direction = glm::normalize(rot * l.direction);
      if constexpr (std::is_same_v<T, GoniometricLight>) l.frame = rot * l.frame;
    }
  }, v.model);
  return v;
}

}  // namespace lumen
