// The error budget's rules (error_budget.h): Schlick's largest error against the exact Fresnel
// equations, the adaptive sample count, and when a scene needs no shadow rays.
#include <gtest/gtest.h>

#include <cmath>

#include "lumen/error_budget.h"
#include "lumen/materials/fresnel.h"

using namespace lumen;

namespace {

FresnelTerm dielectric(float ior) {
  FresnelTerm f;
  f.kind = FresnelTerm::Kind::dielectric;
  f.ior = rgb(ior);
  return f;
}

}  // namespace

// The largest relative error |Schlick − exact| / exact over the angles (the absolute one is
// measured in test_fresnel.cpp: 0.0357 at η = 1.5): 0.2324 at η = 1.5, 0.1400 at η = 2, 0.2474 at
// η = 3, from the same formulas evaluated in double (numpy) on the same 1025-point grid.
TEST(ErrorBudget, SchlickLargestRelativeError) {
  EXPECT_NEAR(schlick_largest_error(dielectric(1.5f)), 0.2324f, 0.001f);
  EXPECT_NEAR(schlick_largest_error(dielectric(2.0f)), 0.1400f, 0.001f);
  EXPECT_NEAR(schlick_largest_error(dielectric(3.0f)), 0.2474f, 0.001f);
  // Schlick's own terms, and no Fresnel at all, have nothing to replace.
  FresnelTerm s = dielectric(1.5f);
  s.kind = FresnelTerm::Kind::dielectric_schlick;
  EXPECT_EQ(schlick_largest_error(s), 0.0f);
  EXPECT_EQ(schlick_largest_error(FresnelTerm{}), 0.0f);
}

TEST(ErrorBudget, FresnelIsSchlicksOnlyWithinTheBudget) {
  for (float budget : {0.1f, 0.2f, 0.3f}) {
    Scene scene;
    scene.materials.resize(2);
    scene.materials[0].fresnel = dielectric(2.0f);  // Schlick's relative error 0.140
    scene.materials[1].fresnel = dielectric(1.5f);  // 0.232
    std::vector<std::string> choices;
    choose_fresnel(scene, budget, choices);
    ASSERT_EQ(choices.size(), 2u);
    EXPECT_EQ(scene.materials[0].fresnel.kind == FresnelTerm::Kind::dielectric_schlick, budget >= 0.14f) << budget;
    EXPECT_EQ(scene.materials[1].fresnel.kind == FresnelTerm::Kind::dielectric_schlick, budget >= 0.233f) << budget;
  }
}

TEST(ErrorBudget, AdaptiveSampleCountGrowsWithTheSolidAngleAndShrinksWithTheBudget) {
  // N = ⌈0.17/ε · clamp(√(Ω/0.1), ½, 4) / spp⌉ in [8, 1024].
  EXPECT_EQ(adaptive_sample_count(0.1f, 1, 0.013f), 14);   // 13.08
  EXPECT_EQ(adaptive_sample_count(0.4f, 1, 0.013f), 27);   // 26.15: twice the spread
  EXPECT_EQ(adaptive_sample_count(0.1f, 1, 0.1f), 8);      // the floor
  EXPECT_EQ(adaptive_sample_count(10.0f, 1, 0.0011f), 619);  // 618.2: Ω's factor capped at 4
  EXPECT_EQ(adaptive_sample_count(10.0f, 1, 1e-4f), 1024);  // the cap
  EXPECT_EQ(adaptive_sample_count(0.1f, 4, 0.001f), 43);    // a pixel's spp samples share the work
  int last = 0;
  for (float omega = 1e-4f; omega < 7.0f; omega *= 2.0f) {
    const int n = adaptive_sample_count(omega, 1, 0.003f);
    EXPECT_GE(n, last) << omega;
    last = n;
  }
}

TEST(ErrorBudget, OnlyALoneConvexObjectNeedsNoShadowRays) {
  Scene scene;
  scene.objects.resize(1);  // a sphere (no mesh)
  EXPECT_FALSE(anything_can_occlude(scene));
  scene.objects.resize(2);
  EXPECT_TRUE(anything_can_occlude(scene));
}
