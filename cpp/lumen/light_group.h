// One point or directional light at a SIMD group of samples (simd.h) of the Lambert, Phong or
// Blinn-Phong model in RGB: L, the distance and f·max(0, N·L)·E⊥, in registers, with the
// formulas of light.h, lights/attenuation.h and materials/{lambert,phong,blinn_phong}.h
// operation for operation (so the bits of the scalar path: tests/cpp/test_batched_lighting.cpp);
// and the group's shadow rays toward it (ray_offset.h).
// The kernel that batched_lighting.cpp runs over a batch's arrays and surface_reconstruction.cpp
// over a face's samples as it reconstructs them.
#pragma once
#include <limits>

#include "batched_lighting.h"
#include "light.h"
#include "materials/lobes.h"
#include "ray_offset.h"
#include "simd.h"

namespace lumen {

// What a light reads of a group of samples.
template <class F>
struct GroupSurface {
  F px, py, pz, nx, ny, nz, vx, vy, vz, kd_r, kd_g, kd_b, ks_r, ks_g, ks_b;
};

// What one light gives a group of samples: L, the distance, and f·max(0, N·L)·E⊥.
template <class F>
struct GroupLight {
  F Lx, Ly, Lz, distance, r, g, b;
};

// glm::clamp(x, 0, 1) as GLM computes it: min(max(x, 0), 1), with std::max/min's comparisons.
template <class F>
LUMEN_KERNEL F clamp01(const F& x) {
  const F lo = simd::select(x < 0.0f, 0.0f, x);
  return simd::select(F(1.0f) < lo, 1.0f, lo);
}

// lobe^m for one integer m >= 0 at every lane (power.h's power_by_squaring, in double).
template <class F>
LUMEN_KERNEL F uniform_power(const F& lobe, int32_t m) {
  using D = simd::doubles_for<F>;
  D base = simd::stdx::static_simd_cast<D>(lobe), pw = 1.0;
  for (; m != 0; m >>= 1) {
    if (m & 1) pw *= base;
    if (m == 1) break;  // (the last square is not used)
    base *= base;
  }
  return simd::stdx::static_simd_cast<F>(pw);
}

// Light `light` at a group of samples of model Model (Point: whether it is a point light), as
// Material::brdf and shading.cpp's reflected() form it; power(lobe) raises the specular lobe to
// the samples' exponents.
template <BatchModel Model, bool Point, class F, class Power>
LUMEN_KERNEL GroupLight<F> light_group(const GroupSurface<F>& s, const FlatLight& light, Power&& power) {
  using simd::select;
  GroupLight<F> out;
  F Er, Eg, Eb;
  if (Point) {  // ViewLight::sample_from
    const F tx = light.x - s.px, ty = light.y - s.py, tz = light.z - s.pz;
    const F d = simd::stdx::sqrt(tx * tx + ty * ty + tz * tz);
    const auto away = d > 0.0f;
    out.Lx = select(away, tx / d, 0.0f);
    out.Ly = select(away, ty / d, 0.0f);
    out.Lz = select(away, tz / d, 1.0f);
    out.distance = d;
    constexpr float kMin = Attenuation::kMinDistance;
    const F dd = select(d < kMin, kMin, d);  // std::max(d, kMin)
    const F denom = light.a0 + light.a1 * dd + light.a2 * dd * dd;
    const F att = 1.0f / select(denom < kMin * kMin, kMin * kMin, denom);
    Er = light.e0 * att, Eg = light.e1 * att, Eb = light.e2 * att;
  } else {
    out.Lx = light.x, out.Ly = light.y, out.Lz = light.z;
    out.distance = std::numeric_limits<float>::infinity();
    Er = light.e0, Eg = light.e1, Eb = light.e2;
  }
  const F NoL = s.nx * out.Lx + s.ny * out.Ly + s.nz * out.Lz;
  const auto lit = NoL > 0.0f;
  const F zero(0.0f);
  if (Model == BatchModel::lambert) {
    const float diffuse = glm::one_over_pi<float>();
    out.r = select(lit, (s.kd_r * diffuse + s.ks_r * 0.0f) * Er * NoL, zero);
    out.g = select(lit, (s.kd_g * diffuse + s.ks_g * 0.0f) * Eg * NoL, zero);
    out.b = select(lit, (s.kd_b * diffuse + s.ks_b * 0.0f) * Eb * NoL, zero);
    return out;
  }
  // The specular lobe's base: N·H or R·V.
  F lobe;
  if (Model == BatchModel::blinn_phong) {
    const F hx = out.Lx + s.vx, hy = out.Ly + s.vy, hz = out.Lz + s.vz;
    const F len = simd::stdx::sqrt(hx * hx + hy * hy + hz * hz);
    lobe = select(len > 1e-12f, clamp01<F>((s.nx * hx + s.ny * hy + s.nz * hz) / len), zero);
  } else {
    const F k = 2.0f * NoL;
    const F rx = k * s.nx - out.Lx, ry = k * s.ny - out.Ly, rz = k * s.nz - out.Lz;
    lobe = clamp01<F>(rx * s.vx + ry * s.vy + rz * s.vz);
  }
  const F specular = power(lobe) / select(NoL < kMinCosine, kMinCosine, NoL);
  out.r = select(lit, (s.kd_r * 1.0f + s.ks_r * specular) * Er * NoL, zero);
  out.g = select(lit, (s.kd_g * 1.0f + s.ks_g * specular) * Eg * NoL, zero);
  out.b = select(lit, (s.kd_b * 1.0f + s.ks_b * specular) * Eb * NoL, zero);
  return out;
}

// Whether a light reflects anything off a sample (its r, g, b above): with | on the lanes.
template <class F>
LUMEN_KERNEL auto reflects(const GroupLight<F>& g) {
  return (g.r > 0.0f) || (g.g > 0.0f) || (g.b > 0.0f);
}

// A group's shadow rays: origin, unit direction, and tfar (< 0: not traced).
template <class F>
struct GroupRay {
  F ox, oy, oz, dx, dy, dz, tfar;
};

// offset_ray_coordinate() in lanes (ray_offset.h).
template <class F>
LUMEN_KERNEL F offset_ray_coordinates(const F& p, const F& n) {
  using I = simd::int32s_for<F>;
  using U = simd::uint32s_for<F>;  // (the sum wraps, as the scalar one's)
  const auto negative = p < 0.0f;
  // (bits ± int(256·n): int(256·-n) is -int(256·n), truncation being symmetric)
  const U bits = simd::stdx::__proposed::simd_bit_cast<U>(p) +
                 simd::stdx::static_simd_cast<U>(
                     simd::stdx::static_simd_cast<I>(kOffsetIntScale * simd::select(negative, -n, n)));
  const F moved = simd::stdx::__proposed::simd_bit_cast<F>(bits);
  return simd::select(simd::select(negative, -p, p) < kOffsetOrigin, p + kOffsetFloatScale * n, moved);
}

// The shadow rays of a group toward the light at `light_position` (or in direction L, for a
// directional light) that `g` gives the samples: from `start` (shadow_ray_start()) offset to the
// side of the geometric normal (gx, gy, gz) that faces the light; traced where `traced`.
template <class F>
LUMEN_KERNEL GroupRay<F> shadow_ray_group(const F& sx, const F& sy, const F& sz, const F& gx, const F& gy,
                                          const F& gz, const GroupLight<F>& g, const typename F::mask_type& traced,
                                          vec3 light_position, bool directional) {
  using simd::select;
  const auto toward = gx * g.Lx + gy * g.Ly + gz * g.Lz >= 0.0f;  // the side facing the light
  GroupRay<F> r;
  r.ox = offset_ray_coordinates(sx, select(toward, gx, -gx));
  r.oy = offset_ray_coordinates(sy, select(toward, gy, -gy));
  r.oz = offset_ray_coordinates(sz, select(toward, gz, -gz));
  if (directional) {
    r.dx = g.Lx, r.dy = g.Ly, r.dz = g.Lz;
    r.tfar = select(traced, g.distance, -1.0f);
    return r;
  }
  const F t0 = light_position.x - r.ox, t1 = light_position.y - r.oy, t2 = light_position.z - r.oz;
  const F d = simd::stdx::sqrt(t0 * t0 + t1 * t1 + t2 * t2);
  const auto away = d > 0.0f;
  r.dx = select(away, t0 / d, g.Lx), r.dy = select(away, t1 / d, g.Ly), r.dz = select(away, t2 / d, g.Lz);
  r.tfar = select(traced, d * (1.0f - 1e-5f), -1.0f);
  return r;
}

}  // namespace lumen
