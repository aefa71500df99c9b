// The whole frame (renderer.h), on tiny scenes built in C++: a Lambertian rectangle under a
// point light against the closed form, determinism across thread counts, cancellation.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <thread>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "lumen/errors.h"
#include "lumen/rasterizer.h"
#include "lumen/primitives.h"
#include "lumen/renderer.h"

using namespace lumen;

namespace {

constexpr int kSize = 16;
const rgb kKd(0.5f, 0.6f, 0.7f);
const rgb kIntensity(3.0f, 2.0f, 1.0f);
const vec3 kLight(0.3f, -0.2f, 2.0f);

// A rectangle 8 x 8 in the plane z = 0 (larger than the view, so it is clipped to the screen),
// Lambert kd, a point light in front of it; the camera at (0, 0, 5) looking at the origin.
Scene rectangle_scene(int size = kSize) {
  Scene s;
  s.source = "<test>";
  s.render.width = size;
  s.render.height = size;
  s.render.spp = 1;
  s.render.threads = 1;
  Material m;
  m.name = "lambert";
  m.model = Lambert{};
  m.kd = kKd;
  m.ks = rgb(0.0f);
  s.materials.push_back(m);
  Object o;
  o.where = "objects[0]";
  o.mesh = std::make_shared<const Mesh>(make_rectangle());
  o.world_from_model = glm::scale(mat4(1.0f), vec3(4.0f, 4.0f, 1.0f));
  s.objects.push_back(o);
  PointLight pl;
  pl.position = kLight;
  pl.intensity = kIntensity;
  s.lights.push_back(Light{pl, true});
  return s;
}

// The world point on z = 0 seen through the centre of pixel (x, y): the camera at z = 5 looks
// down -z, fov 40° vertically, square image.
vec3 surface_point(int x, int y, int size, float eye_z = 5.0f) {
  const double t = std::tan(glm::radians(20.0));
  const double nx = 2.0 * (x + 0.5) / size - 1.0, ny = 1.0 - 2.0 * (y + 0.5) / size;
  const double sign = eye_z > 0 ? 1.0 : -1.0;  // seen from -z, view x is world -x
  return vec3(float(sign * std::fabs(eye_z) * t * nx), float(std::fabs(eye_z) * t * ny), 0.0f);
}

// kd/π · I · cosθ / d², with cosθ = |light.z| / d for the plane z = 0.
rgb expected_radiance(vec3 p, vec3 light, rgb kd, rgb intensity) {
  const dvec3 to = dvec3(light) - dvec3(p);
  const double d = glm::length(to);
  const double cos_theta = std::fabs(to.z) / d;
  return rgb(dvec3(kd) / glm::pi<double>() * dvec3(intensity) * cos_theta / (d * d));
}

rgb pixel(const Image& img, int x, int y) {
  const float* p = &img.pixels[(size_t(y) * img.width + x) * 3];
  return rgb(p[0], p[1], p[2]);
}

void expect_image_matches(const Image& img, vec3 light, float eye_z, float rel, const char* what) {
  int bad = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      rgb got = pixel(img, x, y);
      rgb want = expected_radiance(surface_point(x, y, img.width, eye_z), light, kKd, kIntensity);
      for (int c = 0; c < 3; ++c)
        if (!(std::fabs(got[c] - want[c]) <= rel * want[c])) {
          if (++bad <= 5)
            ADD_FAILURE() << what << ": pixel " << x << "," << y << " channel " << c << ": got " << got[c]
                          << ", expected " << want[c];
        }
    }
  EXPECT_EQ(bad, 0) << what;
}

// Several objects, two lights, shadows, 4 samples per pixel: something for the threads to share.
Scene busy_scene(int threads) {
  Scene s = rectangle_scene(96);
  s.render.spp = 4;
  s.render.seed = 17;
  s.render.threads = threads;
  s.ambient = rgb(0.05f);
  Material shiny;
  shiny.name = "shiny";
  shiny.model = BlinnPhong{40.0f};
  shiny.ka = rgb(0.1f);
  shiny.kd = rgb(0.4f, 0.3f, 0.2f);
  shiny.ks = rgb(0.6f);
  shiny.ka = rgb(0.1f);
  s.materials.push_back(shiny);
  Object sphere;
  sphere.where = "objects[1]";
  sphere.material = 1;
  sphere.sphere.center = vec3(-0.4f, 0.2f, 0.6f);
  sphere.sphere.radius = 0.5f;
  s.objects.push_back(sphere);
  Object box;
  box.where = "objects[2]";
  box.mesh = std::make_shared<const Mesh>(make_box());
  box.world_from_model = glm::translate(mat4(1.0f), vec3(0.6f, -0.4f, 0.3f)) * glm::scale(mat4(1.0f), vec3(0.3f));
  s.objects.push_back(box);
  DirectionalLight dl;
  dl.direction = glm::normalize(vec3(0.3f, -0.5f, -1.0f));
  dl.irradiance = rgb(0.8f, 0.7f, 0.6f);
  s.lights.push_back(Light{dl, true});
  return s;
}

}  // namespace

TEST(Renderer, LambertRectangleMatchesClosedForm) {
  Scene s = rectangle_scene();
  RenderStats stats;
  Image img = render(s, &stats);
  ASSERT_EQ(img.width, kSize);
  ASSERT_EQ(img.height, kSize);
  ASSERT_EQ(img.pixels.size(), size_t(kSize * kSize * 3));
  expect_image_matches(img, kLight, 5.0f, 1e-4f, "shadows on");
  EXPECT_EQ(stats.triangles, 2u);
  EXPECT_EQ(stats.samples, size_t(kSize * kSize));
  EXPECT_EQ(stats.threads, 1);
  EXPECT_GT(stats.shadow_rays, 0u);  // and none of them hit the rectangle itself (no acne)
  // The same without shadow rays.
  s.render.shadows = false;
  expect_image_matches(render(s), kLight, 5.0f, 1e-4f, "shadows off");
}

// More samples per pixel average the radiance over the pixel; at 16x16 it varies slowly, so the
// mean stays within a small fraction of the value at the centre.
TEST(Renderer, SupersampledStaysClose) {
  Scene s = rectangle_scene();
  s.render.spp = 16;
  expect_image_matches(render(s), kLight, 5.0f, 2e-2f, "16 spp");
}

// Ambient and emission add to the reflected light: Lo = Le + Ia·ka + Σ f·E.
TEST(Renderer, AmbientAndEmissionAdd) {
  Scene s = rectangle_scene();
  const rgb ambient(0.2f, 0.1f, 0.05f), ka(0.5f, 0.25f, 1.0f), emission(0.01f, 0.02f, 0.03f);
  s.ambient = ambient;
  s.materials[0].ka = ka;
  s.materials[0].emission = emission;
  Image img = render(s);
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      rgb want = expected_radiance(surface_point(x, y, kSize), kLight, kKd, kIntensity) + ambient * ka + emission;
      rgb got = pixel(img, x, y);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], want[c], 1e-4f * want[c]) << x << "," << y;
    }
}

// Seen from behind (camera at z = -5, light at z = -2): a two-sided rectangle is lit on its back
// with the normal flipped; a one-sided one is black there.
TEST(Renderer, BackFaces) {
  Scene s = rectangle_scene();
  s.camera.eye = vec3(0, 0, -5);
  const vec3 light(0.3f, -0.2f, -2.0f);
  std::get<PointLight>(s.lights[0].model).position = light;
  expect_image_matches(render(s), light, -5.0f, 1e-4f, "two-sided, back");
  s.objects[0].two_sided = false;
  Image black = render(s);
  for (float v : black.pixels) ASSERT_EQ(v, 0.0f);
  // The light behind the surface, seen from the front: unlit (N·L < 0), not negative.
  s = rectangle_scene();
  std::get<PointLight>(s.lights[0].model).position = light;
  for (float v : render(s).pixels) ASSERT_EQ(v, 0.0f);
}

TEST(Renderer, DeterministicAcrossThreadCounts) {
  Image a = render(busy_scene(1));
  Image b = render(busy_scene(3));
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0);
  // And from one run to the next.
  Image c = render(busy_scene(3));
  EXPECT_EQ(std::memcmp(b.pixels.data(), c.pixels.data(), b.pixels.size() * sizeof(float)), 0);
  // The scene is not trivial: lit, varied, finite.
  double sum = 0.0;
  for (float v : a.pixels) {
    ASSERT_TRUE(std::isfinite(v));
    ASSERT_GE(v, 0.0f);
    sum += v;
  }
  EXPECT_GT(sum, 0.0);
  // Another seed: another sample pattern, another image.
  Scene other = busy_scene(1);
  other.render.seed = 18;
  Image d = render(other);
  EXPECT_NE(std::memcmp(a.pixels.data(), d.pixels.data(), a.pixels.size() * sizeof(float)), 0);
}

// The memory the render keeps (RenderStats::bytes_*): a mesh that two objects share counted
// once, an analytic sphere's tessellation with the frame's geometry (not the scene), the image
// whole, and no BVH without shadows.
TEST(Renderer, TheMemoryKeptCountsASharedMeshOnce) {
  Scene s = busy_scene(2);
  Object again = s.objects[2];  // the box, moved
  again.world_from_model = glm::translate(mat4(1.0f), vec3(-0.6f, -0.5f, 0.2f)) * glm::scale(mat4(1.0f), vec3(0.2f));
  s.objects.push_back(again);
  RenderStats stats;
  const Image img = render(s, &stats);
  EXPECT_EQ(stats.bytes_scene, s.objects[0].mesh->bytes() + s.objects[2].mesh->bytes());
  EXPECT_EQ(stats.bytes_image, size_t(img.width) * size_t(img.height) * 3 * sizeof(float));
  EXPECT_GT(stats.bytes_geometry, stats.triangles * (sizeof(uvec3) + sizeof(uint32_t)));
  EXPECT_GT(stats.bytes_setup, 0u);
  EXPECT_GT(stats.bytes_bvh, stats.triangles * sizeof(uvec3));
  EXPECT_GT(stats.bytes_tiles, 0u);
  s.render.shadows = false;
  s.cache.reset();
  render(s, &stats);
  EXPECT_EQ(stats.bytes_bvh, 0u);
}

// The frame's tiles shrink as the pixels take more samples (frame_tile_px: a tile holds at most
// kTileSamples of them): the image is the same, bit for bit, in tiles of any size.
TEST(Renderer, TheTilesSizeChangesNoPixel) {
  Scene s = busy_scene(2);
  s.render.spp = 25;  // (tiles of 8 px)
  ASSERT_EQ(frame_tile_px(s.render.spp), 8);
  const Image a = render(s);
  for (int tile : {kTileSize, 13}) {
    s.render.tile_px = tile;
    const Image b = render(s);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    EXPECT_EQ(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)), 0) << tile;
  }
}

// Where every light is a point or directional light, one at most casting shadows, the batched
// models' samples on faces of a SIMD group or more are lit as they are reconstructed
// (surface_reconstruction.h); under two shadowed lights they go through the batches instead.
// Two dark ones, last, add 0 to every sample and trace no ray: the image must be the same to the
// bit either way, with the same rays (Lambert, Blinn-Phong and Phong of an integer and a
// non-integer exponent; faces large, clipped and small; one-sided back faces; 1 and 4 samples a
// pixel; light 0 unshadowed and shadowed).
TEST(Renderer, SamplesLitAsReconstructedTakeTheBatchesBits) {
  for (int spp : {1, 4})
    for (bool shadowed : {false, true}) {
      Scene s = busy_scene(2);
      s.render.spp = spp;
      s.render.width = s.render.height = 128;
      s.lights[0].casts_shadows = shadowed;
      s.lights[1].casts_shadows = false;
      Material phong;
      phong.name = "phong";
      phong.model = Phong{7.5f};
      phong.kd = rgb(0.3f, 0.4f, 0.5f);
      phong.ks = rgb(0.5f);
      s.materials.push_back(phong);
      s.objects[2].material = 2;  // the box: Phong, n = 7.5
      Object away = s.objects[0];  // a one-sided square turned from the eye: black
      away.where = "objects[3]";
      away.two_sided = false;
      away.world_from_model = glm::translate(mat4(1.0f), vec3(-0.5f, -0.6f, 1.0f)) *
                              glm::rotate(mat4(1.0f), glm::pi<float>(), vec3(0.0f, 1.0f, 0.0f)) *
                              glm::scale(mat4(1.0f), vec3(0.3f));
      s.objects.push_back(away);
      Object near = s.objects[1];  // a sphere through the near plane: clipped faces
      near.where = "objects[4]";
      near.sphere.center = vec3(0.5f, 0.5f, 4.9f);
      near.sphere.radius = 0.4f;
      s.objects.push_back(near);
      RenderStats lit_stats, batched_stats;
      const Image lit = render(s, &lit_stats);
      for (int k = 0; k < 2; ++k) {
        PointLight dark;
        dark.position = vec3(0.0f, 0.0f, 3.0f + float(k));
        dark.intensity = rgb(0.0f);
        s.lights.push_back(Light{dark, true});
      }
      const Image batched = render(s, &batched_stats);
      const std::string what = std::to_string(spp) + " spp, shadows " + (shadowed ? "on" : "off");
      ASSERT_EQ(lit.pixels.size(), batched.pixels.size());
      size_t differ = 0, black = 0;
      for (size_t i = 0; i < lit.pixels.size(); ++i) {
        differ += std::memcmp(&lit.pixels[i], &batched.pixels[i], sizeof(float)) != 0;
        black += lit.pixels[i] == 0.0f;
      }
      EXPECT_EQ(differ, 0u) << what;
      EXPECT_EQ(lit_stats.shadow_rays, batched_stats.shadow_rays) << what;
      EXPECT_EQ(lit_stats.shadow_rays > 0, shadowed) << what;
      EXPECT_GT(black, 0u) << what;  // (the back faces, and nothing else black: the scene is lit)
      EXPECT_LT(black, lit.pixels.size() / 4) << what;
    }
}

// Shadow rays that leave a hull face of an object with an own ball start past it (own_ball.h),
// once the rays have repaid finding the hull faces (a few frames here): the image is the same to
// the bit as with none (the meshes not known to be closed, so none has hull faces; spheres and boxes,
// turned, stretched and one mirrored, before the rectangle; a point light and a directional one,
// both casting shadows (the batches) or one (lit as reconstructed); 1 and 4 samples a pixel), and
// many rays do start past.
TEST(Renderer, RaysPastTheirOwnBallFindWhatTheyFoundFromTheirStart) {
  for (int spp : {1, 4})
    for (bool both : {true, false}) {
      Scene s = busy_scene(2);
      s.render.spp = spp;
      s.lights[1].casts_shadows = both;
      s.render.width = s.render.height = 128;
      s.objects.resize(1);  // the rectangle
      for (int k = 0; k < 9; ++k) {
        Object o;
        o.where = "objects[" + std::to_string(k + 1) + "]";
        o.material = 1;
        o.mesh = std::make_shared<const Mesh>(k % 3 == 0 ? make_box() : make_uv_sphere(12 + 6 * k));
        const vec3 at(0.9f * float(k % 3 - 1), 0.9f * float(k / 3 - 1), 0.4f + 0.1f * float(k % 2));
        o.world_from_model = glm::translate(mat4(1.0f), at) * glm::rotate(mat4(1.0f), 0.4f * float(k), vec3(0.3f, 1.0f, 0.2f)) *
                             glm::scale(mat4(1.0f), vec3(0.25f, 0.2f + 0.02f * float(k), k == 4 ? -0.25f : 0.22f));
        s.objects.push_back(o);
      }
      RenderStats with_stats, without_stats;
      Image with;
      for (int frame = 0; frame < 200 && with_stats.own_balls == 0; ++frame) with = render(s, &with_stats);
      Scene plain = s;
      plain.cache.reset();
      for (size_t o = 1; o < plain.objects.size(); ++o) {
        Mesh open = *plain.objects[o].mesh;
        open.closed = false;
        plain.objects[o].mesh = std::make_shared<const Mesh>(std::move(open));
      }
      Image without;
      for (int frame = 0; frame < 5; ++frame) without = render(plain, &without_stats);
      const std::string what = std::to_string(spp) + " spp, " + (both ? "both lights" : "one light") + " casting";
      ASSERT_EQ(with.pixels.size(), without.pixels.size());
      size_t differ = 0;
      for (size_t i = 0; i < with.pixels.size(); ++i) differ += std::memcmp(&with.pixels[i], &without.pixels[i], 4) != 0;
      EXPECT_EQ(differ, 0u) << what;
      EXPECT_EQ(with_stats.own_balls, 9u) << what;
      EXPECT_EQ(without_stats.own_balls, 0u) << what;
      EXPECT_EQ(without_stats.rays_past_own_ball, 0u) << what;
      EXPECT_EQ(with_stats.shadow_rays, without_stats.shadow_rays) << what;
      EXPECT_GT(with_stats.rays_past_own_ball, with_stats.shadow_rays / 5) << what;
    }
}

// A progress callback that returns false cancels the render: RenderCancelled.
TEST(Renderer, ProgressFalseCancelsTinyRender) {
  Scene s = rectangle_scene();
  int calls = 0;
  EXPECT_THROW(render(s, nullptr, [&](double) { ++calls; return false; }), RenderCancelled);
  EXPECT_GE(calls, 1);
}

// The same on a render long enough to be polled while it runs: it stops early.
TEST(Renderer, ProgressFalseCancelsLongRender) {
  Scene s = busy_scene(2);
  s.render.width = s.render.height = 1024;
  s.render.spp = 16;
  std::atomic<int> calls{0};
  std::vector<double> fractions;
  const std::thread::id caller = std::this_thread::get_id();
  bool same_thread = true;
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(render(s, nullptr,
                      [&](double f) {
                        ++calls;
                        fractions.push_back(f);
                        same_thread = same_thread && std::this_thread::get_id() == caller;
                        return false;
                      }),
               RenderCancelled);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(calls.load(), 1);
  EXPECT_TRUE(same_thread) << "the callback runs on the thread that called render";
  for (double f : fractions) {
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
  EXPECT_LT(ms, 3000.0) << "cancellation took " << ms << " ms";
}

// A frame of one tile is cancelled within it (FrameShading::poll): 100,000 lights on 16 samples
// a pixel take seconds (one 16 x 16 tile); the cancel, asked 50 ms in, ends it soon after.
TEST(Renderer, ProgressFalseCancelsWithinATile) {
  Scene s = rectangle_scene(16);
  s.render.spp = 16;
  s.render.threads = 2;
  ASSERT_EQ(frame_tile_px(s.render.spp), 16);
  const Light light = s.lights[0];
  s.lights.assign(100000, light);
  int calls = 0;
  auto t0 = std::chrono::steady_clock::now();  // (from the first call, as the tiles start)
  EXPECT_THROW(render(s, nullptr,
                      [&](double) {
                        if (++calls == 1) t0 = std::chrono::steady_clock::now();
                        return calls == 1;
                      }),
               RenderCancelled);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(calls, 2) << "asked at the start, then once within the tile";
  EXPECT_LT(ms, 600.0) << "cancellation took " << ms << " ms";
}

// Progress that returns true: called with fractions in [0, 1], non-decreasing, ending at 1.
TEST(Renderer, ProgressReportsFractions) {
  Scene s = rectangle_scene(64);
  std::vector<double> seen;
  Image img = render(s, nullptr, [&](double f) { seen.push_back(f); return true; });
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_GE(seen[i], 0.0);
    EXPECT_LE(seen[i], 1.0);
    if (i) EXPECT_GE(seen[i], seen[i - 1]);
  }
  expect_image_matches(img, kLight, 5.0f, 1e-4f, "64x64 with progress");
}

// An exception thrown by the callback reaches the caller.
TEST(Renderer, ProgressExceptionPropagates) {
  Scene s = rectangle_scene();
  EXPECT_THROW(render(s, nullptr, [](double) -> bool { throw std::runtime_error("stop"); }), std::runtime_error);
}
