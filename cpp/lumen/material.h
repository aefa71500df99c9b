// A surface's material: one reflection model (a std::variant, dispatched with std::visit, no
// virtual calls), its colours, its Fresnel term, an ambient coefficient and an emitted radiance.
//   Lo = emission + Ia·ka + Σ_lights E⊥ · (kd·diffuse + ks·F(L·H)·specular) · visibility
// where E⊥ is the light's irradiance at normal incidence (SPEC.md, "Radiometric meaning") and
// diffuse, specular come from the model (materials/lobes.h).
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "materials/blinn_phong.h"
#include "materials/fresnel_term.h"
#include "materials/lambert.h"
#include "materials/microfacet.h"
#include "materials/phong.h"
#include "materials/ward.h"
#include "spectral/sampling.h"
#include "texture.h"

namespace lumen {

using ReflectionModel = std::variant<Lambert, Phong, BlinnPhong, Microfacet, Ward>;

struct Material {
  std::string name;
  ReflectionModel model;
  rgb kd{0.8f}, ks{0.0f};
  rgb ka{0.0f};        // ambient coefficient: the model's own ka, else kd
  bool ka_follows_kd = false;  // set by the loader when no ka is given: a textured kd sets it too
  rgb emission{0.0f};  // emitted radiance, seen directly by the camera
  FresnelTerm fresnel;
  // Anisotropic models need a tangent X: the mesh's UV tangent (dP/du), or this world direction
  // projected onto the surface.
  bool needs_tangent = false;
  std::optional<vec3> tangent_world;
  // Image textures in place of kd and ks (texture.h), looked up at each sample's UV.
  std::shared_ptr<const Texture> kd_texture, ks_texture;
  bool textured() const { return kd_texture || ks_texture; }
  bool has_specular() const { return ks_texture || ks != rgb(0.0f); }  // (brdf()'s second term)

  Lobes lobes(const Directions& d) const {
    return std::visit([&](const auto& m) { return m.lobes(d); }, model);
  }
  // The BRDF f (1/sr) per RGB channel, and Lo / E⊥ = f · max(0, N·L).
  rgb brdf(const Lobes& l) const { return brdf(l, kd, ks); }
  rgb brdf(const Lobes& l, rgb kd_at, rgb ks_at) const {
    return kd_at * l.diffuse + ks_at * fresnel.eval_rgb(l.fresnel_cos) * l.specular;
  }
  rgb response(const Directions& d) const {
    Lobes l = lobes(d);
    return l.cosine > 0.0f ? brdf(l) * l.cosine : rgb(0.0f);
  }
  bool wants_spectral() const { return fresnel.wants_spectral(); }
};

// A material's parameters at each wavelength bin of a SpectralSampling.
struct SpectralMaterial {
  std::vector<float> kd, ks, ka, ior, eta, k;

  SpectralMaterial() = default;
  SpectralMaterial(const Material& m, const SpectralSampling& s) {
    for (int i = 0; i < s.count; ++i) {
      kd.push_back(s.upsample(m.kd, i));
      ks.push_back(s.upsample(m.ks, i));
      ka.push_back(s.upsample(m.ka, i));
      ior.push_back(m.fresnel.ior_at(s, i));
      eta.push_back(m.fresnel.eta_at(s, i));
      k.push_back(m.fresnel.k_at(s, i));
    }
  }

  // Lo (linear sRGB) under a light of colour E⊥, evaluated per bin: each bin's radiance is
  // D65·upsample(E⊥)·(kd·diffuse + ks·F·specular), weighted into RGB (spectral/sampling.h).
  // f · E⊥ in linear sRGB (the BRDF under white light when E⊥ = 1).
  // A textured sample passes its own colours, upsampled here.
  rgb brdf(const Material& m, const Lobes& l, rgb E_perp, const SpectralSampling& s, const rgb* kd_at = nullptr,
           const rgb* ks_at = nullptr) const {
    rgb out(0.0f);
    for (int i = 0; i < s.count; ++i) {
      float F = FresnelTerm::eval(m.fresnel.kind, l.fresnel_cos, ior[size_t(i)], eta[size_t(i)], k[size_t(i)]);
      float kd_i = kd_at ? s.upsample(*kd_at, i) : kd[size_t(i)], ks_i = ks_at ? s.upsample(*ks_at, i) : ks[size_t(i)];
      float value = kd_i * l.diffuse + ks_i * F * l.specular;
      out += s.rgb_weight[size_t(i)] * (s.upsample(E_perp, i) * value);
    }
    // Spectra outside the sRGB gamut (products of saturated colours) come back with a
    // negative channel: clipped, as a display would.
    return glm::max(out, rgb(0.0f));
  }
  rgb response(const Material& m, const Lobes& l, rgb E_perp, const SpectralSampling& s) const {
    return l.cosine > 0.0f ? brdf(m, l, E_perp, s) * l.cosine : rgb(0.0f);
  }
  rgb ambient(rgb Ia, const SpectralSampling& s) const {
    rgb out(0.0f);
    for (int i = 0; i < s.count; ++i) out += s.rgb_weight[size_t(i)] * (s.upsample(Ia, i) * ka[size_t(i)]);
    return glm::max(out, rgb(0.0f));
  }
};

}  // namespace lumen
