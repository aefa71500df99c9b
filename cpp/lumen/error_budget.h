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
//   objects      Phong shading (at the sample). Gouraud's bound, (n + 1)·Δ²/8 ≤ ε for the largest
//                angle Δ between a triangle's vertex normals and the material's exponent n (the
//                interpolation error of a quadratic), is reported, but Gouraud is not taken: it
//                never cost less than Phong at the same error (choose_shading).
//   pixels       one sample a pixel where the one-sample frame's own second differences keep it
//                within ε (one_sample_error); else samples per pixel from the aliasing measured
//                on an eighth of the frame's area;
//   spheres      tessellation_px from the share of the image along their outlines and their
//                contrast (an emitting sphere its own);
//   shadows      no BVH and no shadow ray when nothing can occlude: a lone sphere or plane.
// The budget is shared in quadrature (renderer.cpp): Schlick's Fresnel takes its largest error (at
// most 0.4ε; none when every term stays exact), the rest goes to the methods the scene uses in the
// ratios spheres 0.45, pixels 0.55, area lights 0.55.
#pragma once
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "light.h"
#include "pixel_buffer.h"
#include "rasterizer.h"
#include "scene.h"
#include "vertex_stage.h"

namespace lumen {

// Schlick's largest relative error |F_schlick − F_exact| / F_exact over cos θ ∈ [0, 1], over the
// channels (0 when the material has no Fresnel term or has Schlick's already; measured data: not
// replaced). The relative error bounds that of the specular term it scales.
float schlick_largest_error(const FresnelTerm& f);

// Replaces the exact Fresnel terms that Schlick's approximates within the budget; returns the
// largest error so taken (0: every term stays exact, and the budget's share is free for the rest).
float choose_fresnel(Scene& scene, float budget, std::vector<std::string>& choices);

struct AreaLightPlan {
  bool adaptive = false;  // false: `samples` points at every sample, no pilot
  int pilot = 4;    // points per shading sample first
  int samples = 0;  // points where the pilot is not enough
};
// What the pilot pass measured of a light over the frame: the variance of one point's
// contribution (luminance), and the level its error is measured against: the image's mean square
// shared among the k sampled lights, M/k, or its own mean square if larger (0: not measured).
struct PilotStats {
  double level = 0.0, point_variance = 0.0;
};
// The plan of area light `light` (view space) for a frame of `g`; `emitter`: the light's own
// object (excluded from the nearest surface), or -1. Where the pilot pass shows that a pixel's
// spp samples with one or two points each are within the budget (V / (spp·n) ≤ ε²·level), each
// takes n points and no pilot; else the adaptive plan.
AreaLightPlan plan_area_light(const AreaLight& light, const ViewGeometry& g, int emitter, int spp, float budget,
                              const PilotStats& measured, std::string& choice);
// The sample count of that plan for a light of solid angle `omega` [sr] from its nearest surface.
int adaptive_sample_count(float omega, int spp, float budget);

// Each object's size on screen (view space `g`, `focal_px` pixels per unit at the image plane,
// pixels about the image's centre): the area its triangles in front of the eye cover [px²] (both
// sides of a closed surface: twice its silhouette) and the longer side of their bounding box;
// and, for choose_shading, its triangles and the widest angle between one's vertex normals.
struct ScreenFootprint {
  double area = 0.0, extent = 0.0;
  bool in_view = false;  // the box meets the image of half-sizes `half`
  size_t triangles = 0;
  float widest_normal_angle = 0.0f;  // [rad]
};
std::vector<ScreenFootprint> screen_footprints(const ViewGeometry& g, float focal_px, vec2 half);
// The narrowest object in view, its width area/(2·extent) [px] (a sphere ρ px across: ~1.6ρ;
// a wire: its width); infinity without one. Below 2 px, pixel centres alone may miss it.
double narrowest_width_px(const std::vector<ScreenFootprint>& objects);

// The shading mode of object o under the budget (its own mode when it gives one: else per pixel,
// Phong's, with Gouraud's error bound reported), from its footprint on screen.
ShadingMode choose_shading(const Scene& scene, size_t o, const ScreenFootprint& footprint, float budget,
                           std::string& choice);

// Samples per pixel from three renders of the frame at a quarter of its resolution, at 1, 4 and
// 16 samples, each pixel's spread over √2 of the frame's pixels per axis (pixels √2 times the
// frame's, on an eighth of its area: renderer.cpp's aliasing_pass). With the error
// e(s) = e₁·s^(-β) of s stratified samples (β = 1/2 for noise-like detail, 3/4 for edges, up to
// 1), the relative RMSEs between them are r₁₄ = e₁·√(1 + 4^(-2β)) and r₄₁₆ = 4^(-β)·r₁₄: so
// β = −log₄(r₄₁₆/r₁₄), clamped to [½, 1], and e₁, taken for the frame's (0.71 to 0.84 times
// that, from edges to smooth shading). Without the 16-sample render (`sixteen` empty) β is taken
// as ½, the slowest: sixteen_samples_needed() false, its count less the fastest's (β = 1) is at
// most one sample a pixel, or no more than the render costs: twice its 16 samples on
// `pass_share` of the frame's pixels, in samples a pixel of the frame (a small render's fixed
// costs: cornell_area.json's 16-sample render at 32², 2.3 ms, against 1.1 ms a sample of its frame
// at 128²). The samples it saves are up to the gap (β = 1, where cornell.json and
// cornell_area.json land).
// With it, the three errors come apart from the three differences, r_ab² = e_a² + e_b² for
// independent errors: e₁² = (r₁₄² + r₁₁₆² − r₄₁₆²)/2, and so on. The one sample sits at the
// pixel's centre, which errs less than stratified samples on smooth shading (cornell.json:
// 0.022 at one sample, 0.028 at two), so it is not on their curve: the curve is then e₄'s,
// e(s) = e₄·(s/4)^(-β) from 2 samples on, β = log₄(e₄/e₁₆), and e₄ at least r₄₁₆/√2 (sixteen
// samples err no more than four). Where the differences are not those of independent errors (e₁²
// or e₄² would be ≤ 0), the model above.
// `budget` and `noise` are those the choice is made with (fewest_samples): where the area lights'
// noise takes most of a pooled budget, the two rates' counts meet (cornell_area.json at 128²,
// ε = 0.1: 4 samples either way, where the pixels' share alone would have asked the render).
bool sixteen_samples_needed(const PixelBuffer& one, const PixelBuffer& four, float budget, double pass_share,
                            double noise = 0.0);
// The relative standard error of the mean square difference between two RGB images, as an
// estimate of the frame's from a sample of its pixels: √(var(d²)/n)/mean(d²) over the n pixels'
// squared differences d² (0 where they do not differ). Large where a few pixels hold the
// difference: a small object's outline, met by a handful of the measuring passes' pixels.
double difference_uncertainty(const PixelBuffer& a, const PixelBuffer& b);
// The one-sample aliasing of the emitting surfaces' outlines, which an eighth of the area can miss
// when they are small and bright: an edge pixel's coverage c against a sample at its centre errs
// by c − [c > ½], 1/12 in mean square, times the contrast Le² (mean over the channels) over the
// image's mean square L̄²; the relative RMSE is √(Σ ℓ·Le² / (12·W·H·L̄²)), ℓ the outline's pixels
// (2πρ for a sphere, the perimeter of the projected bounding box otherwise). A polygon's straight
// edges fall as spp^(-3/4) (Mitchell 1996; cornell_area.json's ceiling light: as spp^(-0.81)
// from 1 to 4 samples, spp^(-0.93) from 4 to 16); a sphere's outline is taken to fall as
// spp^(-1/2), the slowest rate: curved at the pixel's scale, a sphere light 2 pixels across fell
// as spp^(-0.55) from 4 to 16 samples. L̄² is at least what the emitters give the image, Σ A·Le²
// / (W·H) for the areas A they cover: a small one that every sample misses leaves the measured
// image black.
struct EmitterOutlines {
  double spheres = 0.0, polygons = 0.0;  // the one-sample relative RMSEs of each kind
};
EmitterOutlines emitter_outline_error(const Scene& scene, const FrameTransforms& t, double image_mean_square);
struct Aliasing {
  double e1 = 0.0, beta = 0.5;  // one sample's error, and its rate
  double e4 = 0.0;              // four samples' error, when measured apart: the curve from 2 samples on
  EmitterOutlines emitters;     // the emitters' outlines' (emitter_outline_error), at rates ½ and ¾
  double area = 0.125;          // the share of the frame's area the passes measured (for describe)
  double at(double spp) const {
    const double e = e4 > 0.0 && spp > 1.0 ? e4 * std::pow(spp / 4.0, -beta) : e1 * std::pow(spp, -beta);
    return std::max({e, emitters.spheres / std::sqrt(spp), emitters.polygons * std::pow(spp, -0.75)});
  }
};
Aliasing measure_aliasing(const PixelBuffer& one, const PixelBuffer& four,
                          const PixelBuffer& sixteen, EmitterOutlines emitters);
// The fewest samples per pixel, 1 … 256, with at(spp)² + noise/spp ≤ budget² (noise: the area
// lights' squared relative error at one sample a pixel; 0 without); 0 if even 256 do not. Never
// 2: two samples, stratified along one axis and off the pixel's centre, err more than the
// centred one on smooth shading (scenes/cornell.json at 128², seeds 1-5: 1 spp 0.0292, 2 spp
// 0.0397-0.0420, 4 spp 0.0152-0.0166), which the curve from e₁ does not know.
int fewest_samples(const Aliasing& a, float budget, double noise = 0.0);
std::string describe(const Aliasing& a, int spp);

// The one-sample error of a frame rendered at one sample a pixel, from that frame alone, by its
// second differences d(x) = I(x+1) − 2·I(x) + I(x−1) along x and along y, over the channels.
// A pixel's centre errs against the pixel's mean by −I''/24 on smooth shading (not at all on a
// linear ramp); where a step Δ falls between two centres, at u from one, by Δ·(½ − u): Δ²/12
// over the pair on average; on detail finer than a pixel and as uncorrelated as noise, by its σ.
// Two estimates, with d' the next pixel's d and ⌊ ⌋ the positive part:
//   e_d = √((mean d_x² + mean d_y²) / 12 / mean I²)    a step's two d² of Δ² count Δ²/6 (√2 over),
//         noise's 6σ² on each axis σ² (exact), smooth shading its curvature (over);
//   e_o = √((mean ⌊−d_x·d_x'⌋ + mean ⌊−d_y·d_y'⌋) / 12 + mean (d_x + d_y)² / 576) / mean I²)
//         a step's two d of opposite signs count Δ² once (exact), smooth shading's, of one sign,
//         nothing, but its Laplacian its −I''/24 (exact), noise's (d and d' correlated by −⅔)
//         4.35σ² on each axis (0.85 of it);
// e₁ = min(e_d, 1.25·e_o): over by 1.25 at steps and on smooth shading, exact on noise; but e_d
// alone where the frame has more visible triangles than pixels (`finer_than_pixels`: its
// aliasing is as noise, which e_o can read low: 0.72 for the Stanford bunny at 64²). Over
// scenes/cornell.json and materials.json and the bunny, teapot and spot of ../shared/meshes at
// 64² to 512², 1.15 (the teapot at 256²) to 2.8 times the true error (the room at 64², its smooth
// walls), 1.3 to 1.9 in most. What the centres miss together, none of them shows (a pattern
// locked to the pixel grid, an object between them: renderer.cpp does not judge a frame by
// itself where an object is under 2 px wide).
// The sums are taken tile by tile (render_frame, as each tile is shaded), over the tile's inner
// pixels (one in from its left and top, two from its right and bottom).
// The sums are of the tile's values over its largest (so that no square over- or underflows:
// radiance from 1e-25 to 1e20 reads the same), times its square; a tile holding an infinite or
// NaN value makes them not `finite` (and the error infinite).
struct SecondDifferences {
  bool finite = true;
  double dd_x = 0.0, dd_y = 0.0, i2 = 0.0;   // Σ d_x², Σ d_y², Σ I²
  double do_x = 0.0, do_y = 0.0, lap = 0.0;  // Σ ⌊−d_x·d_x'⌋, Σ ⌊−d_y·d_y'⌋, Σ (d_x + d_y)²
  double n = 0.0;                            // their count (pixels × channels)
  SecondDifferences& operator+=(const SecondDifferences& o);
  double mean_square() const { return n > 0.0 ? i2 / n : 0.0; }  // mean I²
};
SecondDifferences second_differences(const float* image, int width, const TileRange& region);
double one_sample_error(const SecondDifferences& d, bool finer_than_pixels);

// The spheres' tessellation under the budget b. A silhouette whose facets stray t pixels from the
// true outline errs by ~0.6·t·c in the pixels along it, c the sphere's contrast against the
// image's RMS level: 1 for a lit surface, √(mean Le²/mean L²) for an emitting sphere (lights.json's
// is 18 times the image's level, and its outline all of the error). With ℓ = 2πρ pixels of outline
// each, the relative RMSE is 0.6·√(Σ ℓ·c²·t² / (W·H)); a sphere's triangles grow as ρ/t, so the
// fewest for the budget take t ∝ c^(-2/3):  t = b·c^(-2/3) / (0.6·√(Σ ℓ·c^(2/3) / (W·H))),
// in [0.02, 0.5] (0.5 is the fixed rule's; emitters down to 0.01). Sets render.tessellation_px
// (c = 1) and an emitting sphere's own; `image_mean_square`: mean L² over the frame's pixels and
// channels, needed only with an emitting sphere in view. Returns the error so taken: the budget,
// or less where the facets need be no finer than the fixed rule's.
double choose_tessellation(Scene& scene, const FrameTransforms& t, float budget, double image_mean_square,
                           std::vector<std::string>& choices);
// Whether the scene has a sphere (with `emitting`, one that emits: an area light's surface).
bool has_sphere(const Scene& scene, bool emitting = false);

// Whether any surface of the scene can shadow another: false when its surfaces are one sphere
// or one planar mesh (and, with a single light, that light's own surface).
bool anything_can_occlude(const Scene& scene);

}  // namespace lumen
