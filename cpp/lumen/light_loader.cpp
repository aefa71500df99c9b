#include "light_loader.h"

#include <cmath>
#include <filesystem>

#include <glm/gtc/constants.hpp>

#include "lights/ies_profile.h"
#include "transform.h"

namespace lumen {
namespace {

Attenuation parse_attenuation(const JsonField& f) {
  Attenuation att;
  if (auto a = f.find("attenuation")) {
    auto c = a->numbers(3);
    for (int k = 0; k < 3; ++k)
      if (c[k] < 0.0) (*a)[k].fail("attenuation coefficients must be ≥ 0");
    if (c[0] == 0.0 && c[1] == 0.0 && c[2] == 0.0) a->fail("a0, a1 and a2 cannot all be 0");
    att.inverse_square = false;
    att.a = vec3(float(c[0]), float(c[1]), float(c[2]));
  }
  return att;
}

vec3 unit_direction(const JsonField& f) {
  vec3 v = f.vec3_any();
  if (glm::length(v) == 0.0f) f.fail("must not be the zero vector");
  return glm::normalize(v);
}

// Any unit vector perpendicular to n (the luminaire's 0° axis when none is given).
vec3 perpendicular(vec3 n) {
  vec3 a = std::fabs(n.y) < 0.9f ? vec3(0, 1, 0) : vec3(1, 0, 0);
  return glm::normalize(glm::cross(a, n));
}

AreaLight parse_area(const JsonField& f, std::vector<std::string>& warnings) {
  AreaLight a;
  std::string shape = f.at("shape").one_of({"rectangle", "disk", "sphere", "tube"});
  a.shape = shape == "rectangle" ? AreaLight::Shape::rectangle
          : shape == "disk" ? AreaLight::Shape::disk
          : shape == "sphere" ? AreaLight::Shape::sphere : AreaLight::Shape::tube;
  if (auto v = f.find("transform")) a.world_from_light = parse_transform(*v, warnings);
  a.radiance = f.at("radiance").colour();
  if (auto v = f.find("two_sided")) a.two_sided = v->boolean();
  if (auto v = f.find("samples")) a.samples = int(v->integer(1, 65536));
  if (auto v = f.find("method")) {
    std::string m = v->one_of({"auto", "sampled", "exact"});
    a.method = m == "auto" ? AreaLight::Method::automatic
             : m == "sampled" ? AreaLight::Method::sampled : AreaLight::Method::exact;
    if (a.method == AreaLight::Method::exact && !a.is_planar())
      v->fail("the exact (closed-form) method needs a polygonal light: a rectangle or a disk");
  }
  // The area after the transform: a light of zero area gives no light and divides by zero.
  a.set_frame(mat4(1.0f));
  float area = 0.0f;
  for (int k = 0; k < a.samples; ++k) area += a.sample(k, 0u).area;
  if (!(area > 1e-12f) || !std::isfinite(area))
    f.fail("the light's area is " + show_number(area) + " after its transform: it must be above 1e-12 and finite");
  return a;
}

}  // namespace

Light parse_light(const JsonField& f, const std::string& base_dir, std::vector<std::string>& warnings) {
  Light l;
  if (auto v = f.find("name")) v->string();
  std::string type = f.at("type").one_of({"point", "directional", "spot", "area", "goniometric"});
  if (auto v = f.find("shadows")) l.casts_shadows = v->boolean();
  if (type == "point") {
    f.warn_unknown_keys({"type", "position", "intensity", "attenuation", "shadows", "name"}, warnings);
    PointLight p;
    p.position = f.at("position").vec3_any();
    p.intensity = f.at("intensity").colour();
    p.attenuation = parse_attenuation(f);
    l.model = p;
  } else if (type == "directional") {
    f.warn_unknown_keys({"type", "direction", "irradiance", "shadows", "name"}, warnings);
    DirectionalLight d;
    d.direction = unit_direction(f.at("direction"));
    d.irradiance = f.at("irradiance").colour();
    l.model = d;
  } else if (type == "spot") {
    f.warn_unknown_keys({"type", "position", "direction", "intensity", "exponent", "cutoff_deg", "attenuation",
                         "shadows", "name"}, warnings);
    SpotLight s;
    s.position = f.at("position").vec3_any();
    s.direction = unit_direction(f.at("direction"));
    s.intensity = f.at("intensity").colour();
    if (auto v = f.find("exponent")) s.exponent = float(v->number_in(0.0, 1e6));
    if (auto v = f.find("cutoff_deg")) {
      double c = v->number();
      if (!(c > 0.0 && c <= 180.0)) v->fail("must be in (0, 180], got " + show_number(c));
      s.cos_cutoff = float(std::cos(glm::radians(c)));
    }
    s.attenuation = parse_attenuation(f);
    l.model = s;
  } else if (type == "area") {
    f.warn_unknown_keys({"type", "shape", "transform", "radiance", "two_sided", "samples", "method", "shadows",
                         "name"}, warnings);
    l.model = parse_area(f, warnings);
  } else {
    f.warn_unknown_keys({"type", "position", "file", "direction", "horizontal_zero", "colour", "color", "scale",
                         "attenuation", "shadows", "name"}, warnings);
    GoniometricLight g;
    g.position = f.at("position").vec3_any();
    JsonField file = f.at("file");
    std::filesystem::path path = file.string();
    if (path.is_relative()) path = std::filesystem::path(base_dir) / path;
    g.profile = std::make_shared<const IesProfile>(load_ies(path.lexically_normal().string(), file.source_prefix()));
    // (valid LM-63, and a light that lights nothing: said, not refused)
    if (!(g.profile->max_candela > 0.0f))
      warnings.push_back(file.source_prefix() +
                         ": the profile is 0 cd in every direction (its candela values times the multiplier, in "
                         "float): the light gives no light");
    else if (g.profile->vertical_deg.size() == 1)
      warnings.push_back(file.source_prefix() + ": the profile has one vertical angle (" +
                         show_number(g.profile->vertical_deg[0]) +
                         "°): it lights only the directions at that angle from its axis");
    vec3 nadir = f.has("direction") ? unit_direction(f.at("direction")) : vec3(0, -1, 0);
    vec3 zero = f.has("horizontal_zero") ? f.at("horizontal_zero").vec3_any() : perpendicular(nadir);
    zero -= nadir * glm::dot(nadir, zero);
    if (glm::length(zero) < 1e-6f) f.at("horizontal_zero").fail("must not be parallel to the direction");
    zero = glm::normalize(zero);
    // LM-63 type C: horizontal angles grow counter-clockwise seen from above the luminaire, that
    // is about the upward axis -nadir: 90° is the 0° axis turned a quarter turn about it.
    g.frame = mat3(zero, glm::cross(zero, nadir), nadir);
    if (f.has("color") && f.has("colour")) f.fail("give \"color\" or \"colour\", not both");
    g.colour = f.has("colour") ? f.at("colour").colour() : f.has("color") ? f.at("color").colour() : rgb(1.0f);
    if (auto v = f.find("scale")) g.colour *= float(v->number_in(0.0, 1e30));
    g.attenuation = parse_attenuation(f);
    l.model = g;
  }
  return l;
}

}  // namespace lumen
