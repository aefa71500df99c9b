// The error budget, render "quality": "auto": each material, light and object takes the cheapest
// method that keeps the image within render.target_error ε (the relative RMSE against the
// converged image of the same scene), and says what it took (RenderStats::choices).
//   materials    Schlick's Fresnel where its largest relative error over every angle of
//                incidence, at the material's index (or its conductor's η + ik), is within its
//                share of ε; else the exact form.
//   area lights  adaptive shadow sampling: a 4-point pilot at each shading sample, kept where its
//                relative standard error is within ε (and then, for a polygonal light seen whole,
//                Lambert's closed form for the diffuse part); elsewhere, in penumbrae and in the
//                near field, N points, with N from ε and the light's solid angle Ω from the
//                nearest surface:  N = ⌈(½·√f / ε)^(4/3) / spp⌉,  f = clamp(½·√(Ω/2π), 0.02, 0.3)
//                the share of pixels in penumbra, and a pixel's error in a penumbra ~ ½·N^(-3/4)
//                with stratified points (Mitchell, "Consequences of stratified sampling in
//                graphics", SIGGRAPH 1996).
//   objects      Phong shading (at the sample): Gouraud is taken only where it is both within ε,
//                (n + 1)·Δ²/8 ≤ ε for the largest angle Δ between a triangle's vertex normals and
//                the material's exponent n (the interpolation error of a quadratic), and cheaper:
//                no light lit in SIMD batches, and ten times fewer vertices than pixels covered.
//   pixels       samples per pixel from the aliasing measured at a quarter of the resolution;
//   spheres      tessellation_px from the share of the image along their outlines;
//   shadows      no BVH and no shadow ray when nothing can occlude: a lone sphere or plane.
// The budget is shared in quadrature (renderer.cpp): Fresnel 0.4ε, pixels 0.55ε, area lights
// 0.55ε, spheres 0.45ε.
#pragma once
#include <string>
#include <vector>

#include "light.h"
#include "scene.h"
#include "vertex_stage.h"

namespace lumen {

// Schlick's largest relative error |F_schlick − F_exact| / F_exact over cos θ ∈ [0, 1], over the
// channels (0 when the material has no Fresnel term or has Schlick's already; measured data: not
// replaced). The relative error bounds that of the specular term it scales.
float schlick_largest_error(const FresnelTerm& f);

// Replaces the exact Fresnel terms that Schlick's approximates within the budget.
void choose_fresnel(Scene& scene, float budget, std::vector<std::string>& choices);

struct AreaLightPlan {
  bool adaptive = false;
  int pilot = 4;    // points per shading sample first
  int samples = 0;  // points where the pilot is not enough
};
// The plan of area light `light` (view space) for a frame of `g`; `emitter`: the light's own
// object (excluded from the nearest surface), or -1.
AreaLightPlan plan_area_light(const AreaLight& light, const ViewGeometry& g, int emitter, int spp, float budget,
                              std::string& choice);
// The sample count of that plan for a light of solid angle `omega` [sr] from its nearest surface.
int adaptive_sample_count(float omega, int spp, float budget);

// The shading mode of object o under the budget (its own mode when it gives one).
ShadingMode choose_shading(const Scene& scene, const ViewGeometry& g, size_t o, float focal_px, bool batched_lights,
                           float budget, std::string& choice);

// Samples per pixel from three renders of the frame at a quarter of its resolution, at 1, 4 and
// 16 samples. With the error e(s) = e₁·s^(-β) of s stratified samples (β = 1/2 for noise-like
// detail, 3/4 for edges, up to 1), the relative RMSEs between them are r₁₄ = e₁·√(1 + 4^(-2β))
// and r₄₁₆ = 4^(-β)·r₁₄: so β = −log₄(r₄₁₆/r₁₄), clamped to [½, 1], and e₁. At 4x the
// resolution e₁ falls, by ½ if only edges alias (their pixels' share falls 4x); measured on
// scenes/ between 0.22 and 0.65: 0.6 is taken. spp = ⌈(0.6·e₁ / budget)^(1/β)⌉ in [1, 256].
// Without the 16-sample render (`sixteen` empty) β is taken as ½, the slowest: enough when that
// already gives 1 (one_sample_enough()), which saves the costliest of the three renders.
bool one_sample_enough(const std::vector<float>& one, const std::vector<float>& four, float budget);
int choose_spp(const std::vector<float>& one, const std::vector<float>& four, const std::vector<float>& sixteen,
               float budget, std::string& choice);

// render.tessellation_px under the budget: a silhouette whose facets stray t pixels from the
// true outline errs by ~0.6·t in the pixels along it (their covered share, at a contrast of 1),
// a share f = Σ 2πρ / (W·H) of the image: relative RMSE ≈ 0.6·t·√f, so t = budget / (0.6·√f),
// in [0.02, 0.5] (0.5 is the fixed rule's). Without a sphere in view: the scene's own, no choice.
float choose_tessellation_px(const Scene& scene, const FrameTransforms& t, float budget, std::string& choice);

// Whether any surface of the scene can shadow another: false when its surfaces are one sphere
// or one planar mesh (and, with a single light, that light's own surface).
bool anything_can_occlude(const Scene& scene);

}  // namespace lumen
