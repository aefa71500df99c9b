// lumen: render a JSON scene to an image.
//   lumen SCENE.json -o OUT.{png,npy,exr} [--width W --height H --spp N --shading MODE --no-shadows
//                                          --threads N --exposure STOPS --tonemap CURVE]
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "lumen/errors.h"
#include "lumen/image_io.h"
#include "lumen/renderer.h"
#include "lumen/scene_loader.h"

// Ctrl-C: the render stops at its next progress check (every ~50 ms) and nothing is written.
static std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

int main(int argc, char** argv) {
  CLI::App app{"lumen: a CPU rasterizer for local illumination with Embree shadow rays"};
  std::string scene_path, out_path, shading;
  int width = 0, height = 0, spp = 0, threads = 0;
  bool no_shadows = false, report = false;
  app.add_option("scene", scene_path, "scene file (JSON, docs/scene-format.md)")->required();
  app.add_option("-o,--output", out_path, "output image (.png: 8-bit sRGB; .npy, .exr: linear float32)")->required();
  auto* opt_width = app.add_option("--width", width, "image width in pixels (overrides image.width)");
  auto* opt_height = app.add_option("--height", height, "image height in pixels (overrides image.height)");
  auto* opt_spp = app.add_option("--spp", spp, "samples per pixel (overrides render.spp)");
  app.add_option("--shading", shading, "flat, gouraud or phong (overrides render.shading)");
  app.add_flag("--no-shadows", no_shadows, "render without shadow rays");
  int area_samples = 0, spectral = 0;
  auto* opt_area = app.add_option("--area-samples", area_samples, "samples of every area light (overrides their \"samples\")");
  auto* opt_spectral = app.add_option("--spectral", spectral, "wavelength bins for every material (overrides render.spectral)");
  auto* opt_threads = app.add_option("--threads", threads, "worker threads, 0 for all cores (overrides render.threads)");
  double exposure = 0.0;
  std::string tonemap;
  auto* opt_exposure = app.add_option("--exposure", exposure, "PNG: multiply by 2^STOPS before the tone curve (overrides image.exposure)");
  auto* opt_tonemap = app.add_option("--tonemap", tonemap, "PNG: clamp, reinhard or aces (overrides image.tonemap)");
  app.add_flag("--report", report, "print the time per stage and the counts");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "lumen: error: " << e.what() << " (see lumen --help)\n";
    return 1;
  }

  try {
    lumen::Scene scene = lumen::load_scene_file(scene_path);
    for (const std::string& w : scene.warnings) std::cerr << "lumen: warning: " << w << "\n";
    lumen::RenderSettings& r = scene.render;
    if (opt_width->count()) r.width = width;
    if (opt_height->count()) r.height = height;
    if (opt_spp->count()) r.spp = spp;
    if (opt_threads->count()) r.threads = threads;
    if (opt_area->count()) r.area_samples = area_samples;
    if (opt_spectral->count()) r.spectral = spectral;
    if (!shading.empty()) r.shading = lumen::parse_shading_mode(shading, "--shading");
    if (no_shadows) r.shadows = false;
    lumen::validate_render_settings(r, scene_path + " with the command-line options");
    lumen::check_output_path(out_path);  // before the render, not after it
    if (opt_exposure->count()) {
      lumen::check_exposure(exposure, "--exposure");
      scene.tone_mapping.exposure = exposure;
    }
    if (opt_tonemap->count()) scene.tone_mapping.curve = lumen::parse_tone_curve(tonemap, "--tonemap");
    if ((opt_exposure->count() || opt_tonemap->count()) && lumen::image_format(out_path) != lumen::ImageFormat::png)
      throw std::invalid_argument("--exposure and --tonemap shape 8-bit output: write a .png (\"" + out_path +
                                  "\" keeps the linear values)");

    const auto start = std::chrono::steady_clock::now();
    bool printed = false;
    int last_percent = -1;
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    lumen::RenderStats stats;
    lumen::Image image = lumen::render(scene, &stats, [&](double fraction) {
      double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      int percent = int(fraction * 100.0);
      if (s > 1.0 && percent != last_percent) {  // a progress line only for renders over a second
        std::fprintf(stderr, "\rlumen: rendering %3d%%", percent);
        last_percent = percent;
        printed = true;
      }
      return !g_interrupted.load();
    });
    if (printed) std::fprintf(stderr, "\n");
    lumen::save_image(image, out_path, scene.tone_mapping);
    if (report)
      std::fprintf(stderr,
                   "lumen: %zu triangles, %zu shadow rays, %d threads; ms: total %.1f, vertex %.1f, "
                   "setup %.1f, bvh %.1f, tiles %.1f (raster %.1f + shade %.1f thread-ms)\n",
                   stats.triangles, stats.shadow_rays, stats.threads, stats.ms_total, stats.ms_vertex,
                   stats.ms_setup, stats.ms_bvh, stats.ms_tiles, stats.thread_ms_raster,
                   stats.thread_ms_shade);
    if (report)
      std::fprintf(stderr,
                   "lumen: memory kept (MB): scene %.1f, geometry %.1f, setup %.1f, bvh %.1f, tiles %.1f, "
                   "image %.1f\n",
                   stats.bytes_scene / 1e6, stats.bytes_geometry / 1e6, stats.bytes_setup / 1e6,
                   stats.bytes_bvh / 1e6, stats.bytes_tiles / 1e6, stats.bytes_image / 1e6);
    if (report)
      for (const std::string& c : stats.choices) std::fprintf(stderr, "lumen: chose %s\n", c.c_str());
  } catch (const lumen::RenderCancelled&) {
    std::cerr << "\nlumen: interrupted, nothing written\n";
    return 130;
  } catch (const std::exception& e) {
    std::cerr << "lumen: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
