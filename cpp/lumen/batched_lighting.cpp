#include "batched_lighting.h"

#include <algorithm>
#include <array>
#include <limits>

#include "light_group.h"
#include "memory_use.h"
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
std::array<std::vector<float>*, 29> SampleBatch::surface_floats() {
  return {&bx, &by, &bz, &px, &py, &pz, &nx, &ny, &nz, &gx, &gy, &gz, &vx, &vy, &vz, &kd_r, &kd_g, &kd_b,
          &ks_r, &ks_g, &ks_b, &n, &start_x, &start_y, &start_z, &plane_nx, &plane_ny, &plane_nz, &plane_offset};
}

size_t SampleBatch::bytes() const {
  return heap_bytes(sample, triangle, material, bx, by, bz, px, py, pz, nx, ny, nz, gx, gy, gz, vx, vy, vz, kd_r,
                    kd_g, kd_b, ks_r, ks_g, ks_b, n, start_x, start_y, start_z, integer_n, own_ball, plane_nx,
                    plane_ny, plane_nz, plane_offset, Lx, Ly, Lz, distance, out_r, out_g, out_b, rad_r, rad_g,
                    rad_b);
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
  for (auto* v : {&sample, &triangle, &material, &own_ball}) v->resize(capacity);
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
  own_ball[i] = kNoOwnBall, plane_nx[i] = plane_ny[i] = plane_nz[i] = plane_offset[i] = 0.0f;
}

void SampleBatch::keep_only(const uint32_t* keep) {
  exponents_.reset();
  size_t out = 0;
  for (size_t i = 0; i < count_; ++i) {
    if (!keep[i]) continue;
    for (auto* v : {&sample, &triangle, &material, &own_ball}) (*v)[out] = (*v)[i];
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

// lobe^n (power.h): squaring in double, every sample through the bits of its n.
LUMEN_KERNEL static floats lobe_power(const SampleBatch& b, size_t i, const SampleBatch::Exponents& e,
                                      const floats& lobe) {
  if (!e.integer) {  // some n is not an integer: std::pow, sample by sample
    alignas(64) float out[kWidth];
    store(lobe, out);
    for (size_t j = 0; j < kWidth && i + j < b.size(); ++j) out[j] = power(out[j], b.n[i + j]);
    return load(out);
  }
  if (e.uniform) return uniform_power(lobe, e.largest);  // one n for the batch: the same product at every lane
  doubles base = stdx::static_simd_cast<doubles>(lobe), pw = 1.0;
  const int32s m(b.integer_n.data() + i, stdx::element_aligned);
  for (int bit = 0; (e.largest >> bit) != 0; ++bit) {
    const doubles set = stdx::static_simd_cast<doubles>((m >> bit) & 1);
    stdx::where(set != 0.0, pw) = pw * base;
    base *= base;
  }
  return stdx::static_simd_cast<floats>(pw);
}

// Every group of the batch lit by `light`: with Add, its radiance added to rad where it is
// not 0 (adding 0 where nothing is reflected: the same as not adding), else L, distance and out.
template <BatchModel Model, bool Point, bool Add>
static void light_groups(SampleBatch& b, const FlatLight& light, const SampleBatch::Exponents& e) {
  const floats zero(0.0f);
  for (size_t i = 0; i < b.size(); i += kWidth) {
    const GroupSurface<floats> s{load(&b.px[i]),   load(&b.py[i]),   load(&b.pz[i]),   load(&b.nx[i]),
                                 load(&b.ny[i]),   load(&b.nz[i]),   load(&b.vx[i]),   load(&b.vy[i]),
                                 load(&b.vz[i]),   load(&b.kd_r[i]), load(&b.kd_g[i]), load(&b.kd_b[i]),
                                 load(&b.ks_r[i]), load(&b.ks_g[i]), load(&b.ks_b[i])};
    const GroupLight<floats> g =
        light_group<Model, Point>(s, light, [&](const floats& lobe) { return lobe_power(b, i, e, lobe); });
    if (Add) {
      const auto lit = reflects(g);
      store(load(&b.rad_r[i]) + select(lit, g.r, zero), &b.rad_r[i]);
      store(load(&b.rad_g[i]) + select(lit, g.g, zero), &b.rad_g[i]);
      store(load(&b.rad_b[i]) + select(lit, g.b, zero), &b.rad_b[i]);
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
  const bool point = flat.point;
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
