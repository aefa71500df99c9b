#include "batched_lighting.h"

#include <algorithm>
#include <array>
#include <limits>

namespace lumen {

std::optional<BatchModel> batch_model(const Material& m) {
  if (m.fresnel.kind != FresnelTerm::Kind::none || m.wants_spectral()) return std::nullopt;
  if (std::holds_alternative<Lambert>(m.model)) return BatchModel::lambert;
  if (std::holds_alternative<Phong>(m.model)) return BatchModel::phong;
  if (std::holds_alternative<BlinnPhong>(m.model)) return BatchModel::blinn_phong;
  return std::nullopt;
}

float specular_exponent(const Material& m) {
  if (const auto* p = std::get_if<Phong>(&m.model)) return p->n;
  if (const auto* b = std::get_if<BlinnPhong>(&m.model)) return b->n;
  return 0.0f;
}

bool batchable(const ViewLight& light) {
  return std::holds_alternative<PointLight>(light.model) || std::holds_alternative<DirectionalLight>(light.model);
}

// The float arrays that describe the samples (what push() fills), and those light_batch() and
// the caller fill per light.
std::array<std::vector<float>*, 25> SampleBatch::surface_floats() {
  return {&bx, &by, &bz, &px, &py, &pz, &nx, &ny, &nz, &gx, &gy, &gz, &vx, &vy, &vz, &kd_r, &kd_g, &kd_b,
          &ks_r, &ks_g, &ks_b, &n, &start_x, &start_y, &start_z};
}

const SampleBatch::Exponents& SampleBatch::exponents() {
  if (exponents_) return *exponents_;
  Exponents e;
  const int32_t first = count_ > 0 ? integer_n[0] : 0;
  for (size_t i = 0; i < count_; ++i) {  // (&=, not &&: a loop without a branch)
    e.largest = std::max(e.largest, integer_n[i]);
    e.integer &= integer_n[i] >= 0;
    e.uniform &= integer_n[i] == first;
  }
  return *(exponents_ = e);
}

void SampleBatch::reset(size_t capacity) {
  count_ = 0;
  exponents_.reset();
  if (sample.size() >= capacity) return;
  for (auto* v : {&sample, &triangle, &material}) v->resize(capacity);
  integer_n.resize(capacity);
  for (auto* v : surface_floats()) v->resize(capacity);
  for (auto* v : {&Lx, &Ly, &Lz, &distance, &out_r, &out_g, &out_b, &rad_r, &rad_g, &rad_b, &E_r, &E_g, &E_b, &NoL, &lobe})
    v->resize(capacity);
  base.resize(capacity);
  power.resize(capacity);
}

size_t SampleBatch::extend(size_t count) {
  exponents_.reset();
  const size_t first = count_;
  count_ += count;
  return first;
}

void SampleBatch::push(const SurfaceSample& s, float exponent, vec3 start) {
  const size_t i = extend(1);
  sample[i] = s.sample, triangle[i] = s.triangle, material[i] = s.material;
  bx[i] = s.b.x, by[i] = s.b.y, bz[i] = s.b.z;
  px[i] = s.p.x, py[i] = s.p.y, pz[i] = s.p.z;
  nx[i] = s.n.x, ny[i] = s.n.y, nz[i] = s.n.z;
  gx[i] = s.ng.x, gy[i] = s.ng.y, gz[i] = s.ng.z;
  vx[i] = s.V.x, vy[i] = s.V.y, vz[i] = s.V.z;
  kd_r[i] = s.kd.x, kd_g[i] = s.kd.y, kd_b[i] = s.kd.z;
  ks_r[i] = s.ks.x, ks_g[i] = s.ks.y, ks_b[i] = s.ks.z;
  n[i] = exponent;
  integer_n[i] = integer_exponent(exponent);
  start_x[i] = start.x, start_y[i] = start.y, start_z[i] = start.z;
}

void SampleBatch::keep_only(const uint32_t* keep) {
  exponents_.reset();
  size_t out = 0;
  for (size_t i = 0; i < count_; ++i) {
    if (!keep[i]) continue;
    for (auto* v : {&sample, &triangle, &material}) (*v)[out] = (*v)[i];
    for (auto* v : surface_floats()) (*v)[out] = (*v)[i];
    integer_n[out] = integer_n[i];
    ++out;
  }
  count_ = out;
}

SurfaceSample SampleBatch::surface(size_t i) const {
  SurfaceSample s;
  s.sample = sample[i], s.triangle = triangle[i], s.material = material[i];
  s.b = vec3(bx[i], by[i], bz[i]);
  s.p = vec3(px[i], py[i], pz[i]);
  s.n = vec3(nx[i], ny[i], nz[i]);
  s.ng = vec3(gx[i], gy[i], gz[i]);
  s.V = vec3(vx[i], vy[i], vz[i]);
  s.t = vec3(0.0f);
  s.kd = rgb(kd_r[i], kd_g[i], kd_b[i]);
  s.ks = rgb(ks_r[i], ks_g[i], ks_b[i]);
  s.black = false;
  s.batched = true;
  return s;
}

// glm::clamp(x, 0, 1) as GLM computes it: min(max(x, 0), 1), with std::max/min's comparisons.
static inline float clamp01(float x) {
  float lo = x < 0.0f ? 0.0f : x;
  return 1.0f < lo ? 1.0f : lo;
}

void light_batch(SampleBatch& b, const ViewLight& light) {
  const size_t count = b.size();
  float *Lx = b.Lx.data(), *Ly = b.Ly.data(), *Lz = b.Lz.data(), *dist = b.distance.data();
  float *Er = b.E_r.data(), *Eg = b.E_g.data(), *Eb = b.E_b.data();
  const float *px = b.px.data(), *py = b.py.data(), *pz = b.pz.data();

  // The light: L, distance and E⊥ at each sample (ViewLight::sample_from).
  if (const auto* pl = std::get_if<PointLight>(&light.model)) {
    const float x0 = pl->position.x, x1 = pl->position.y, x2 = pl->position.z;
    const float Ir = pl->intensity.x, Ig = pl->intensity.y, Ib = pl->intensity.z;
    // 1/d² as 1/(0 + 0·d + 1·d²): the same bits, and no branch in the loop.
    const Attenuation& at = pl->attenuation;
    const float a0 = at.inverse_square ? 0.0f : at.a.x, a1 = at.inverse_square ? 0.0f : at.a.y,
                a2 = at.inverse_square ? 1.0f : at.a.z;
    constexpr float kMin = Attenuation::kMinDistance;
#pragma GCC ivdep
    for (size_t i = 0; i < count; ++i) {
      const float tx = x0 - px[i], ty = x1 - py[i], tz = x2 - pz[i];
      const float d = std::sqrt(tx * tx + ty * ty + tz * tz);
      const bool away = d > 0.0f;
      Lx[i] = away ? tx / d : 0.0f;
      Ly[i] = away ? ty / d : 0.0f;
      Lz[i] = away ? tz / d : 1.0f;
      dist[i] = d;
      const float dd = std::max(d, kMin);
      const float denom = a0 + a1 * dd + a2 * dd * dd;
      const float att = 1.0f / std::max(denom, kMin * kMin);
      Er[i] = Ir * att, Eg[i] = Ig * att, Eb[i] = Ib * att;
    }
  } else {
    const auto& dl = std::get<DirectionalLight>(light.model);
    const float l0 = -dl.direction.x, l1 = -dl.direction.y, l2 = -dl.direction.z;
    const float e0 = dl.irradiance.x, e1 = dl.irradiance.y, e2 = dl.irradiance.z;
    for (size_t i = 0; i < count; ++i) {
      Lx[i] = l0, Ly[i] = l1, Lz[i] = l2;
      dist[i] = std::numeric_limits<float>::infinity();
      Er[i] = e0, Eg[i] = e1, Eb[i] = e2;
    }
  }

  // The model's lobes (materials/*.h): NoL, and the specular lobe's base (N·H or R·V).
  const float *nx = b.nx.data(), *ny = b.ny.data(), *nz = b.nz.data();
  const float *vx = b.vx.data(), *vy = b.vy.data(), *vz = b.vz.data();
  float *NoL = b.NoL.data(), *lobe = b.lobe.data();
#pragma GCC ivdep
  for (size_t i = 0; i < count; ++i) NoL[i] = nx[i] * Lx[i] + ny[i] * Ly[i] + nz[i] * Lz[i];
  if (b.model == BatchModel::blinn_phong) {
#pragma GCC ivdep
    for (size_t i = 0; i < count; ++i) {
      const float sx = Lx[i] + vx[i], sy = Ly[i] + vy[i], sz = Lz[i] + vz[i];
      const float len = std::sqrt(sx * sx + sy * sy + sz * sz);
      lobe[i] = len > 1e-12f ? clamp01((nx[i] * sx + ny[i] * sy + nz[i] * sz) / len) : 0.0f;
    }
  } else if (b.model == BatchModel::phong) {
#pragma GCC ivdep
    for (size_t i = 0; i < count; ++i) {
      const float k = 2.0f * NoL[i];
      const float rx = k * nx[i] - Lx[i], ry = k * ny[i] - Ly[i], rz = k * nz[i] - Lz[i];
      lobe[i] = clamp01(rx * vx[i] + ry * vy[i] + rz * vz[i]);
    }
  }
  if (b.model != BatchModel::lambert) {
    // lobe^n (power.h): squaring in double, every sample through the same bits of n.
    const SampleBatch::Exponents& e = b.exponents();
    const int32_t largest = e.largest;
    if (e.integer && e.uniform) {
      // One n for the whole batch (one material, or several alike): its bits are the same for
      // every sample, so each step is a plain product, no per-sample choice.
      double *base = b.base.data(), *pw = b.power.data();
      for (size_t i = 0; i < count; ++i) base[i] = double(lobe[i]), pw[i] = 1.0;
      for (int bit = 0; (largest >> bit) != 0; ++bit) {
        if ((largest >> bit) & 1) {
#pragma GCC ivdep
          for (size_t i = 0; i < count; ++i) pw[i] = pw[i] * base[i];
        }
        if ((largest >> (bit + 1)) == 0) break;  // (the last square is not used)
#pragma GCC ivdep
        for (size_t i = 0; i < count; ++i) base[i] = base[i] * base[i];
      }
      for (size_t i = 0; i < count; ++i) lobe[i] = float(pw[i]);
    } else if (e.integer) {
      double *base = b.base.data(), *pw = b.power.data();
      const int32_t* m = b.integer_n.data();
      for (size_t i = 0; i < count; ++i) base[i] = double(lobe[i]), pw[i] = 1.0;
      for (int bit = 0; (largest >> bit) != 0; ++bit) {
#pragma GCC ivdep
        for (size_t i = 0; i < count; ++i) {
          pw[i] = (m[i] >> bit) & 1 ? pw[i] * base[i] : pw[i];
          base[i] = base[i] * base[i];
        }
      }
      for (size_t i = 0; i < count; ++i) lobe[i] = float(pw[i]);
    } else {
      for (size_t i = 0; i < count; ++i) lobe[i] = power(lobe[i], b.n[i]);
    }
  }

  // Lo = (kd·diffuse + ks·specular)·E⊥·cos, as Material::brdf and reflected() form it; 0 where
  // the light is behind (NoL not > 0).
  const float *kdr = b.kd_r.data(), *kdg = b.kd_g.data(), *kdb = b.kd_b.data();
  const float *ksr = b.ks_r.data(), *ksg = b.ks_g.data(), *ksb = b.ks_b.data();
  float *outr = b.out_r.data(), *outg = b.out_g.data(), *outb = b.out_b.data();
  if (b.model == BatchModel::lambert) {
    const float diffuse = glm::one_over_pi<float>();
#pragma GCC ivdep
    for (size_t i = 0; i < count; ++i) {
      const float c = NoL[i];
      const bool lit = c > 0.0f;
      outr[i] = lit ? (kdr[i] * diffuse + ksr[i] * 0.0f) * Er[i] * c : 0.0f;
      outg[i] = lit ? (kdg[i] * diffuse + ksg[i] * 0.0f) * Eg[i] * c : 0.0f;
      outb[i] = lit ? (kdb[i] * diffuse + ksb[i] * 0.0f) * Eb[i] * c : 0.0f;
    }
  } else {
#pragma GCC ivdep
    for (size_t i = 0; i < count; ++i) {
      const float c = NoL[i];
      const bool lit = c > 0.0f;
      const float specular = lobe[i] / std::max(c, kMinCosine);
      outr[i] = lit ? (kdr[i] * 1.0f + ksr[i] * specular) * Er[i] * c : 0.0f;
      outg[i] = lit ? (kdg[i] * 1.0f + ksg[i] * specular) * Eg[i] * c : 0.0f;
      outb[i] = lit ? (kdb[i] * 1.0f + ksb[i] * specular) * Eb[i] * c : 0.0f;
    }
  }
}

}  // namespace lumen
