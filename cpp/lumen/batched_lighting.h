// Many shading samples lit by one light at once: the common case of point and directional
// lights on the Lambert, Phong and Blinn-Phong models in RGB (no Fresnel term), shaded at the
// sample. The formulas are those of light.h, lights/attenuation.h and
// materials/{lambert,phong,blinn_phong}.h, operation for operation, so the result is the same to
// the bit (tests/cpp/test_batched_lighting.cpp), but on structure-of-arrays samples lit a SIMD
// group at a time (simd.h: 16 samples with AVX-512, 8 with AVX2), from the light to the radiance
// each reflects in registers.
#pragma once
#include <array>
#include <optional>
#include <vector>

#include "light.h"
#include "material.h"
#include "surface_sample.h"

namespace lumen {

enum class BatchModel { lambert, phong, blinn_phong };

// The batch a material's samples can join, if any.
std::optional<BatchModel> batch_model(const Material& m);
// The exponent n of Phong and Blinn-Phong materials (0 for the others).
float specular_exponent(const Material& m);
// Whether a light can light a batch (point and directional lights).
bool batchable(const ViewLight& light);

// The light, flattened: a point light's position, intensity and attenuation, or a directional
// light's direction to it and irradiance.
struct FlatLight {
  float x, y, z, e0, e1, e2, a0, a1, a2;
  bool point;
  explicit FlatLight(const ViewLight& light) {
    point = std::holds_alternative<PointLight>(light.model);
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

// Surface samples of one model, in structure-of-arrays form: the fields of SurfaceSample
// (without the tangent, which these models do not use), the material's exponent, and where the
// sample's shadow rays start (before their offset). The arrays only grow: a batch is reused
// from tile to tile without allocating.
struct SampleBatch {
  BatchModel model = BatchModel::lambert;
  std::vector<uint32_t> sample, triangle, material;
  std::vector<float> bx, by, bz, px, py, pz, nx, ny, nz, gx, gy, gz, vx, vy, vz;
  std::vector<float> kd_r, kd_g, kd_b, ks_r, ks_g, ks_b, n, start_x, start_y, start_z;
  std::vector<int32_t> integer_n;  // power.h's integer_exponent(n)
  // A sample on a hull face of an object with an own ball (own_ball.h): the object and the
  // face's plane; else kNoOwnBall.
  static constexpr uint32_t kNoOwnBall = 0xffffffffu;
  std::vector<uint32_t> own_ball;
  std::vector<float> plane_nx, plane_ny, plane_nz, plane_offset;
  // The last light_batch: what the light gives each sample (L, distance, as in LightSample)
  // and f·max(0, N·L)·E⊥, the unshadowed radiance it reflects (0 where the light is behind).
  std::vector<float> Lx, Ly, Lz, distance, out_r, out_g, out_b;
  std::vector<float> rad_r, rad_g, rad_b;  // the radiance each sample has so far (its emission and ambient first)

  // The arrays are kept a whole number of kLanes long, and kLanes longer than asked, so that
  // groups of samples are read and written whole from any sample (simd.h; the lanes past size()
  // are never used).
  static constexpr size_t kLanes = 16;
  size_t size() const { return count_; }
  // Room for up to `capacity` samples; empties the batch.
  void reset(size_t capacity);
  // A sample with its material's exponent, where its shadow rays start, and its radiance so far.
  void push(const SurfaceSample& s, float exponent, vec3 start, rgb radiance = rgb(0.0f));
  // Appends `count` samples that the caller fills in place; returns the first one's index.
  size_t extend(size_t count);
  // Keeps the samples whose keep[i] is set, in order.
  void keep_only(const uint32_t* keep);
  SurfaceSample surface(size_t i) const;
  size_t bytes() const;  // the memory its arrays hold
  // The samples' exponents (integer_n): the largest, whether all are integers, whether all are
  // the same. Found once for the batch's samples, however many lights light them.
  struct Exponents {
    int32_t largest = 0;
    bool integer = true, uniform = true;
  };
  const Exponents& exponents();

 private:
  std::array<std::vector<float>*, 29> surface_floats();
  size_t count_ = 0;
  std::optional<Exponents> exponents_;  // (forgotten when the samples change)
};

// Lights every sample of the batch with `light` (batchable(light)): fills L, distance and out.
void light_batch(SampleBatch& b, const ViewLight& light);
// The same without shadows: adds out to rad_r, rad_g, rad_b where it is not 0.
void add_unshadowed_light(SampleBatch& b, const ViewLight& light);

}  // namespace lumen
