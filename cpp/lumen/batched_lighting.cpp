#include "batched_lighting.h"

#include <algorithm>
#include <array>
#include <limits>

#include "simd.h"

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
  // (integer arithmetic only, so that the loop is one of SIMD instructions)
  const int32_t first = count_ > 0 ? integer_n[0] : 0;
  int32_t largest = 0, smallest = first, differ = 0;
  for (size_t i = 0; i < count_; ++i) {
    largest = std::max(largest, integer_n[i]);
    smallest = std::min(smallest, integer_n[i]);
    differ |= integer_n[i] ^ first;
  }
  Exponents e;
  e.largest = largest, e.integer = smallest >= 0, e.uniform = differ == 0;
  return *(exponents_ = e);
}

void SampleBatch::reset(size_t capacity) {
  count_ = 0;
  exponents_.reset();
  capacity = (capacity + kLanes - 1) / kLanes * kLanes + kLanes;  // (a group may start at any sample)
  if (sample.size() >= capacity) return;
  for (auto* v : {&sample, &triangle, &material}) v->resize(capacity);
  integer_n.resize(capacity);
  for (auto* v : surface_floats()) v->resize(capacity);
  for (auto* v : {&Lx, &Ly, &Lz, &distance, &out_r, &out_g, &out_b, &rad_r, &rad_g, &rad_b})
    v->resize(capacity);
}

size_t SampleBatch::extend(size_t count) {
  exponents_.reset();
  const size_t first = count_;
  count_ += count;
  return first;
}

void SampleBatch::push(const SurfaceSample& s, float exponent, vec3 start, rgb radiance) {
  const size_t i = extend(1);
  rad_r[i] = radiance.x, rad_g[i] = radiance.y, rad_b[i] = radiance.z;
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
    for (auto* v : {&rad_r, &rad_g, &rad_b}) (*v)[out] = (*v)[i];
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

// The samples in groups of the machine's SIMD width (simd.h), each group lit in registers from
// the light to the radiance it reflects.
using namespace simd;
static_assert(SampleBatch::kLanes % kWidth == 0, "a batch pads its arrays to whole groups");

// glm::clamp(x, 0, 1) as GLM computes it: min(max(x, 0), 1), with std::max/min's comparisons.
[[gnu::always_inline]] static inline floats clamp01(const floats& x) {
  const floats lo = select(x < 0.0f, 0.0f, x);
  return select(floats(1.0f) < lo, 1.0f, lo);
}

// What one light gives a group of samples: L, the distance, and f·max(0, N·L)·E⊥.
struct GroupLight {
  floats Lx, Ly, Lz, distance, r, g, b;
};

// The light, flattened: a point light's position, intensity and attenuation, or a directional
// light's direction to it and irradiance.
struct FlatLight {
  float x, y, z, e0, e1, e2, a0, a1, a2;
  explicit FlatLight(const ViewLight& light) {
    if (const auto* pl = std::get_if<PointLight>(&light.model)) {
      x = pl->position.x, y = pl->position.y, z = pl->position.z;
      e0 = pl->intensity.x, e1 = pl->intensity.y, e2 = pl->intensity.z;
      // 1/d² as 1/(0 + 0·d + 1·d²): the same bits.
      const Attenuation& at = pl->attenuation;
      a0 = at.inverse_square ? 0.0f : at.a.x, a1 = at.inverse_square ? 0.0f : at.a.y;
      a2 = at.inverse_square ? 1.0f : at.a.z;
    } else {
      const auto& dl = std::get<DirectionalLight>(light.model);
      x = -dl.direction.x, y = -dl.direction.y, z = -dl.direction.z;
      e0 = dl.irradiance.x, e1 = dl.irradiance.y, e2 = dl.irradiance.z;
      a0 = a1 = a2 = 0.0f;
    }
  }
};

// lobe^n (power.h): squaring in double, every sample through the bits of its n.
[[gnu::always_inline]] static inline floats lobe_power(const SampleBatch& b, size_t i, const SampleBatch::Exponents& e,
                                                      const floats& lobe) {
  if (!e.integer) {  // some n is not an integer: std::pow, sample by sample
    alignas(64) float out[kWidth];
    store(lobe, out);
    for (size_t j = 0; j < kWidth && i + j < b.size(); ++j) out[j] = power(out[j], b.n[i + j]);
    return load(out);
  }
  doubles base = stdx::static_simd_cast<doubles>(lobe), pw = 1.0;
  if (e.uniform) {  // one n for the batch: the same product at every lane
    for (int32_t m = e.largest; m != 0; m >>= 1) {
      if (m & 1) pw *= base;
      if (m == 1) break;  // (the last square is not used)
      base *= base;
    }
  } else {
    const int32s m(b.integer_n.data() + i, stdx::element_aligned);
    for (int bit = 0; (e.largest >> bit) != 0; ++bit) {
      const doubles set = stdx::static_simd_cast<doubles>((m >> bit) & 1);
      stdx::where(set != 0.0, pw) = pw * base;
      base *= base;
    }
  }
  return stdx::static_simd_cast<floats>(pw);
}

// Light `light` at the samples [i, i + kWidth) of the batch: the formulas of light.h,
// lights/attenuation.h and materials/{lambert,phong,blinn_phong}.h, as Material::brdf and
// reflected() form them.
template <BatchModel Model, bool Point>
[[gnu::always_inline]] static inline GroupLight light_group(const SampleBatch& b, size_t i, const FlatLight& light,
                                                            const SampleBatch::Exponents& e) {
  GroupLight out;
  floats Er, Eg, Eb;
  if (Point) {  // ViewLight::sample_from
    const floats tx = light.x - load(&b.px[i]), ty = light.y - load(&b.py[i]), tz = light.z - load(&b.pz[i]);
    const floats d = stdx::sqrt(tx * tx + ty * ty + tz * tz);
    const auto away = d > 0.0f;
    out.Lx = select(away, tx / d, 0.0f);
    out.Ly = select(away, ty / d, 0.0f);
    out.Lz = select(away, tz / d, 1.0f);
    out.distance = d;
    constexpr float kMin = Attenuation::kMinDistance;
    const floats dd = select(d < kMin, kMin, d);  // std::max(d, kMin)
    const floats denom = light.a0 + light.a1 * dd + light.a2 * dd * dd;
    const floats att = 1.0f / select(denom < kMin * kMin, kMin * kMin, denom);
    Er = light.e0 * att, Eg = light.e1 * att, Eb = light.e2 * att;
  } else {
    out.Lx = light.x, out.Ly = light.y, out.Lz = light.z;
    out.distance = std::numeric_limits<float>::infinity();
    Er = light.e0, Eg = light.e1, Eb = light.e2;
  }
  const floats nx = load(&b.nx[i]), ny = load(&b.ny[i]), nz = load(&b.nz[i]);
  const floats NoL = nx * out.Lx + ny * out.Ly + nz * out.Lz;
  const auto lit = NoL > 0.0f;
  const floats kdr = load(&b.kd_r[i]), kdg = load(&b.kd_g[i]), kdb = load(&b.kd_b[i]);
  const floats ksr = load(&b.ks_r[i]), ksg = load(&b.ks_g[i]), ksb = load(&b.ks_b[i]);
  const floats zero(0.0f);
  if (Model == BatchModel::lambert) {
    const float diffuse = glm::one_over_pi<float>();
    out.r = select(lit, (kdr * diffuse + ksr * 0.0f) * Er * NoL, zero);
    out.g = select(lit, (kdg * diffuse + ksg * 0.0f) * Eg * NoL, zero);
    out.b = select(lit, (kdb * diffuse + ksb * 0.0f) * Eb * NoL, zero);
    return out;
  }
  // The specular lobe's base: N·H or R·V.
  const floats vx = load(&b.vx[i]), vy = load(&b.vy[i]), vz = load(&b.vz[i]);
  floats lobe;
  if (Model == BatchModel::blinn_phong) {
    const floats sx = out.Lx + vx, sy = out.Ly + vy, sz = out.Lz + vz;
    const floats len = stdx::sqrt(sx * sx + sy * sy + sz * sz);
    lobe = select(len > 1e-12f, clamp01((nx * sx + ny * sy + nz * sz) / len), zero);
  } else {
    const floats k = 2.0f * NoL;
    const floats rx = k * nx - out.Lx, ry = k * ny - out.Ly, rz = k * nz - out.Lz;
    lobe = clamp01(rx * vx + ry * vy + rz * vz);
  }
  const floats specular = lobe_power(b, i, e, lobe) / select(NoL < kMinCosine, kMinCosine, NoL);
  out.r = select(lit, (kdr * 1.0f + ksr * specular) * Er * NoL, zero);
  out.g = select(lit, (kdg * 1.0f + ksg * specular) * Eg * NoL, zero);
  out.b = select(lit, (kdb * 1.0f + ksb * specular) * Eb * NoL, zero);
  return out;
}

// Every group of the batch lit by `light`: with Add, its radiance added to rad where it is
// not 0 (adding 0 where nothing is reflected: the same as not adding), else L, distance and out.
template <BatchModel Model, bool Point, bool Add>
static void light_groups(SampleBatch& b, const FlatLight& light, const SampleBatch::Exponents& e) {
  const floats zero(0.0f);
  for (size_t i = 0; i < b.size(); i += kWidth) {
    const GroupLight g = light_group<Model, Point>(b, i, light, e);
    if (Add) {
      const auto reflects = (g.r > 0.0f) || (g.g > 0.0f) || (g.b > 0.0f);
      store(load(&b.rad_r[i]) + select(reflects, g.r, zero), &b.rad_r[i]);
      store(load(&b.rad_g[i]) + select(reflects, g.g, zero), &b.rad_g[i]);
      store(load(&b.rad_b[i]) + select(reflects, g.b, zero), &b.rad_b[i]);
    } else {
      store(g.Lx, &b.Lx[i]), store(g.Ly, &b.Ly[i]), store(g.Lz, &b.Lz[i]), store(g.distance, &b.distance[i]);
      store(g.r, &b.out_r[i]), store(g.g, &b.out_g[i]), store(g.b, &b.out_b[i]);
    }
  }
}

template <bool Add>
static void light_groups(SampleBatch& b, const ViewLight& light) {
  const FlatLight flat(light);
  const SampleBatch::Exponents& e = b.exponents();
  const bool point = std::holds_alternative<PointLight>(light.model);
  using M = BatchModel;
  switch (b.model) {
    case M::lambert:
      return point ? light_groups<M::lambert, true, Add>(b, flat, e) : light_groups<M::lambert, false, Add>(b, flat, e);
    case M::phong:
      return point ? light_groups<M::phong, true, Add>(b, flat, e) : light_groups<M::phong, false, Add>(b, flat, e);
    case M::blinn_phong:
      return point ? light_groups<M::blinn_phong, true, Add>(b, flat, e)
                   : light_groups<M::blinn_phong, false, Add>(b, flat, e);
  }
}

void light_batch(SampleBatch& b, const ViewLight& light) { light_groups<false>(b, light); }

void add_unshadowed_light(SampleBatch& b, const ViewLight& light) { light_groups<true>(b, light); }

}  // namespace lumen
