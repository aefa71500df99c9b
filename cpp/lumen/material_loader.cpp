#include "material_loader.h"

#include <filesystem>

#include "spectral/tables.h"
#include "texture.h"

namespace lumen {
namespace {

float phong_exponent(const JsonField& f) {
  double n = f.number();
  if (n < 1.0) f.fail("the Phong exponent must be ≥ 1, got " + show_number(n));
  return float(n);
}

rgb colour_or(const JsonField& f, const char* key, rgb fallback) {
  return f.has(key) ? f.at(key).colour() : fallback;
}

// A colour, or an image texture: "file.png" or {"texture": "file.png", "wrap": "repeat" | "clamp",
// "filter": "trilinear" | "bilinear" | "nearest", "srgb": true, "scale": colour}. A textured
// colour's constant value is the image's mean (used where there is no UV, as in brdf()).
// The file may also be {"$image": k}, an image handed over in `images`.
rgb colour_or_texture(const JsonField& f, const char* key, rgb fallback, const std::string& base_dir,
                      const ImageTable& images, std::shared_ptr<const Texture>& texture,
                      std::vector<std::string>& warnings) {
  auto v = f.find(key);
  if (!v) return fallback;
  if (!v->json().is_string() && !v->json().is_object()) return v->colour();
  JsonField file = v->json().is_string() ? *v : v->at("texture");
  bool srgb = true;
  if (v->json().is_object()) {
    v->warn_unknown_keys({"texture", "wrap", "filter", "srgb", "scale"}, warnings);
    if (auto s = v->find("srgb")) srgb = s->boolean();
  }
  std::shared_ptr<Texture> t;
  if (file.json().is_object() && !images.empty()) {
    const EncodedImage& image = images[size_t(file.at("$image").integer(0, (long long)images.size() - 1))];
    t = decode_texture(image.bytes, image.name, file.source_prefix(), srgb);
  } else {
    std::filesystem::path path = file.string();
    if (path.is_relative()) path = std::filesystem::path(base_dir) / path;
    t = load_texture(path.lexically_normal().string(), file.source_prefix(), srgb);
  }
  if (v->json().is_object()) {
    if (auto w = v->find("wrap")) t->wrap = w->one_of({"repeat", "clamp"}) == "repeat" ? Texture::Wrap::repeat : Texture::Wrap::clamp;
    if (auto w = v->find("filter")) {
      std::string m = w->one_of({"trilinear", "bilinear", "nearest"});
      t->filter = m == "trilinear" ? Texture::Filter::trilinear : m == "bilinear" ? Texture::Filter::bilinear : Texture::Filter::nearest;
    }
    if (auto s = v->find("scale")) t->scale = s->colour();
  }
  texture = t;
  return t->scale * t->levels.back().texels[0];
}

// The largest index (η, k, Cauchy's A and B) taken: real materials stay below ~100, a glTF
// material's F0 near 1 reaches 4e6 (gltf_loader.cpp); from ~2e19 on, the Fresnel equations'
// squares overflow float (NaN pixels).
constexpr double kMaxIndex = 1e7;

// "ior": a number, [r, g, b], or {"cauchy": [A, B]} with n(λ) = A + B/λ², λ in µm.
void parse_ior(const JsonField& f, FresnelTerm& fr) {
  if (f.json().is_object()) {
    auto c = f.at("cauchy").numbers(2);
    if (!(c[0] > 0.0 && c[0] <= kMaxIndex)) f.at("cauchy")[0].fail("Cauchy's A must be in (0, 1e7]");
    if (!(c[1] >= 0.0 && c[1] <= kMaxIndex)) f.at("cauchy")[1].fail("Cauchy's B must be in [0, 1e7] (µm²)");
    fr.cauchy_a = float(c[0]);
    fr.cauchy_b = float(c[1]);
    fr.dispersive = true;
    fr.ior = rgb(float(c[0]));
    return;
  }
  rgb v = f.colour();
  for (int i = 0; i < 3; ++i)
    if (!(v[i] > 0.0f && v[i] <= kMaxIndex)) f.fail("an index of refraction must be in (0, 1e7]");
  fr.ior = v;
}

Microfacet parse_microfacet(const JsonField& f, Material& m) {
  Microfacet mf;
  if (auto v = f.find("distribution")) {
    std::string d = v->one_of({"blinn", "beckmann", "ggx"});
    mf.distribution = d == "blinn" ? Microfacet::Distribution::blinn
                    : d == "beckmann" ? Microfacet::Distribution::beckmann : Microfacet::Distribution::ggx;
  }
  if (auto v = f.find("geometry"))
    mf.geometry = v->one_of({"vcavity", "smith"}) == "vcavity" ? Microfacet::Geometry::vcavity : Microfacet::Geometry::smith;
  if (auto v = f.find("form"))
    mf.form = v->one_of({"lecture", "normalized"}) == "lecture" ? Microfacet::Form::lecture : Microfacet::Form::normalized;
  if (auto v = f.find("roughness")) mf.roughness = float(v->number_in(0.0, 1.0));

  FresnelTerm& fr = m.fresnel;
  const bool has_metal = f.has("metal"), has_eta = f.has("eta") || f.has("k");
  if (has_metal && has_eta) f.fail("give either \"metal\" or \"eta\" and \"k\", not both");
  if (has_metal) {
    JsonField v = f.at("metal");
    fr.metal = spectral::find_metal(v.string());
    if (!fr.metal) {
      std::string list;
      for (const std::string& s : spectral::metal_symbols()) list += (list.empty() ? "\"" : ", \"") + s + "\"";
      v.fail("no table for metal \"" + v.string() + "\" (known: " + list + ")");
    }
  }
  if (has_eta) {
    fr.eta = f.at("eta").colour();
    fr.k = f.at("k").colour();
    for (int i = 0; i < 3; ++i) {
      if (!(fr.eta[i] > 0.0f && fr.eta[i] <= kMaxIndex)) f.at("eta").fail("a conductor's η must be in (0, 1e7]");
      if (!(fr.k[i] >= 0.0f && fr.k[i] <= kMaxIndex)) f.at("k").fail("a conductor's k must be in [0, 1e7]");
    }
  }
  const bool conductor_data = has_metal || has_eta;
  std::string kind = f.has("fresnel") ? f.at("fresnel").one_of({"exact", "schlick", "conductor"})
                                      : (conductor_data ? "conductor" : "exact");
  if (kind == "conductor") {
    if (!conductor_data) f.at("fresnel").fail("\"conductor\" needs \"metal\" or \"eta\" and \"k\"");
    fr.kind = FresnelTerm::Kind::conductor;
  } else if (kind == "schlick") {
    fr.kind = conductor_data ? FresnelTerm::Kind::conductor_schlick : FresnelTerm::Kind::dielectric_schlick;
  } else {
    if (conductor_data) f.at("fresnel").fail("\"exact\" is the dielectric formula; use \"conductor\" for a metal");
    fr.kind = FresnelTerm::Kind::dielectric;
  }
  if (auto v = f.find("ior")) {
    if (conductor_data) v->fail("a conductor takes \"eta\" and \"k\" (or \"metal\"), not \"ior\"");
    parse_ior(*v, fr);
  }
  return mf;
}

// F at normal incidence in RGB: per channel, or through the spectrum for tables and dispersion.
rgb normal_incidence_fresnel(const Material& m) {
  if (!m.fresnel.wants_spectral()) return m.fresnel.eval_rgb(1.0f);
  SpectralSampling s(kDefaultSpectralBins);
  rgb out(0.0f);
  for (int i = 0; i < s.count; ++i)
    out += s.rgb_weight[size_t(i)] * FresnelTerm::eval(m.fresnel.kind, 1.0f, m.fresnel.ior_at(s, i),
                                                        m.fresnel.eta_at(s, i), m.fresnel.k_at(s, i));
  return glm::max(out, rgb(0.0f));
}

}  // namespace

Material parse_material(const std::string& name, const JsonField& f, std::vector<std::string>& warnings,
                        const std::string& base_dir, const ImageTable& images) {
  Material m;
  m.name = name;
  std::string model = f.at("model").one_of({"lambert", "phong", "blinn_phong", "microfacet", "ward"});
  m.emission = colour_or(f, "emission", rgb(0.0f));
  if (model == "lambert") {
    f.warn_unknown_keys({"model", "kd", "ka", "emission"}, warnings);
    m.kd = colour_or_texture(f, "kd", rgb(0.8f), base_dir, images, m.kd_texture, warnings);
    m.ks = rgb(0.0f);
    m.model = Lambert{};
  } else if (model == "phong" || model == "blinn_phong") {
    f.warn_unknown_keys({"model", "ka", "kd", "ks", "n", "emission"}, warnings);
    m.kd = colour_or_texture(f, "kd", rgb(0.8f), base_dir, images, m.kd_texture, warnings);
    m.ks = colour_or_texture(f, "ks", rgb(0.0f), base_dir, images, m.ks_texture, warnings);
    float n = f.has("n") ? phong_exponent(f.at("n")) : 32.0f;
    if (model == "phong") m.model = Phong{n};
    else m.model = BlinnPhong{n};
  } else if (model == "microfacet") {
    f.warn_unknown_keys({"model", "ka", "kd", "ks", "emission", "distribution", "geometry", "fresnel", "form",
                         "roughness", "ior", "eta", "k", "metal"}, warnings);
    m.kd = colour_or_texture(f, "kd", rgb(0.0f), base_dir, images, m.kd_texture, warnings);
    m.ks = colour_or_texture(f, "ks", rgb(1.0f), base_dir, images, m.ks_texture, warnings);
    m.model = parse_microfacet(f, m);
  } else {
    f.warn_unknown_keys({"model", "ka", "kd", "ks", "emission", "alpha_x", "alpha_y", "tangent", "exponent"}, warnings);
    m.kd = colour_or_texture(f, "kd", rgb(0.5f), base_dir, images, m.kd_texture, warnings);
    m.ks = colour_or_texture(f, "ks", rgb(0.2f), base_dir, images, m.ks_texture, warnings);
    Ward w;
    if (auto v = f.find("alpha_x")) w.alpha_x = float(v->number_in(0.0, 1.0));
    if (auto v = f.find("alpha_y")) w.alpha_y = float(v->number_in(0.0, 1.0));
    if (auto v = f.find("exponent"))
      w.exponent_form = v->one_of({"half_vector", "tan2"}) == "tan2" ? Ward::Exponent::tan2 : Ward::Exponent::half_vector;
    m.model = w;
    m.needs_tangent = true;
    if (auto v = f.find("tangent")) {
      vec3 t = v->vec3_any();
      if (glm::length(t) == 0.0f) v->fail("must not be the zero vector");
      m.tangent_world = glm::normalize(t);
    }
  }
  m.ka = colour_or(f, "ka", m.kd);
  m.ka_follows_kd = !f.has("ka");
  // A microfacet surface under uniform ambient light reflects about kd + ks·F(0°) (its
  // directional albedo, for moderate roughness): the default ka, so that metals are not black.
  if (model == "microfacet" && !f.has("ka")) {
    m.ka = m.kd + m.ks * normal_incidence_fresnel(m);
    m.ka_follows_kd = false;
  }
  return m;
}

}  // namespace lumen
