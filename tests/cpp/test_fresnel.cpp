// Fresnel reflectance (materials/fresnel.h, materials/fresnel_term.h, spectral/tables.h):
// published values, the lecture's sin form, the limits of SPEC.md's failure table (normal
// incidence 0/0, grazing, η = 1, total internal reflection), Schlick's error against the exact
// formula, conductors against an independent complex-arithmetic evaluation, and the metal tables.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <string>

#include "lumen/materials/fresnel.h"
#include "lumen/materials/fresnel_term.h"
#include "lumen/spectral/sampling.h"
#include "lumen/spectral/tables.h"

using namespace lumen;

namespace {

constexpr double kPiD = 3.14159265358979323846;

double f0_closed(double eta) { return ((eta - 1.0) / (eta + 1.0)) * ((eta - 1.0) / (eta + 1.0)); }
double f0_conductor_closed(double eta, double k) {
  return ((eta - 1.0) * (eta - 1.0) + k * k) / ((eta + 1.0) * (eta + 1.0) + k * k);
}

// Unpolarised reflectance of an interface to a medium of complex relative index n + ik, from the
// Fresnel amplitude coefficients in complex arithmetic (Born & Wolf §1.5.2, §14.2), independent
// of the real-arithmetic rewrite in fresnel_conductor:
//   w = sqrt(n̂² - sin²φ) (= n̂·cos θt),  rs = (cos φ - w)/(cos φ + w),  rp = (n̂² cos φ - w)/(n̂² cos φ + w).
double fresnel_complex(double c, double eta, double k) {
  std::complex<double> n(eta, k);
  std::complex<double> n2 = n * n;
  double s2 = 1.0 - c * c;
  std::complex<double> w = std::sqrt(n2 - s2);
  std::complex<double> rs = (c - w) / (c + w);
  std::complex<double> rp = (n2 * c - w) / (n2 * c + w);
  return 0.5 * (std::norm(rs) + std::norm(rp));
}

double deg2cos(double deg) { return std::cos(deg * kPiD / 180.0); }

}  // namespace

TEST(Fresnel, GlassAtNormalIncidenceIsFourPercent) {
  // Glass η = 1.5: ((1.5 - 1)/(1.5 + 1))² = 0.04, the textbook value.
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.5f), 0.04f, 1e-7f);
  EXPECT_NEAR(fresnel_f0(1.5f), 0.04f, 1e-7f);
  EXPECT_NEAR(fresnel_schlick(1.0f, fresnel_f0(1.5f)), 0.04f, 1e-7f);
  EXPECT_NEAR(fresnel_schlick_dielectric(1.0f, 1.5f), 0.04f, 1e-7f);
  EXPECT_NEAR(FresnelTerm::eval(FresnelTerm::Kind::dielectric, 1.0f, 1.5f, 1.0f, 0.0f), 0.04f, 1e-7f);
  EXPECT_NEAR(FresnelTerm::eval(FresnelTerm::Kind::dielectric_schlick, 1.0f, 1.5f, 1.0f, 0.0f), 0.04f, 1e-7f);
  // Water η = 1.33: 0.02006.
  EXPECT_NEAR(fresnel_dielectric(1.0f, 1.33f), f0_closed(1.33), 1e-7);
  // Glass at 45°: Rs = 0.0920, Rp = 0.00847 (Hecht, Optics, fig. 4.22), F = 0.0503.
  double c45 = deg2cos(45.0);
  EXPECT_NEAR(fresnel_dielectric(float(c45), 1.5f), 0.5 * (0.092013 + 0.008466), 1e-5);
  // Brewster's angle of glass, atan(1.5) = 56.31°: Rp = 0, F = Rs/2 = 0.1479/2.
  double cb = std::cos(std::atan(1.5));
  EXPECT_NEAR(fresnel_dielectric(float(cb), 1.5f), 0.5 * 0.147929, 1e-5);
}

TEST(Fresnel, DielectricEqualsLectureSinForm) {
  // Angles 0.05°..90° (c = 1 excluded: the sin form is 0/0 there), four indices.
  double worst = 0.0;
  for (double eta : {1.1, 1.33, 1.5, 2.4}) {
    for (int i = 1; i <= 1800; ++i) {
      double deg = 0.05 * i;
      double c = deg2cos(deg);
      if (c >= 1.0) continue;
      double ref = fresnel_dielectric_sin_form(c, eta);
      double got = fresnel_dielectric(float(c), float(eta));
      ASSERT_TRUE(std::isfinite(ref)) << "deg " << deg << " eta " << eta;
      EXPECT_NEAR(got, ref, 1e-5) << "deg " << deg << " eta " << eta;
      worst = std::max(worst, std::fabs(got - ref));
    }
  }
  std::printf("[fresnel] max |exact(float) - sin form(double)| over 0.05..90 deg, 4 etas: %.3g\n", worst);
  RecordProperty("max_abs_diff_vs_sin_form", std::to_string(worst));
}

TEST(Fresnel, NormalIncidenceLimitAndContinuity) {
  for (double eta : {0.5, 1.0 / 1.5, 1.1, 1.33, 1.5, 2.4, 4.0}) {
    double f0 = f0_closed(eta);
    EXPECT_NEAR(fresnel_dielectric(1.0f, float(eta)), f0, 1e-6) << eta;
    // c → 1: F(c) → F0 (F is smooth in c at 1, F - F0 = O(1 - c)); and the sin form (in double)
    // approaches the same value, so the rewrite really is the sin form's limit.
    double prev = 1e9;
    for (double eps : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
      double got = fresnel_dielectric(float(1.0 - eps), float(eta));
      double diff = std::fabs(got - f0);
      EXPECT_LE(diff, 2.0 * eps + 1e-6) << "eta " << eta << " eps " << eps;
      EXPECT_LE(diff, prev + 1e-7) << "eta " << eta << " eps " << eps;
      prev = diff;
      if (eta > 1.0) {
        EXPECT_NEAR(fresnel_dielectric_sin_form(1.0 - eps, eta), f0, 2.0 * eps + 1e-9) << eta;
      }
    }
  }
}

TEST(Fresnel, GrazingIncidenceIsOne) {
  for (double eta : {1.1, 1.33, 1.5, 2.4, 5.0}) {
    EXPECT_FLOAT_EQ(fresnel_dielectric(0.0f, float(eta)), 1.0f) << eta;
    EXPECT_FLOAT_EQ(fresnel_schlick_dielectric(0.0f, float(eta)), 1.0f) << eta;
    // Continuous: with g = sqrt(η² - 1), Rs ≈ 1 - 4c/g and Rp ≈ 1 - 4η²c/g as c → 0, so
    // 1 - F ≈ 2c(1 + η²)/g: the slope of the approach to 1 is finite and known.
    const double slope = 2.0 * (1.0 + eta * eta) / std::sqrt(eta * eta - 1.0);
    double prev = 1.0;
    for (double c : {1e-2, 1e-3, 1e-4, 1e-5, 1e-6}) {
      double gap = 1.0 - fresnel_dielectric(float(c), float(eta));
      EXPECT_GE(gap, -1e-7);
      EXPECT_LE(gap, 1.02 * slope * c + 1e-6) << "eta " << eta << " c " << c;
      if (c <= 1e-3 && c >= 1e-5) {
        EXPECT_NEAR(gap / c, slope, 0.02 * slope) << "eta " << eta << " c " << c;
      }
      EXPECT_LE(gap, prev + 1e-7);
      prev = gap;
    }
  }
}

TEST(Fresnel, IndexOneReflectsNothing) {
  for (int i = 0; i <= 100; ++i) {
    float c = 0.01f * float(i);
    if (c == 0.0f) continue;  // c = 0, η = 1 is the corner where the two limits (1 and 0) meet
    EXPECT_NEAR(fresnel_dielectric(c, 1.0f), 0.0f, 1e-7f) << c;
    EXPECT_NEAR(fresnel_schlick_dielectric(c, 1.0f), std::pow(1.0f - c, 5.0f), 1e-6f) << c;
    EXPECT_NEAR(fresnel_conductor(c, 1.0f, 0.0f), 0.0f, 1e-7f) << c;
  }
  EXPECT_NEAR(fresnel_f0(1.0f), 0.0f, 0.0f);
}

TEST(Fresnel, TotalInternalReflection) {
  for (double eta : {1.0 / 1.33, 1.0 / 1.5, 1.0 / 2.4}) {
    // Inside the dense medium: sin θt = sin φ / η > 1 beyond the critical angle asin(η).
    double c_crit = std::sqrt(1.0 - eta * eta);
    for (int i = 0; i <= 200; ++i) {
      double c = c_crit * i / 200.0 * 0.999;
      EXPECT_EQ(fresnel_dielectric(float(c), float(eta)), 1.0f) << "eta " << eta << " c " << c;
      EXPECT_EQ(fresnel_schlick_dielectric(float(c), float(eta)), 1.0f) << "eta " << eta << " c " << c;
      EXPECT_NEAR(fresnel_conductor(float(c), float(eta), 0.0f), 1.0f, 1e-6) << "eta " << eta << " c " << c;
    }
    // Continuous up to it: just above the critical angle g = sqrt(η² - 1 + c²) ≈ sqrt(2·c·δ),
    // Rs ≈ 1 - 4g/c, Rp ≈ 1 - 4g/(η²c), so 1 - F ≈ 2·sqrt(2δ/c)·(1 + 1/η²): a square-root approach
    // (the next term is O(δ) relative to it, ~13% at δ = 1e-4, ~4% at 1e-5 for η = 1/2.4).
    const double coef = 2.0 * std::sqrt(2.0 / c_crit) * (1.0 + 1.0 / (eta * eta));
    double prev = 0.0;
    for (double delta : {1e-2, 1e-3, 1e-4, 1e-5}) {
      double gap = 1.0 - fresnel_dielectric(float(c_crit + delta), float(eta));
      EXPECT_GE(gap, -1e-7);
      EXPECT_LE(gap, 1.05 * coef * std::sqrt(delta)) << "eta " << eta << " delta " << delta;
      if (delta <= 1e-5) {
        EXPECT_NEAR(gap / std::sqrt(delta), coef, 0.06 * coef) << "eta " << eta << " delta " << delta;
      }
      if (prev > 0.0) {
        EXPECT_LT(gap, prev) << "eta " << eta << " delta " << delta;
      }
      prev = gap;
      // The sin form agrees just above the critical angle too.
      EXPECT_NEAR(fresnel_dielectric(float(c_crit + delta), float(eta)),
                  fresnel_dielectric_sin_form(c_crit + delta, eta), 2e-3)
          << "eta " << eta << " delta " << delta;
    }
  }
}

TEST(Fresnel, SchlickVersusExactLargestError) {
  // Largest |Schlick - exact| over the angle of incidence, c on a grid of 100001 points.
  // Measured (float library vs float library; a double evaluation of the same formulas gives the
  // same numbers to 4 digits):
  //   η = 1.2: 0.1130 (at 83.0°)   η = 1.5: 0.0357 (at 85.0°)   η = 2.0: 0.0444 (at 85.2°)
  //   η = 2.5: 0.0824 (at 84.4°)   η = 3.0: 0.1250 (at 84.0°)
  // So the brief's guess "< 0.02 for glass" is not the truth: Schlick's largest error for
  // η = 1.5 is 0.0357, near grazing (85°), where both curves climb steeply to 1. The error is
  // smallest near η ≈ 1.6 and grows both ways. The bound asserted is just above the measurement.
  struct Row { double eta, bound; };
  for (Row r : {Row{1.2, 0.12}, Row{1.5, 0.0360}, Row{2.0, 0.046}, Row{2.5, 0.085}, Row{3.0, 0.13}}) {
    double worst = 0.0, at_deg = 0.0;
    float f0 = fresnel_f0(float(r.eta));
    for (int i = 0; i <= 100000; ++i) {
      double c = i / 100000.0;
      double err = std::fabs(double(fresnel_schlick(float(c), f0)) - double(fresnel_dielectric(float(c), float(r.eta))));
      if (err > worst) {
        worst = err;
        at_deg = std::acos(c) * 180.0 / kPiD;
      }
    }
    std::printf("[fresnel] Schlick vs exact, eta %.1f: max abs error %.5f at %.2f deg\n", r.eta, worst, at_deg);
    RecordProperty("schlick_max_err_eta_" + std::to_string(r.eta).substr(0, 3), std::to_string(worst));
    EXPECT_LT(worst, r.bound) << r.eta;
  }
}

TEST(Fresnel, ConductorNormalIncidenceClosedForm) {
  for (double eta : {0.05, 0.2, 0.5, 1.0, 1.44, 2.0, 3.0}) {
    for (double k : {0.0, 0.5, 1.0, 2.5, 3.7, 7.5, 10.0}) {
      double ref = f0_conductor_closed(eta, k);
      EXPECT_NEAR(fresnel_conductor(1.0f, float(eta), float(k)), ref, 2e-6) << eta << " " << k;
      EXPECT_NEAR(fresnel_f0_conductor(float(eta), float(k)), ref, 2e-6) << eta << " " << k;
      // Schlick for a conductor is exact at normal incidence by construction.
      EXPECT_NEAR(FresnelTerm::eval(FresnelTerm::Kind::conductor_schlick, 1.0f, 1.5f, float(eta), float(k)), ref, 2e-6);
    }
  }
  // Aluminium-like η = 1.44, k = 7.5 (Rakic 1995 gives η = 1.37, k = 7.41 at 620 nm):
  // (0.44² + 7.5²)/(2.44² + 7.5²) = 56.4436/62.2036 = 0.907400 (Al mirrors reflect ~90-91% in the red).
  EXPECT_NEAR(fresnel_conductor(1.0f, 1.44f, 7.5f), 56.4436 / 62.2036, 1e-6);
  EXPECT_NEAR(fresnel_conductor(1.0f, 1.44f, 7.5f), 0.9074, 1e-4);
}

TEST(Fresnel, ConductorWithoutAbsorptionIsDielectric) {
  for (double eta : {1.1, 1.33, 1.5, 2.4, 4.0}) {
    for (int i = 0; i <= 400; ++i) {
      double c = i / 400.0;
      EXPECT_NEAR(fresnel_conductor(float(c), float(eta), 0.0f), fresnel_dielectric(float(c), float(eta)), 2e-6)
          << "eta " << eta << " c " << c;
    }
  }
}

TEST(Fresnel, ConductorGrazingIsOne) {
  for (double eta : {0.05, 0.2, 1.0, 1.44, 3.0}) {
    for (double k : {0.0, 1.0, 3.7, 7.5}) {
      if (eta == 1.0 && k == 0.0) continue;  // no interface
      EXPECT_NEAR(fresnel_conductor(0.0f, float(eta), float(k)), 1.0f, 1e-6) << eta << " " << k;
      EXPECT_NEAR(fresnel_conductor(1e-6f, float(eta), float(k)), 1.0f, 1e-4) << eta << " " << k;
    }
  }
}

TEST(Fresnel, ConductorMatchesComplexFresnelEquations) {
  // Independent check of the whole angular curve: complex amplitude coefficients in double.
  double worst = 0.0;
  for (double eta : {0.05, 0.14, 0.5, 1.0, 1.44, 2.5}) {
    for (double k : {0.0, 0.3, 1.9, 3.7, 7.5}) {
      for (int i = 0; i <= 180; ++i) {
        double c = deg2cos(0.5 * i);
        double ref = fresnel_complex(c, eta, k);
        double got = fresnel_conductor(float(c), float(eta), float(k));
        EXPECT_NEAR(got, ref, 1e-5) << "eta " << eta << " k " << k << " deg " << 0.5 * i;
        worst = std::max(worst, std::fabs(got - ref));
      }
    }
  }
  std::printf("[fresnel] conductor vs complex Fresnel equations: max abs diff %.3g\n", worst);
  // Abelès' relation: at 45° Rp = Rs² for any complex index, so F = (Rs + Rs²)/2.
  double c45 = deg2cos(45.0);
  for (double eta : {0.14, 1.44}) {
    for (double k : {3.7, 7.5}) {
      std::complex<double> w = std::sqrt(std::complex<double>(eta, k) * std::complex<double>(eta, k) - 0.5);
      double rs = std::norm((c45 - w) / (c45 + w));
      EXPECT_NEAR(fresnel_conductor(float(c45), float(eta), float(k)), 0.5 * (rs + rs * rs), 1e-5);
    }
  }
}

TEST(Fresnel, MetalTablesNormalIncidence) {
  const char* metals[] = {"Au", "Ag", "Cu", "Al"};
  for (const char* sym : metals) {
    const spectral::MetalTable* t = spectral::find_metal(sym);
    ASSERT_NE(t, nullptr) << sym;
    ASSERT_GE(t->count, 2);
    EXPECT_LE(t->wavelength_nm[0], 380.0f) << sym;
    EXPECT_GE(t->wavelength_nm[t->count - 1], 780.0f) << sym;
    double R[3];
    const float lambdas[3] = {450.0f, 550.0f, 650.0f};
    for (int j = 0; j < 3; ++j) {
      float eta = interpolate_table(t->wavelength_nm, t->eta, t->count, lambdas[j]);
      float k = interpolate_table(t->wavelength_nm, t->k, t->count, lambdas[j]);
      R[j] = fresnel_conductor(1.0f, eta, k);
      EXPECT_NEAR(R[j], f0_conductor_closed(eta, k), 2e-6) << sym << " " << lambdas[j];
      EXPECT_GE(R[j], 0.0);
      EXPECT_LE(R[j], 1.0);
    }
    std::printf("[fresnel] %s normal-incidence R(450, 550, 650 nm) = %.4f %.4f %.4f\n", sym, R[0], R[1], R[2]);
    if (std::string(sym) == "Au" || std::string(sym) == "Cu") {  // reddish
      EXPECT_GT(R[2], R[0] + 0.2) << sym;
    }
  }
  // Published magnitudes (Johnson & Christy 1972; Rakic 1995), loosely: gold ≈ 0.4 at 450 nm
  // and ≈ 0.95 at 650 nm; aluminium ≈ 0.91-0.92 across the visible.
  const spectral::MetalTable* au = spectral::find_metal("Au");
  float au450 = fresnel_conductor(1.0f, interpolate_table(au->wavelength_nm, au->eta, au->count, 450.0f),
                                  interpolate_table(au->wavelength_nm, au->k, au->count, 450.0f));
  EXPECT_NEAR(au450, 0.40, 0.05);
  const spectral::MetalTable* al = spectral::find_metal("Al");
  for (float lam = 400.0f; lam <= 700.0f; lam += 10.0f) {
    float r = fresnel_conductor(1.0f, interpolate_table(al->wavelength_nm, al->eta, al->count, lam),
                                interpolate_table(al->wavelength_nm, al->k, al->count, lam));
    EXPECT_GT(r, 0.86f) << lam;
    EXPECT_LT(r, 0.94f) << lam;
  }
  // Silver reflects more than 90% everywhere in the visible (380-780 nm).
  const spectral::MetalTable* ag = spectral::find_metal("Ag");
  float ag_min = 1.0f;
  for (float lam = 380.0f; lam <= 780.0f; lam += 1.0f) {
    float r = fresnel_conductor(1.0f, interpolate_table(ag->wavelength_nm, ag->eta, ag->count, lam),
                                interpolate_table(ag->wavelength_nm, ag->k, ag->count, lam));
    ag_min = std::min(ag_min, r);
    EXPECT_GT(r, 0.9f) << lam;
  }
  std::printf("[fresnel] silver min normal-incidence R over 380-780 nm: %.4f\n", ag_min);
  // Unknown metals are reported as such.
  EXPECT_EQ(spectral::find_metal("Xx"), nullptr);
  EXPECT_EQ(spectral::find_metal("au"), nullptr);  // case-sensitive, as documented
}

TEST(Fresnel, MetalTablesThroughFresnelTerm) {
  // The same tables, reached the way a material reaches them (per wavelength bin).
  SpectralSampling s(16);
  for (const std::string& sym : spectral::metal_symbols()) {
    FresnelTerm fr;
    fr.kind = FresnelTerm::Kind::conductor;
    fr.metal = spectral::find_metal(sym);
    ASSERT_NE(fr.metal, nullptr);
    EXPECT_TRUE(fr.wants_spectral());
    for (int i = 0; i < s.count; ++i) {
      float eta = fr.eta_at(s, i), k = fr.k_at(s, i);
      EXPECT_NEAR(eta, interpolate_table(fr.metal->wavelength_nm, fr.metal->eta, fr.metal->count, s.wavelength_nm[size_t(i)]), 0.0f);
      float R = FresnelTerm::eval(fr.kind, 1.0f, 1.5f, eta, k);
      EXPECT_NEAR(R, f0_conductor_closed(eta, k), 2e-6);
      EXPECT_TRUE(R >= 0.0f && R <= 1.0f);
    }
  }
}

TEST(Fresnel, RandomArgumentsFinite) {
  std::mt19937 rng(20240611u);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f), ueta(0.2f, 5.0f), uk(0.0f, 10.0f);
  long bad = 0;
  for (int i = 0; i < 200000; ++i) {
    float c = u01(rng);
    if (i % 50 == 0) c = 0.0f;
    if (i % 50 == 1) c = 1.0f;
    float eta = ueta(rng), k = uk(rng);
    if (i % 37 == 0) k = 0.0f;
    float v[5] = {fresnel_dielectric(c, eta), fresnel_schlick_dielectric(c, eta), fresnel_conductor(c, eta, k),
                  fresnel_schlick(c, fresnel_f0_conductor(eta, k)), fresnel_schlick(c, fresnel_f0(eta))};
    for (float x : v)
      if (!(std::isfinite(x) && x >= 0.0f && x <= 1.0f + 1e-6f)) ++bad;
  }
  EXPECT_EQ(bad, 0);
}

// The loader takes η in (0, 1e7]: an η whose square underflows (below ~1e-19, to 0 below ~3e-23)
// once made Schlick's sin²φ/η² a 0/0 at normal incidence (a NaN). Every form stays in [0, 1] over
// the whole range, and tends to 1 as η → 0 (F0 → 1).
TEST(Fresnel, TheSmallestAndLargestIndicesStayInTheUnitInterval) {
  for (float eta : {1e-38f, 1e-30f, 3e-23f, 1e-23f, 1e-19f, 1e-12f, 1e-6f, 1e6f, 1e7f})
    for (int i = 0; i <= 100; ++i) {
      const float c = float(i) / 100.0f;
      for (float f : {fresnel_dielectric(c, eta), fresnel_schlick_dielectric(c, eta), fresnel_conductor(c, eta, 0.0f),
                      fresnel_schlick(c, fresnel_f0(eta))}) {
        EXPECT_TRUE(std::isfinite(f) && f >= 0.0f && f <= 1.0f) << "eta " << eta << " c " << c << ": " << f;
        if (eta <= 1e-6f || eta >= 1e6f) EXPECT_GT(f, 0.99f) << "eta " << eta << " c " << c;
      }
    }
}
