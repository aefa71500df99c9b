// Fresnel reflectance of unpolarised light, at the cosine c = L·H of the angle of incidence φ.
#pragma once
#include <algorithm>
#include <cmath>

namespace lumen {

// Dielectric, exact. The lecture's form (Cook & Torrance 1982, eq. 7 of SPEC.md)
//   F = ½ · sin²(φ-θ)/sin²(φ+θ) · (1 + cos²(φ+θ)/cos²(φ-θ)),  sin θ = sin φ / η,
// rewritten in cosines (Cook & Torrance 1982, appendix; Walter et al. 2007, eq. 22):
//   g² = η² - 1 + c²,  F = ½ (g-c)²/(g+c)² · (1 + (c(g+c) - 1)² / (c(g-c) + 1)²).
// It is the same function without the sin form's 0/0 at normal incidence, where it gives the
// limit ((η-1)/(η+1))². η = η2/η1 is the relative index; η < 1 with g² < 0 is total internal
// reflection, F = 1.
inline float fresnel_dielectric(float c, float eta) {
  c = std::clamp(std::fabs(c), 0.0f, 1.0f);
  float g2 = eta * eta - 1.0f + c * c;
  if (g2 <= 0.0f) return 1.0f;
  float g = std::sqrt(g2);
  float a = (g - c) / (g + c);
  float b = (c * (g + c) - 1.0f) / (c * (g - c) + 1.0f);
  return std::clamp(0.5f * a * a * (1.0f + b * b), 0.0f, 1.0f);
}

// The lecture's sin form itself, for comparison in the tests (undefined at c = 1 and under TIR).
inline double fresnel_dielectric_sin_form(double c, double eta) {
  double phi = std::acos(c);
  double theta = std::asin(std::sin(phi) / eta);
  double s = std::sin(phi - theta) / std::sin(phi + theta);
  double k = std::cos(phi + theta) / std::cos(phi - theta);
  return 0.5 * s * s * (1.0 + k * k);
}

// Schlick 1994, "An inexpensive BRDF model for physically-based rendering":
//   F ≈ F0 + (1 - F0)(1 - c)^5.
inline float fresnel_schlick(float c, float F0) {
  float m = 1.0f - std::clamp(std::fabs(c), 0.0f, 1.0f);
  float m2 = m * m;
  return F0 + (1.0f - F0) * m2 * m2 * m;
}

// Normal-incidence reflectance of a dielectric of relative index η, and of a conductor η + ik.
inline float fresnel_f0(float eta) {
  float r = (eta - 1.0f) / (eta + 1.0f);
  return r * r;
}
inline float fresnel_f0_conductor(float eta, float k) {
  return ((eta - 1.0f) * (eta - 1.0f) + k * k) / ((eta + 1.0f) * (eta + 1.0f) + k * k);
}

// Schlick for a dielectric, valid on both sides of the interface: for η < 1 it is evaluated at
// the transmitted angle, and total internal reflection, sin²φ ≥ η², gives 1 (compared as
// products: where η² underflows, sin²φ/η² was 0/0 at normal incidence, a NaN).
inline float fresnel_schlick_dielectric(float c, float eta) {
  c = std::clamp(std::fabs(c), 0.0f, 1.0f);
  if (eta < 1.0f) {
    const float sin2 = 1.0f - c * c, eta2 = eta * eta;
    if (sin2 >= eta2) return 1.0f;
    c = std::sqrt(1.0f - sin2 / eta2);
  }
  return fresnel_schlick(c, fresnel_f0(eta));
}

// Conductor with complex index η + ik, exact for unpolarised light (Born & Wolf, "Principles of
// Optics", §14.4; in the form of Pharr, Jakob & Humphreys, "Physically Based Rendering", 3rd ed.,
// §8.2.1):
//   a² + b² = sqrt((η² - k² - sin²φ)² + 4η²k²),  a = sqrt((a² + b² + η² - k² - sin²φ) / 2)
//   Rs = (a²+b² + c² - 2ac) / (a²+b² + c² + 2ac)
//   Rp = Rs · (c²(a²+b²) + sin⁴φ - 2ac·sin²φ) / (c²(a²+b²) + sin⁴φ + 2ac·sin²φ)
//   F = (Rs + Rp) / 2.
inline float fresnel_conductor(float c, float eta, float k) {
  double cd = std::clamp(std::fabs(double(c)), 0.0, 1.0);
  double c2 = cd * cd, s2 = 1.0 - c2, e2 = double(eta) * eta, k2 = double(k) * k;
  double t0 = e2 - k2 - s2;
  double a2pb2 = std::sqrt(t0 * t0 + 4.0 * e2 * k2);
  double a = std::sqrt(std::max(0.0, 0.5 * (a2pb2 + t0)));
  double t1 = a2pb2 + c2, t2 = 2.0 * a * cd;
  double rs = t1 + t2 > 0.0 ? (t1 - t2) / (t1 + t2) : 1.0;
  double t3 = c2 * a2pb2 + s2 * s2, t4 = t2 * s2;
  double rp = t3 + t4 > 0.0 ? rs * (t3 - t4) / (t3 + t4) : rs;
  return float(std::clamp(0.5 * (rs + rp), 0.0, 1.0));
}

}  // namespace lumen
