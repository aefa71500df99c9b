// The error budget's rules (error_budget.h): Schlick's largest error against the exact Fresnel
// equations, the adaptive sample count, and when a scene needs no shadow rays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "lumen/error_budget.h"
#include "lumen/sample_pattern.h"
#include "lumen/camera.h"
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
  // N = ⌈0.17/ε · clamp(√(Ω/0.1), ½, 4) / spp⌉ in [8, 1024], then the next well-stratified count.
  EXPECT_EQ(adaptive_sample_count(0.1f, 1, 0.013f), 15);   // 13.08: 14 is 2 x 7, 15 3 x 5
  EXPECT_EQ(adaptive_sample_count(0.4f, 1, 0.013f), 28);   // 26.15: twice the spread (27 is 3 x 9)
  EXPECT_EQ(adaptive_sample_count(0.1f, 1, 0.1f), 8);      // the floor
  EXPECT_EQ(adaptive_sample_count(10.0f, 1, 0.0011f), 620);  // 618.2: Ω's factor capped at 4 (20 x 31)
  EXPECT_EQ(adaptive_sample_count(10.0f, 1, 1e-4f), 1024);  // the cap
  EXPECT_EQ(adaptive_sample_count(0.1f, 4, 0.001f), 45);    // a pixel's spp samples share the work (43: 1 x 43)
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

namespace {

// An "image" whose relative RMSE against `ref` is `e` (a constant offset of e·RMS(ref)).
PixelBuffer offset_by(const PixelBuffer& ref, double e) {
  double ms = 0.0;
  for (float v : ref) ms += double(v) * v;
  const float d = float(e * std::sqrt(ms / double(ref.size())));
  PixelBuffer out(ref);
  for (float& v : out) v += d;
  return out;
}

}  // namespace

TEST(ErrorBudget, SamplesPerPixelFromTheMeasuredConvergence) {
  const PixelBuffer sixteen(300, 1.0f);
  // r₄₁₆ = 4^(-β)·r₁₄ with β = ¾: e₁ = r₁₄/√(1 + 4^(-1.5)), spp = ⌈(e₁/ε)^(4/3)⌉.
  const double r14 = 0.2, beta = 0.75;
  const PixelBuffer four = offset_by(sixteen, r14 * std::pow(4.0, -beta));
  const PixelBuffer one = offset_by(four, r14);
  const Aliasing a = measure_aliasing(one, four, sixteen, {});
  const double e1 = r14 / std::sqrt(1.0 + std::pow(4.0, -2.0 * beta));
  EXPECT_NEAR(a.beta, beta, 1e-3);
  EXPECT_NEAR(a.e1, e1, 1e-4);
  for (float budget : {0.1f, 0.01f, 0.003f}) {
    const int expected = std::min(256, well_stratified_count(int(std::ceil(std::pow(e1 / budget, 1.0 / beta)))));
    EXPECT_NEAR(fewest_samples(a, budget), expected, 1) << budget;
  }
  // Without the 16-sample render β is ½, the slowest: never fewer samples than with it.
  const Aliasing slow = measure_aliasing(one, four, {}, {});
  for (float budget : {0.1f, 0.03f, 0.01f}) EXPECT_GE(fewest_samples(slow, budget), fewest_samples(a, budget)) << budget;
  // The emitters' outlines, at rate ½, ask for more where they err more.
  Aliasing bright = a;
  bright.emitters.spheres = 10.0 * e1;
  EXPECT_EQ(fewest_samples(bright, 0.01f), 256);  // (10·0.177/0.01)² > 256: the cap
  bright.emitters.spheres = 2.0 * e1;
  EXPECT_NEAR(fewest_samples(bright, 0.1f), well_stratified_count(int(std::ceil(std::pow(2.0 * e1 / 0.1, 2.0)))), 1);
  // A polygon's straight edges, at rate ¾, ask fewer for the same one-sample error: 6 against 15.
  bright.emitters = {0.0, 2.0 * e1};
  EXPECT_EQ(fewest_samples(bright, 0.1f), well_stratified_count(int(std::ceil(std::pow(2.0 * e1 / 0.1, 4.0 / 3.0)))));
  EXPECT_EQ(fewest_samples(bright, 0.1f), 6);
}

// Independent errors: each render off the converged image by its own zero-mean pattern (Walsh
// functions, orthogonal to one another), the one sample by less than the curve of the others.
TEST(ErrorBudget, TheCentredSampleAndTheStratifiedCurveComeApart) {
  const double e1 = 0.05, e4 = 0.08, beta = 0.75, e16 = e4 * std::pow(4.0, -beta);
  auto render = [](double e, int bit) {
    PixelBuffer out(768, 1.0f);
    for (size_t i = 0; i < out.size(); ++i) out[i] += float(((i >> bit) & 1) ? e : -e);
    return out;
  };
  const PixelBuffer one = render(e1, 0), four = render(e4, 1), sixteen = render(e16, 2);
  const Aliasing a = measure_aliasing(one, four, sixteen, {});
  // (each difference is relative to the second render's level, √(1 + e²): e₁, e₄ within 1%, the
  // small e₁₆, a difference of squares, within 3%)
  EXPECT_NEAR(a.e1, e1, 0.01 * e1);
  EXPECT_NEAR(a.e4, e4, 0.01 * e4);
  EXPECT_NEAR(a.beta, beta, 0.02);
  EXPECT_NEAR(a.at(1.0), e1, 0.01 * e1);
  EXPECT_NEAR(a.at(16.0), e16, 0.03 * e16);
  // One sample is within 0.06; for 0.04 the curve asks 0.08·(s/4)^(-3/4) ≤ 0.04: s ≥ 10.08, 12
  // the first well-stratified count (11 is prime).
  EXPECT_EQ(fewest_samples(a, 0.06f), 1);
  EXPECT_EQ(fewest_samples(a, 0.04f), 12);
  // The model without the three differences would take e₁ = r₁₄/√(1 + 4^(-2β)) = 0.0896 for one
  // sample's error (the centred sample's 0.05 with the stratified 0.08): one sample not within 0.06.
  const Aliasing curve = measure_aliasing(one, four, {}, {});
  EXPECT_GT(fewest_samples(curve, 0.06f), 1);
}

// Where the three differences read sixteen samples as erring more than four (as noise in a few
// hundred pixels may: lights.json at 128 x 80, seed 3, read e₄ 0.084 and e₁₆ 0.19, and chose 6
// samples that erred 0.113 for a budget of 0.1), e₄ is at least r₄₁₆/√2: e₁₆ ≤ e₄.
TEST(ErrorBudget, SixteenSamplesErrNoMoreThanFour) {
  auto render = [](double e, int bit) {
    PixelBuffer out(768, 1.0f);
    for (size_t i = 0; i < out.size(); ++i) out[i] += float(((i >> bit) & 1) ? e : -e);
    return out;
  };
  const PixelBuffer one = render(0.3, 0), four = render(0.08, 1), sixteen = render(0.19, 2);
  const Aliasing a = measure_aliasing(one, four, sixteen, {});
  const double r416 = std::sqrt(0.08 * 0.08 + 0.19 * 0.19);  // (to ~1%: relative to the level)
  EXPECT_NEAR(a.e4, r416 / std::sqrt(2.0), 0.02 * r416);
  EXPECT_GE(a.at(16.0), a.e4 / 4.0 - 1e-12);  // β ≤ 1 from there
  EXPECT_GT(fewest_samples(a, 0.1f), 6);
  // Where sixteen err less, as they should, the three differences stand.
  const Aliasing b = measure_aliasing(one, four, render(0.03, 2), {});
  EXPECT_NEAR(b.e4, 0.08, 0.03 * 0.08);  // (the differences relative to levels of √(1 + e²))
}

// The relative standard error of a mean square difference: none where every pixel differs alike,
// 1 where one pixel holds it all, about 1/√k where k do.
TEST(ErrorBudget, TheDifferenceIsUncertainWhereFewPixelsHoldIt) {
  const PixelBuffer ref(3 * 400, 1.0f);
  EXPECT_NEAR(difference_uncertainty(offset_by(ref, 0.1), ref), 0.0, 1e-6);
  EXPECT_EQ(difference_uncertainty(ref, ref), 0.0);  // (no difference: nothing to be unsure of)
  for (int k : {1, 4, 16, 64}) {
    PixelBuffer img(ref);
    for (int p = 0; p < k; ++p) img[size_t(3 * p * (400 / k))] += 0.5f;  // k pixels, spread out
    const double n = 400.0, expected = std::sqrt((n - k) / (k * (n - 1.0)));  // √(var/n)/mean, exactly
    EXPECT_NEAR(difference_uncertainty(img, ref), expected, 1e-6) << k;
    EXPECT_NEAR(difference_uncertainty(img, ref), 1.0 / std::sqrt(double(k)), 0.1 / std::sqrt(double(k))) << k;
  }
}

TEST(ErrorBudget, TheAreaLightsNoiseSharesTheBudgetWithTheAliasing) {
  Aliasing a;
  a.e1 = 0.2, a.beta = 1.0;
  // e₁²/s² + noise/s ≤ ε²: with noise 0.01 and ε = 0.05, s ≥ 7 (0.00082 + 0.00143 ≤ 0.0025; 6 gives
  // 0.00278), 8 the first well-stratified count.
  EXPECT_EQ(fewest_samples(a, 0.05f, 0.01), 8);
  EXPECT_EQ(fewest_samples(a, 0.05f, 0.0), 4);
  EXPECT_EQ(fewest_samples(a, 0.001f, 1.0), 0);  // not within 256 samples
}

// On a sixteenth of the frame's pixels the 16-sample render costs about two samples a pixel of
// the frame's: it pays where the two counts are more than two samples apart; on a quarter, eight.
TEST(ErrorBudget, TheSixteenSampleRenderOnlyWhereItCanSaveMoreThanItCosts) {
  const PixelBuffer four(300, 1.0f);
  const PixelBuffer one = offset_by(four, 0.05);  // e₁ = 0.0447 (β = ½) .. 0.0485 (β = 1)
  const double sixteenth = 1.0 / 16.0;
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.05f, sixteenth));  // 1 sample either way
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.04f, sixteenth));  // 4 against 4 (never 2)
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.03f, sixteenth));  // 4 (β = ½: 2.2; 3 is 1 x 3) against 4
  EXPECT_TRUE(sixteen_samples_needed(one, four, 0.01f, sixteenth));   // 20 against 6 (5 is 1 x 5)
  EXPECT_TRUE(sixteen_samples_needed(one, four, 0.01f, 0.25));        // 14 against 8
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.01f, 1.0));        // against 32
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.03f, 0.0));        // (free, but 4 either way)
  EXPECT_TRUE(sixteen_samples_needed(one, four, 0.02f, 0.0));         // 6 against 4: free, where they differ
}

// With the area lights' noise in the budget, the counts the choice would make under each rate.
TEST(ErrorBudget, TheSixteenSampleRenderWeighsTheLightsNoiseToo) {
  const PixelBuffer four(300, 1.0f);
  const PixelBuffer one = offset_by(four, 0.05);
  const double sixteenth = 1.0 / 16.0;
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.03f, sixteenth, 0.0));   // 4 against 4
  EXPECT_TRUE(sixteen_samples_needed(one, four, 0.03f, sixteenth, 0.01));   // 15 against 12
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.04f, 0.0, 0.0));         // (free) 4 either way
  EXPECT_TRUE(sixteen_samples_needed(one, four, 0.04f, 0.0, 0.005));        // 6 against 4
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.04f, 0.0, 0.01));        // 8 either way: the noise's
  EXPECT_FALSE(sixteen_samples_needed(one, four, 0.001f, 0.0, 1.0));        // none within 256 either way
}

TEST(ErrorBudget, AnEmittingSphereTakesFacetsByItsContrast) {
  Scene scene;
  scene.render.width = scene.render.height = 200;
  scene.camera.eye = vec3(0.0f, 0.0f, 10.0f);
  scene.camera.target = vec3(0.0f);
  scene.materials.resize(2);  // a lit one, and (as the loader makes) an area light's surface's
  scene.objects.resize(2);  // two spheres of radius 1 side by side
  scene.objects[0].sphere.center = vec3(-2.0f, 0.0f, 0.0f);
  scene.objects[1].sphere.center = vec3(2.0f, 0.0f, 0.0f);
  const FrameTransforms t{view_from_world(scene.camera), clip_from_view(scene.camera, 200, 200),
                          focal_length_px(scene.camera, 200, 200)};
  std::vector<std::string> choices;
  Scene lit = scene;
  choose_tessellation(lit, t, 0.01f, 0.0, choices);
  EXPECT_FALSE(lit.objects[0].tessellation_px || lit.objects[1].tessellation_px);
  // The same with sphere 1 an area light 8 times the image's RMS level: c^(-2/3) = ¼ of the
  // facets' distance for it, and the lit one's grows to keep the sum: Σ ℓ·c^(2/3) = ℓ·(1 + 4).
  AreaLight a;
  a.shape = AreaLight::Shape::sphere;
  a.radiance = rgb(8.0f);
  scene.lights.push_back(Light{LightModel{a}, true});
  scene.materials[1].emission = a.radiance;
  scene.objects[1].material = 1;
  scene.objects[1].emitter_light = 0;
  choose_tessellation(scene, t, 0.01f, 1.0, choices);
  ASSERT_TRUE(scene.objects[1].tessellation_px.has_value());
  EXPECT_FALSE(scene.objects[0].tessellation_px.has_value());
  EXPECT_NEAR(*scene.objects[1].tessellation_px / scene.render.tessellation_px, 0.25f, 1e-4f);
  EXPECT_NEAR(lit.render.tessellation_px / scene.render.tessellation_px, std::sqrt(5.0f / 2.0f), 1e-3f);
  EXPECT_TRUE(has_sphere(scene, true) && !has_sphere(lit, true) && has_sphere(lit));
}

// Between one sample (the centre) and four, no count of two: a curve that asks for 2 gets 4.
TEST(ErrorBudget, TwoSamplesAPixelAreNeverChosen) {
  Aliasing a;
  a.e1 = 0.04, a.beta = 0.5;  // e(2) = 0.028 on the curve, e(4) = 0.02
  EXPECT_EQ(fewest_samples(a, 0.05f), 1);
  EXPECT_EQ(fewest_samples(a, 0.03f), 4);
  for (int k = 0; k < 200; ++k) {
    a.e1 = 0.001 + 0.002 * k, a.beta = 0.5 + 0.0025 * k;
    for (float budget : {0.1f, 0.03f, 0.01f}) EXPECT_NE(fewest_samples(a, budget), 2) << a.e1 << " " << budget;
  }
}

namespace {

// A width x height image of 3 channels filled from value(x, y) (the same in every channel).
template <class F>
PixelBuffer image_of(int width, int height, F value) {
  PixelBuffer image(size_t(width) * size_t(height) * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) image[(size_t(y) * width + x) * 3 + c] = float(value(x, y));
  return image;
}

// The frame's estimate, summed tile by tile over 32-px tiles as render_frame does.
double estimate(const PixelBuffer& image, int width, int height, bool finer_than_pixels = false) {
  SecondDifferences d;
  for (int y = 0; y < height; y += 32)
    for (int x = 0; x < width; x += 32)
      d += second_differences(image.data(), width, {x, y, std::min(width, x + 32), std::min(height, y + 32)});
  return one_sample_error(d, finer_than_pixels);
}

}  // namespace

// Detail finer than a pixel, as uncorrelated as noise: each pixel's centre errs by ±σ against
// the pixel's mean m, a relative error of σ/√(m² + σ²) (0.2425 for m = 1, σ = 0.25), which e_d
// gives exactly (6σ² each), e_o at 0.85 of it.
TEST(ErrorBudget, TheOneSampleFrameEstimatesNoiseLikeAliasingExactly) {
  std::mt19937 rng(7);
  const PixelBuffer noisy = image_of(256, 256, [&](int, int) { return 1.0 + (rng() % 2 ? -0.25 : 0.25); });
  EXPECT_NEAR(estimate(noisy, 256, 256), 0.25 / std::sqrt(1.0 + 0.0625), 0.005);
  EXPECT_NEAR(estimate(noisy, 256, 256, true), 0.25 / std::sqrt(1.0 + 0.0625), 0.005);  // (e_d alone)
}

// Steps between the centres: a pixel's centre errs by Δ·(½ − u) against its box-filtered value,
// u the step's distance from it (a nearly vertical edge in each 32-px tile, sweeping u over
// [0, 1) four times down the frame); e_o's opposite-sign pairs give it exactly, the estimate 1.25
// times that, and 1.34 with the Laplacian term's share and the edge's tilt. On a ramp the centre
// is exact, and on a paraboloid I = a·(x² + y²) it errs by ∇²I/24 = a/6 (e_o's Laplacian term:
// 1.25 times that again).
TEST(ErrorBudget, TheOneSampleFrameOverestimatesStepsAndCurvatureByAQuarter) {
  const int w = 256, h = 256;
  auto step = [](int y) { return 10.0 + (y + 0.5) / 64.0; };  // from 0.2 to 1 at x = step(y) in a tile
  const PixelBuffer centres = image_of(w, h, [&](int x, int y) { return (x % 32) + 0.5 < step(y) ? 0.2 : 1.0; });
  const PixelBuffer truth = image_of(w, h, [&](int x, int y) {
    const double covered = std::clamp(double(x % 32 + 1) - step(y), 0.0, 1.0);  // the pixel's share past it
    return 0.2 + 0.8 * covered;
  });
  double diff = 0.0, sum = 0.0;
  for (size_t i = 0; i < truth.size(); ++i)
    diff += (centres[i] - truth[i]) * (centres[i] - truth[i]), sum += double(truth[i]) * truth[i];
  const double e1 = std::sqrt(diff / sum);
  EXPECT_GT(e1, 0.01);
  EXPECT_NEAR(estimate(centres, w, h) / e1, 1.34, 0.03);
  // (e_d alone: √2, and 5% more for its level over the tiles' inner pixels, darker than the whole)
  EXPECT_NEAR(estimate(centres, w, h, true) / e1, 1.05 * std::sqrt(2.0), 0.03);
  const PixelBuffer ramp = image_of(w, h, [](int x, int y) { return 0.1 + 0.003 * x + 0.002 * y; });
  EXPECT_LT(estimate(ramp, w, h), 1e-5);
  const double a = 1e-4;  // (centred on each tile: I from 1 to 1.05)
  auto bowl = [&](double x, double y) { return 1.0 + a * ((x - 16.0) * (x - 16.0) + (y - 16.0) * (y - 16.0)); };
  const PixelBuffer sampled = image_of(w, h, [&](int x, int y) { return bowl(x % 32 + 0.5, y % 32 + 0.5); });
  double ms = 0.0;
  for (float v : sampled) ms += double(v) * v;
  const double bowl_e1 = (a / 6.0) / std::sqrt(ms / double(sampled.size()));  // I''/24 = 4a/24 (∇² = 4a)
  EXPECT_NEAR(estimate(sampled, w, h) / bowl_e1, 1.25, 0.05);
}
