// Blinn-Phong: the lecture's Phong model with the half vector, (N·H)^n in place of (R·V)^n
// (SPEC.md, reflection model 3; Blinn 1977, "Models of light reflection for computer synthesized
// pictures"). H = normalize(L + V); the lecture's (L + V)/2 is not unit length.
//   I = Id·kd·(N·L) + Ie·ke·(N·H)^n, no 1/π, specular zero where N·L ≤ 0.
#pragma once
#include <algorithm>
#include <cmath>

#include "lobes.h"
#include "power.h"

namespace lumen {
struct BlinnPhong {
  float n = 32.0f;

  Lobes lobes(const Directions& d) const {
    Lobes out;
    if (!(d.NoL >= 0.0f)) return out;
    vec3 sum = d.L + d.V;
    float len = glm::length(sum);
    // L = -V: H is undefined; that needs N·V = -N·L < 0, so the highlight is 0 there.
    float NoH = len > 1e-12f ? glm::clamp(glm::dot(d.N, sum) / len, 0.0f, 1.0f) : 0.0f;
    out.diffuse = 1.0f;
    out.specular = power(NoH, n) / std::max(d.NoL, kMinCosine);
    out.cosine = d.NoL;
    return out;
  }
};
}  // namespace lumen
