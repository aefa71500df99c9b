// Phong's empirical model, in the lecture's form (SPEC.md, reflection model 2):
//   I = Id·kd·(N·L) + Ie·ke·(R·V)^n,  R = 2(N·L)N - L,  1 ≤ n < ∞.
// This is the lecture's form with no 1/π on the diffuse term, so kd = 1 reflects π times what a
// Lambertian kd = 1 does. The specular term is not weighted by N·L and is zero where N·L ≤ 0.
// (R·V) is clamped to [0, 1] so pow never sees a negative base; a huge n underflows to 0.
#pragma once
#include <algorithm>
#include <cmath>

#include "lobes.h"
#include "power.h"

namespace lumen {
struct Phong {
  float n = 32.0f;

  Lobes lobes(const Directions& d) const {
    Lobes out;
    if (!(d.NoL >= 0.0f)) return out;
    vec3 R = 2.0f * d.NoL * d.N - d.L;
    float RoV = glm::clamp(glm::dot(R, d.V), 0.0f, 1.0f);
    out.diffuse = 1.0f;
    out.specular = power(RoV, n) / std::max(d.NoL, kMinCosine);
    out.cosine = d.NoL;
    return out;
  }
};
}  // namespace lumen
