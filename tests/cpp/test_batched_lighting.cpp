// batched_lighting.h: light_batch and add_unshadowed_light give the same bits as the scalar path (ViewLight::sample,
// make_directions, Material::lobes and brdf, as shading.cpp's reflected() forms them) for every
// batchable model and light, over random samples and the edge cases (a sample at the light,
// N·L < 0, N·L = 0, L = -V, grazing light); and which materials and lights may be batched.
// The scalar reference below must round as lumen_core does (-ffp-contract=off): no fused
// multiply-adds here either, whatever flags this file is compiled with (e.g. -march=native).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lumen/batched_lighting.h"
#include "lumen/light.h"
#include "lumen/material.h"
#include "lumen/material_loader.h"

using namespace lumen;

namespace {

uint32_t bits(float x) {
  uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

// Distance in ulps between two floats (the bits on a monotonic integer line); -1 if either is NaN.
int64_t ulps(float a, float b) {
  if (std::isnan(a) || std::isnan(b)) return -1;
  auto ordered = [](float x) {
    const uint32_t u = bits(x);
    return u & 0x80000000u ? -int64_t(u & 0x7fffffffu) : int64_t(u);
  };
  const int64_t d = ordered(a) - ordered(b);
  return d < 0 ? -d : d;
}

struct Sample {
  vec3 p, n, V;
  rgb kd, ks;
  std::string tag;  // which case it is, for the failure messages
};

// A surface sample with what the batched models read (the rest is carried through).
SurfaceSample surface_at(uint32_t sample, vec3 p, vec3 n, vec3 V, rgb kd, rgb ks) {
  SurfaceSample s{};
  s.sample = sample, s.p = p, s.n = n, s.ng = n, s.V = V, s.kd = kd, s.ks = ks;
  return s;
}

struct NamedMaterial {
  std::string name;
  Material m;
  float exponent;  // what the renderer pushes: the model's n, 0 for Lambert
};

struct NamedLight {
  std::string name;
  ViewLight light;
};

Material with_model(ReflectionModel model) {
  Material m;
  m.model = model;
  return m;
}

std::vector<NamedMaterial> batch_materials() {
  return {
      {"Lambert", with_model(Lambert{}), 0.0f},
      {"Phong n=64", with_model(Phong{64.0f}), 64.0f},
      {"Phong n=12.5", with_model(Phong{12.5f}), 12.5f},
      {"Phong n=1e6", with_model(Phong{1e6f}), 1e6f},
      {"Phong n=1", with_model(Phong{1.0f}), 1.0f},
      {"Phong n=65536", with_model(Phong{65536.0f}), 65536.0f},
      {"Blinn-Phong n=64", with_model(BlinnPhong{64.0f}), 64.0f},
      {"Blinn-Phong n=1", with_model(BlinnPhong{1.0f}), 1.0f},
      {"Blinn-Phong n=0", with_model(BlinnPhong{0.0f}), 0.0f},
      {"Blinn-Phong n=12.5", with_model(BlinnPhong{12.5f}), 12.5f},
  };
}

// Positions chosen so that the edge cases below are exact: P - (0, 2, 0) and P/2 are exact.
const vec3 kLightPosition(0.5f, 1.5f, -2.0f);

std::vector<NamedLight> batch_lights() {
  PointLight inverse_square;
  inverse_square.position = kLightPosition;
  inverse_square.intensity = rgb(2.0f, 1.5f, 0.7f);

  PointLight opengl = inverse_square;
  opengl.intensity = rgb(0.9f, 1.1f, 3.0f);
  opengl.attenuation.inverse_square = false;
  opengl.attenuation.a = vec3(1.0f, 0.05f, 0.0125f);

  DirectionalLight oblique;
  oblique.direction = glm::normalize(vec3(0.3f, -1.0f, -0.2f));
  oblique.irradiance = rgb(1.2f, 1.0f, 0.8f);

  DirectionalLight down;  // (0, -1, 0): L = +y exactly, so N·L = 0 exactly for N in the xz plane
  down.irradiance = rgb(0.5f, 2.0f, 1.0f);

  // One light through to_view, as the renderer builds them (the identity view).
  const PointLight moved = inverse_square;
  return {
      {"PointLight 1/d^2", ViewLight{LightModel{inverse_square}, true}},
      {"PointLight 1/(1+0.05d+0.0125d^2)", ViewLight{LightModel{opengl}, true}},
      {"DirectionalLight oblique", ViewLight{LightModel{oblique}, true}},
      {"DirectionalLight (0,-1,0)", ViewLight{LightModel{down}, true}},
      {"PointLight 1/d^2 via to_view", to_view(Light{LightModel{moved}, true}, mat4(1.0f))},
  };
}

vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  for (;;) {
    vec3 v(g(rng), g(rng), g(rng));
    const float len = glm::length(v);
    if (len > 1e-3f) return v / len;
  }
}

// A unit vector perpendicular to u.
vec3 perpendicular(vec3 u, std::mt19937& rng) {
  for (;;) {
    vec3 t = glm::cross(u, random_unit(rng));
    const float len = glm::length(t);
    if (len > 1e-3f) return t / len;
  }
}

// The direction toward the light from p, as the light computes it.
vec3 toward_light(const ViewLight& light, vec3 p) { return light.sample(p).L; }

std::vector<Sample> make_samples(const ViewLight& light, std::mt19937& rng, size_t count) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f), bx(-4.0f, 4.0f), bz(-10.0f, -0.5f);
  std::uniform_real_distribution<float> small(-0.05f, 0.05f);
  auto colour = [&] { return rgb(unit(rng), unit(rng), unit(rng)); };
  std::vector<Sample> s;
  auto add = [&](vec3 p, vec3 n, vec3 V, const std::string& tag) { s.push_back({p, n, V, colour(), colour(), tag}); };
  auto eye = [](vec3 p) { return glm::normalize(-p); };
  const bool point = std::holds_alternative<PointLight>(light.model);

  // Exactly at the light (d = 0: L = +z, E⊥ at the 1 µm floor); and with the light behind.
  if (point) {
    const vec3 P = std::get<PointLight>(light.model).position;
    for (vec3 n : {vec3(0, 0, 1), vec3(0, 0, -1), vec3(1, 0, 0), glm::normalize(vec3(0.2f, 0.3f, 1.0f)),
                   random_unit(rng), random_unit(rng)})
      add(P, n, eye(P), "at the light (d = 0)");
    // d just above the 1e-6 floor and just below it.
    for (float off : {5e-7f, 2e-6f, 1e-4f})
      add(P + vec3(0, 0, off), vec3(0, 0, -1), eye(P + vec3(0, 0, off)), "next to the light");
    // L = (0, 1, 0) exactly (P - p = (0, 2, 0)): N in the xz plane gives N·L = 0 exactly.
    const vec3 below = P - vec3(0, 2, 0);
    for (vec3 n : {vec3(1, 0, 0), vec3(0, 0, 1), vec3(-1, 0, 0), glm::normalize(vec3(1, 0, 1)), vec3(0, 1, 0),
                   vec3(0, -1, 0)})
      add(below, n, eye(below), "L = +y exactly");
    // p halfway between the eye and the light: V = -L exactly (L + V = 0, the half vector undefined).
    const vec3 half = P * 0.5f;
    const vec3 L = toward_light(light, half);
    for (vec3 n : {L, glm::normalize(L + 0.5f * perpendicular(L, rng)), -L, perpendicular(L, rng)})
      add(half, n, eye(half), "V = -L on the eye-light line");
  } else {
    // N·L = 0 exactly where L is an axis (the (0,-1,0) light).
    const vec3 p(0.25f, -0.5f, -3.0f);
    for (vec3 n : {vec3(1, 0, 0), vec3(0, 0, 1), vec3(-1, 0, 0), glm::normalize(vec3(1, 0, 1))})
      add(p, n, eye(p), "N in the plane perpendicular to L");
  }

  // Fixed geometries at random points: N·L < 0, V = -L given directly, V = L, N = L.
  for (int i = 0; i < 24; ++i) {
    const vec3 p(bx(rng), bx(rng), bz(rng));
    const vec3 L = toward_light(light, p);
    const vec3 t = perpendicular(L, rng);
    switch (i % 8) {
      case 0: add(p, -L, eye(p), "N = -L (N·L = -1)"); break;
      case 1: add(p, glm::normalize(-L + 0.3f * t), eye(p), "N·L < 0"); break;
      case 2: add(p, L, -L, "V = -L, N = L"); break;
      case 3: add(p, glm::normalize(L + t), -L, "V = -L, N·L > 0"); break;
      case 4: add(p, L, L, "V = L = N (retroreflection)"); break;
      case 5: add(p, glm::normalize(L + 0.2f * t), L, "V = L"); break;
      case 6: add(p, t, eye(p), "N perpendicular to L (float)"); break;
      default: add(p, L, eye(p), "N = L"); break;
    }
  }

  // Grazing light: N·L about 0 on either side, across the kMinCosine = 1e-6 floor.
  for (float c : {-1e-3f, -1e-6f, -1e-8f, 1e-9f, 1e-7f, 5e-7f, 1e-6f, 2e-6f, 1e-5f, 1e-3f, 1e-2f}) {
    for (int k = 0; k < 3; ++k) {
      const vec3 p(bx(rng), bx(rng), bz(rng));
      const vec3 L = toward_light(light, p);
      const vec3 t = perpendicular(L, rng);
      add(p, glm::normalize(t + c * L), eye(p), "grazing, N·L ~ " + std::to_string(c));
      // The highlight at grazing incidence: the eye along the mirror direction.
      add(p, glm::normalize(t + c * L), glm::normalize(-L + 2.0f * glm::dot(L, t) * t + 0.01f * t), "grazing, V near R");
    }
  }

  // The rest at random: a uniformly random normal, or one near the half vector (the highlight).
  while (s.size() < count) {
    const vec3 p(bx(rng), bx(rng), bz(rng));
    const vec3 V = eye(p);
    const vec3 L = toward_light(light, p);
    const float u = unit(rng);
    if (u < 0.55f) {
      add(p, random_unit(rng), V, "random N");
    } else if (u < 0.85f) {
      vec3 H = L + V;
      if (glm::length(H) < 1e-3f) H = L;
      add(p, glm::normalize(glm::normalize(H) + vec3(small(rng), small(rng), small(rng)) * std::pow(unit(rng), 3.0f)), V,
          "N near H");
    } else {
      add(p, glm::normalize(perpendicular(L, rng) + (unit(rng) * 0.04f - 0.01f) * L), V, "random grazing");
    }
  }
  // kd and ks at their ends on a few samples.
  for (size_t i = 0; i < 16 && i < s.size(); ++i) {
    s[i * 7 % s.size()].kd = rgb(float(i % 2), 0.0f, 1.0f);
    s[i * 11 % s.size()].ks = rgb(1.0f, float(i % 2), 0.0f);
  }
  return s;
}

// What the scalar path gives the sample (shading.cpp's reflected()).
rgb scalar_reference(const Material& m, const ViewLight& light, const Sample& s, LightSample& ls) {
  ls = light.sample(s.p);
  Directions d = make_directions(s.n, ls.L, s.V);
  Lobes l = m.lobes(d);
  return l.cosine > 0.0f ? m.brdf(l, s.kd, s.ks) * ls.E_perp * l.cosine : rgb(0.0f);
}

std::string describe(const Sample& s) {
  std::ostringstream o;
  o.precision(9);
  o << "[" << s.tag << "] p=(" << s.p.x << "," << s.p.y << "," << s.p.z << ") n=(" << s.n.x << "," << s.n.y << ","
    << s.n.z << ") V=(" << s.V.x << "," << s.V.y << "," << s.V.z << ")";
  return o.str();
}

// Compares every output of the batch with the scalar path, to the bit; returns the number of
// mismatching values and reports the first few.
struct Mismatches {
  int count = 0;
  int64_t worst_ulps = 0;
};

void compare_bits(const std::string& where, const Sample& s, const char* what, float batch, float scalar,
                  Mismatches& mm) {
  if (bits(batch) == bits(scalar)) return;
  ++mm.count;
  const int64_t d = ulps(batch, scalar);
  mm.worst_ulps = d < 0 || mm.worst_ulps < 0 ? -1 : std::max(mm.worst_ulps, d);
  if (mm.count <= 8) {
    std::ostringstream o;
    o.precision(9);
    o << where << " " << describe(s) << ": " << what << " batch " << batch << " (0x" << std::hex << bits(batch)
      << ") vs scalar " << scalar << " (0x" << bits(scalar) << std::dec << "), " << d << " ulp";
    ADD_FAILURE() << o.str();
  }
}

// Lights `samples` with each light through one SampleBatch (reused from light to light, as the
// renderer does) and compares with the scalar path. `exponents`: per sample, else the material's.
void check_batch(const NamedMaterial& nm, const std::vector<NamedLight>& lights,
                 const std::vector<std::vector<Sample>>& samples, const std::vector<float>* exponents = nullptr,
                 const std::vector<Material>* per_sample_material = nullptr) {
  SampleBatch b;
  for (size_t li = 0; li < lights.size(); ++li) {
    const NamedLight& nl = lights[li];
    const std::vector<Sample>& ss = samples[li];
    const std::optional<BatchModel> model = batch_model(nm.m);
    ASSERT_TRUE(model.has_value()) << nm.name;
    ASSERT_TRUE(batchable(nl.light)) << nl.name;
    b.model = *model;
    b.reset(ss.size());
    for (size_t i = 0; i < ss.size(); ++i)
      b.push(surface_at(uint32_t(i), ss[i].p, ss[i].n, ss[i].V, ss[i].kd, ss[i].ks), exponents ? (*exponents)[i] : nm.exponent, vec3(0.0f));
    ASSERT_EQ(b.size(), ss.size());
    // add_unshadowed_light adds the same values to what the samples had (here 0.25 in each
    // channel), where they are not 0.
    for (size_t i = 0; i < ss.size(); ++i) b.rad_r[i] = b.rad_g[i] = b.rad_b[i] = 0.25f;
    add_unshadowed_light(b, nl.light);
    light_batch(b, nl.light);

    const std::string where = nm.name + " / " + nl.name;
    Mismatches radiance, geometry;
    int lit = 0, highlight = 0;
    for (size_t i = 0; i < ss.size(); ++i) {
      ASSERT_EQ(b.sample[i], uint32_t(i));
      LightSample ls;
      const Material& m = per_sample_material ? (*per_sample_material)[i] : nm.m;
      const rgb ref = scalar_reference(m, nl.light, ss[i], ls);
      compare_bits(where, ss[i], "out_r", b.out_r[i], ref.x, radiance);
      compare_bits(where, ss[i], "out_g", b.out_g[i], ref.y, radiance);
      compare_bits(where, ss[i], "out_b", b.out_b[i], ref.z, radiance);
      compare_bits(where, ss[i], "Lx", b.Lx[i], ls.L.x, geometry);
      compare_bits(where, ss[i], "Ly", b.Ly[i], ls.L.y, geometry);
      compare_bits(where, ss[i], "Lz", b.Lz[i], ls.L.z, geometry);
      compare_bits(where, ss[i], "distance", b.distance[i], ls.distance, geometry);
      const bool reflects = ref.x > 0.0f || ref.y > 0.0f || ref.z > 0.0f;
      compare_bits(where, ss[i], "rad_r", b.rad_r[i], reflects ? 0.25f + ref.x : 0.25f, radiance);
      compare_bits(where, ss[i], "rad_g", b.rad_g[i], reflects ? 0.25f + ref.y : 0.25f, radiance);
      compare_bits(where, ss[i], "rad_b", b.rad_b[i], reflects ? 0.25f + ref.z : 0.25f, radiance);
      lit += ref.x > 0.0f || ref.y > 0.0f || ref.z > 0.0f;
      // A visible highlight: more than the diffuse part alone.
      const Lobes l = m.lobes(make_directions(ss[i].n, ls.L, ss[i].V));
      highlight += l.cosine > 0.0f && l.specular * l.cosine > 1e-3f;
    }
    EXPECT_EQ(radiance.count, 0) << where << ": " << radiance.count << " of " << 3 * ss.size()
                                 << " radiance values differ, worst " << radiance.worst_ulps << " ulp";
    EXPECT_EQ(geometry.count, 0) << where << ": " << geometry.count << " L/distance values differ, worst "
                                 << geometry.worst_ulps << " ulp";
    // The sweep reaches both sides of the light and, for the specular models, the highlight.
    EXPECT_GT(lit, int(ss.size()) / 5) << where;
    EXPECT_LT(lit, int(ss.size())) << where;
    if (!std::holds_alternative<Lambert>(nm.m.model)) {
      EXPECT_GT(highlight, 0) << where;
    }
  }
}

}  // namespace

namespace {

std::vector<std::vector<Sample>> samples_for(const std::vector<NamedLight>& lights, uint32_t seed, size_t count) {
  std::mt19937 rng(seed);
  std::vector<std::vector<Sample>> out;
  for (const NamedLight& l : lights) out.push_back(make_samples(l.light, rng, count));
  return out;
}

}  // namespace

TEST(BatchedLighting, SameBitsAsTheScalarPathForEveryModelAndLight) {
  const std::vector<NamedLight> lights = batch_lights();
  const auto samples = samples_for(lights, 12345u, 1000);
  for (const NamedMaterial& nm : batch_materials()) {
    SCOPED_TRACE(nm.name);
    check_batch(nm, lights, samples);
  }
}

// Materials of one model with different exponents share a batch (shading.cpp pushes each
// sample's own n): whole exponents of different sizes, and a batch with one non-integer n, which
// sends every sample to power()'s scalar path.
TEST(BatchedLighting, SameBitsWithMixedExponentsInOneBatch) {
  const std::vector<NamedLight> lights = batch_lights();
  const auto samples = samples_for(lights, 777u, 1000);
  const std::vector<float> whole = {0, 1, 2, 3, 7, 32, 64, 100, 128, 1000, 65536};
  const std::vector<float> with_fraction = {1, 64, 12.5f, 65536, 1e6f, 0};
  for (const auto* set : {&whole, &with_fraction}) {
    for (int model = 0; model < 2; ++model) {
      std::vector<float> exponents;
      std::vector<Material> materials;
      for (size_t i = 0; i < samples[0].size(); ++i) {
        const float n = (*set)[i % set->size()];
        exponents.push_back(n);
        materials.push_back(model == 0 ? with_model(Phong{n}) : with_model(BlinnPhong{n}));
      }
      NamedMaterial nm{std::string(model == 0 ? "Phong" : "Blinn-Phong") +
                           (set == &whole ? " mixed whole n" : " mixed n with fractions"),
                       materials[0], 0.0f};
      SCOPED_TRACE(nm.name);
      check_batch(nm, lights, samples, &exponents, &materials);
    }
  }
}

// A batch reused for fewer samples (reset keeps the arrays) gives the same bits as a fresh one.
TEST(BatchedLighting, ReusedBatchMatchesAFreshOne) {
  const std::vector<NamedLight> lights = batch_lights();
  const auto samples = samples_for(lights, 4242u, 600);
  SampleBatch reused;
  reused.model = BatchModel::blinn_phong;
  reused.reset(2000);
  for (int i = 0; i < 2000; ++i) reused.push(surface_at(0, vec3(1, 2, -3), vec3(0, 0, 1), vec3(0, 0, 1), rgb(1), rgb(1)), 1e6f, vec3(0.0f));
  light_batch(reused, lights[0].light);
  reused.reset(samples[1].size());
  SampleBatch fresh;
  fresh.model = BatchModel::blinn_phong;
  fresh.reset(samples[1].size());
  for (size_t i = 0; i < samples[1].size(); ++i) {
    const Sample& s = samples[1][i];
    reused.push(surface_at(uint32_t(i), s.p, s.n, s.V, s.kd, s.ks), 64.0f, vec3(0.0f));
    fresh.push(surface_at(uint32_t(i), s.p, s.n, s.V, s.kd, s.ks), 64.0f, vec3(0.0f));
  }
  ASSERT_EQ(reused.size(), samples[1].size());
  light_batch(reused, lights[1].light);
  light_batch(fresh, lights[1].light);
  for (size_t i = 0; i < samples[1].size(); ++i) {
    EXPECT_EQ(bits(reused.out_r[i]), bits(fresh.out_r[i])) << i;
    EXPECT_EQ(bits(reused.out_g[i]), bits(fresh.out_g[i])) << i;
    EXPECT_EQ(bits(reused.out_b[i]), bits(fresh.out_b[i])) << i;
  }
}

// The exponents' summary follows the samples: found again after each change.
TEST(BatchedLighting, ExponentsFollowTheSamples) {
  SampleBatch b;
  b.model = BatchModel::phong;
  b.reset(8);
  auto push = [&](float n) { b.push(surface_at(0, vec3(0, 0, -1), vec3(0, 0, 1), vec3(0, 0, 1), rgb(1), rgb(1)), n, vec3(0.0f)); };
  for (int i = 0; i < 3; ++i) push(8.0f);
  EXPECT_TRUE(b.exponents().uniform && b.exponents().integer);
  EXPECT_EQ(b.exponents().largest, 8);
  push(16.0f);
  EXPECT_FALSE(b.exponents().uniform);
  EXPECT_TRUE(b.exponents().integer);
  EXPECT_EQ(b.exponents().largest, 16);
  const uint32_t keep[4] = {1, 1, 1, 0};
  b.keep_only(keep);
  EXPECT_TRUE(b.exponents().uniform);
  EXPECT_EQ(b.exponents().largest, 8);
  push(2.5f);  // not an integer: std::pow
  EXPECT_FALSE(b.exponents().integer);
  b.reset(8);
  push(1.0f);
  EXPECT_TRUE(b.exponents().uniform && b.exponents().integer);
  EXPECT_EQ(b.exponents().largest, 1);
}

// Edge cases one at a time, with the values the scalar path is known to give.
TEST(BatchedLighting, EdgeCasesHaveTheExpectedValues) {
  PointLight pl;
  pl.position = kLightPosition;
  pl.intensity = rgb(1.0f);
  const ViewLight light{LightModel{pl}, true};
  SampleBatch b;
  b.model = BatchModel::lambert;
  b.reset(4);
  b.push(surface_at(0, kLightPosition, vec3(0, 0, 1), glm::normalize(-kLightPosition), rgb(1), rgb(0)), 0.0f, vec3(0.0f));  // d = 0
  b.push(surface_at(1, kLightPosition - vec3(0, 2, 0), vec3(1, 0, 0), vec3(0, 0, 1), rgb(1), rgb(0)), 0.0f, vec3(0.0f));     // N·L = 0
  b.push(surface_at(2, kLightPosition - vec3(0, 2, 0), vec3(0, -1, 0), vec3(0, 0, 1), rgb(1), rgb(0)), 0.0f, vec3(0.0f));    // N·L = -1
  b.push(surface_at(3, kLightPosition - vec3(0, 2, 0), vec3(0, 1, 0), vec3(0, 0, 1), rgb(1), rgb(0)), 0.0f, vec3(0.0f));     // N·L = 1
  light_batch(b, light);
  // At the light: L = +z, distance 0, E⊥ = I / (1e-6)², Lambert's kd/π times N·L = 1.
  EXPECT_EQ(b.Lx[0], 0.0f);
  EXPECT_EQ(b.Ly[0], 0.0f);
  EXPECT_EQ(b.Lz[0], 1.0f);
  EXPECT_EQ(b.distance[0], 0.0f);
  EXPECT_TRUE(std::isfinite(b.out_r[0]) && b.out_r[0] > 0.0f) << b.out_r[0];
  EXPECT_EQ(b.out_r[1], 0.0f);
  EXPECT_EQ(b.out_r[2], 0.0f);
  EXPECT_EQ(b.distance[3], 2.0f);
  EXPECT_EQ(b.Ly[3], 1.0f);
  EXPECT_EQ(bits(b.out_r[3]), bits(glm::one_over_pi<float>() * 0.25f));

  // Blinn-Phong with V = -L: no highlight (n > 0), and 0^0 = 1 for n = 0, in both paths.
  for (float n : {64.0f, 0.0f}) {
    const Material m = with_model(BlinnPhong{n});
    SampleBatch bb;
    bb.model = BatchModel::blinn_phong;
    bb.reset(1);
    const vec3 p = kLightPosition - vec3(0, 2, 0);
    bb.push(surface_at(0, p, vec3(0, 1, 0), vec3(0, -1, 0), rgb(0), rgb(1)), n, vec3(0.0f));
    light_batch(bb, light);
    LightSample ls;
    const rgb ref = scalar_reference(m, light, Sample{p, vec3(0, 1, 0), vec3(0, -1, 0), rgb(0), rgb(1), ""}, ls);
    EXPECT_EQ(bits(bb.out_r[0]), bits(ref.x)) << n;
    EXPECT_EQ(bb.out_r[0], n == 0.0f ? 0.25f : 0.0f) << n;  // ks·1/N·L·E⊥·N·L, E⊥ = 1/4
  }
}

TEST(BatchedLighting, BatchModelOfEachMaterial) {
  EXPECT_EQ(batch_model(with_model(Lambert{})), BatchModel::lambert);
  EXPECT_EQ(batch_model(with_model(Phong{64.0f})), BatchModel::phong);
  EXPECT_EQ(batch_model(with_model(BlinnPhong{64.0f})), BatchModel::blinn_phong);
  EXPECT_EQ(batch_model(with_model(Microfacet{})), std::nullopt);
  EXPECT_EQ(batch_model(with_model(Ward{})), std::nullopt);
  // A Fresnel term of any kind keeps a material out of the batches.
  for (auto kind : {FresnelTerm::Kind::dielectric, FresnelTerm::Kind::dielectric_schlick, FresnelTerm::Kind::conductor,
                    FresnelTerm::Kind::conductor_schlick}) {
    for (ReflectionModel model : {ReflectionModel{Lambert{}}, ReflectionModel{Phong{}}, ReflectionModel{BlinnPhong{}}}) {
      Material m = with_model(model);
      m.fresnel.kind = kind;
      EXPECT_EQ(batch_model(m), std::nullopt) << int(kind) << " " << model.index();
    }
  }
  // A dispersive (spectral) material too.
  Material dispersive = with_model(Phong{});
  dispersive.fresnel.dispersive = true;
  EXPECT_EQ(batch_model(dispersive), std::nullopt);

  // The same through the material loader.
  auto load = [](const nlohmann::json& j) {
    std::vector<std::string> warnings;
    return parse_material("m", JsonField(j, "materials.m", "test_batched_lighting.cpp"), warnings);
  };
  using J = nlohmann::json;
  EXPECT_EQ(batch_model(load(J{{"model", "phong"}, {"kd", 0.5}, {"ks", 0.5}, {"n", 20}})), BatchModel::phong);
  EXPECT_EQ(batch_model(load(J{{"model", "blinn_phong"}, {"kd", 0.5}, {"ks", 0.5}, {"n", 20}})), BatchModel::blinn_phong);
  EXPECT_EQ(batch_model(load(J{{"model", "lambert"}, {"kd", 0.5}})), BatchModel::lambert);
  // The loader gives only microfacet materials a Fresnel term ("fresnel" is not a Phong key).
  EXPECT_EQ(batch_model(load(J{{"model", "microfacet"}, {"distribution", "ggx"}, {"roughness", 0.3}})), std::nullopt);
  EXPECT_EQ(batch_model(load(J{{"model", "microfacet"}, {"roughness", 0.2}, {"fresnel", "schlick"}})), std::nullopt);
  EXPECT_EQ(batch_model(load(J{{"model", "microfacet"}, {"eta", {0.2, 0.9, 1.1}}, {"k", {3.9, 2.4, 2.2}}})), std::nullopt);
  EXPECT_EQ(batch_model(load(J{{"model", "ward"}, {"alpha_x", 0.1}, {"alpha_y", 0.4}})), std::nullopt);
}

TEST(BatchedLighting, BatchableLights) {
  EXPECT_TRUE(batchable(ViewLight{LightModel{PointLight{}}, true}));
  EXPECT_TRUE(batchable(ViewLight{LightModel{DirectionalLight{}}, false}));
  EXPECT_TRUE(batchable(to_view(Light{LightModel{PointLight{}}, true}, mat4(1.0f))));
  EXPECT_FALSE(batchable(ViewLight{LightModel{SpotLight{}}, true}));
  EXPECT_FALSE(batchable(ViewLight{LightModel{AreaLight{}}, true}));
  EXPECT_FALSE(batchable(ViewLight{LightModel{GoniometricLight{}}, true}));
}
