#include "shading.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>

#include "ball_shadows.h"
#include "batched_lighting.h"
#include "parallel.h"
#include "pixel_buffer.h"
#include "light_group.h"
#include "lights/polygon_irradiance.h"
#include "memory_use.h"
#include "ray_offset.h"
#include "sample_pattern.h"
#include "surface_reconstruction.h"

namespace lumen {

// Where light adds up: a sample's radiance, in ShadingScratch::radiance (by sample) or, for a
// batched sample, in its batch's rad_* arrays (which vector loops add to); or, for a Gouraud
// sample's shadow rays, its share's visible weight. An "owner" names one of them:
static constexpr uint32_t kGouraudRay = 0x80000000u;  // | index into ShadingScratch::gouraud
static constexpr uint32_t kBatchRay = 0x40000000u;    // | BatchModel << 28 | index in its batch
static constexpr uint32_t kPilotRay = 0xC0000000u;    // | index into ShadingScratch::pilots
static uint32_t batch_owner(size_t model, size_t i) { return kBatchRay | uint32_t(model) << 28 | uint32_t(i); }

static void add_radiance(ShadingScratch& sc, uint32_t owner, rgb c) {
  if (owner & kBatchRay) {
    SampleBatch& b = sc.batches[(owner >> 28) & 3u];
    const size_t i = owner & 0x0fffffffu;
    b.rad_r[i] += c.x, b.rad_g[i] += c.y, b.rad_b[i] += c.z;
  } else {
    sc.radiance[owner] += c;
  }
}
static constexpr size_t kMaxRayBatch = 1 << 16;  // shadow rays gathered before tracing them

// Whether a light reflects anything off a batched sample (its out_r, out_g, out_b): with | on the
// comparisons, not ||, so that the structure-of-arrays loops that ask stay free of branches.
static inline bool reflects(float r, float g, float b) { return (r > 0.0f) | (g > 0.0f) | (b > 0.0f); }

ShadingScratch::ShadingScratch() = default;
ShadingScratch::~ShadingScratch() = default;

size_t ShadingScratch::bytes() const {
  const ReconstructionScratch& r = reconstruction;
  const LightsInReconstruction& l = lit_in_reconstruction;
  size_t sum = heap_bytes(gouraud, surfaces, pilots, pilot_order, pilot_square_sum, pilot_variance_sum, pilot_count,
                          light_square_sum, radiance_before, rays, batch_rays.packets, batch_rays.clear_of_main,
                          ray_owner, ray_contribution, visible, radiance, ball_candidates);
  sum += heap_bytes(r.faces, r.visible, r.run_id, r.run_begin, r.runs, r.face_start, r.fill, r.by_face, r.keep[0],
                    r.keep[1], r.keep[2]);
  sum += heap_bytes(l.lights, l.rays.packets, l.rays.clear_of_main, l.seen_r, l.seen_g, l.seen_b, l.hidden_r,
                    l.hidden_g, l.hidden_b, l.sample);
  for (const SampleBatch& b : batches) sum += b.bytes();
  return sum;
}

// Emission and ambient light: Le + Ia·ka (in RGB, or summed over the wavelengths).
static rgb emission_and_ambient(const FrameShading& f, uint32_t mi, rgb kd) {
  const Material& m = f.scene->materials[mi];
  const SpectralMaterial& sm = f.spectral_material[mi];
  const rgb ka = m.ka_follows_kd ? kd : m.ka;
  return m.emission + (sm.ka.empty() || m.textured() ? f.scene->ambient * ka : sm.ambient(f.scene->ambient, f.spectral));
}

void prepare_materials(FrameShading& f, const mat4& view_from_world) {
  const Scene& scene = *f.scene;
  for (const Object& o : scene.objects) f.object_material.push_back(uint32_t(o.material));
  // Spectral where the scene asks for it, else only for the materials that need it.
  bool any = false;
  for (const Material& m : scene.materials) any = any || m.wants_spectral();
  int bins = scene.render.spectral > 0 ? scene.render.spectral : (any ? kDefaultSpectralBins : 0);
  f.spectral = SpectralSampling(bins);
  for (uint32_t mi = 0; mi < scene.materials.size(); ++mi) {
    const Material& m = scene.materials[mi];
    f.material_tangent.push_back(m.tangent_world ? std::optional<vec3>(glm::normalize(mat3(view_from_world) * *m.tangent_world))
                                                 : std::nullopt);
    const bool spectral = bins > 0 && (scene.render.spectral > 0 || m.wants_spectral());
    f.spectral_material.push_back(spectral ? SpectralMaterial(m, f.spectral) : SpectralMaterial());
    f.material_batch.push_back(spectral ? std::nullopt : batch_model(m));
    f.material_exponent.push_back(specular_exponent(m));
    f.material_base.push_back(emission_and_ambient(f, mi, m.kd));  // (its spectral parameters, just set)
    f.textured_batch = f.textured_batch || (f.material_batch[mi] && m.textured());
  }
}

rgb reflected(const FrameShading& f, uint32_t mi, const Directions& d, rgb E_perp, Lobe lobe, const rgb* kd,
              const rgb* ks) {
  const Material& m = f.scene->materials[mi];
  const SpectralMaterial& sm = f.spectral_material[mi];
  Lobes l = m.lobes(d);
  if (lobe == Lobe::specular) l.diffuse = 0.0f;
  if (lobe == Lobe::diffuse) l.specular = 0.0f;
  if (!(l.cosine > 0.0f)) return rgb(0.0f);
  if (!sm.kd.empty()) return sm.brdf(m, l, E_perp, f.spectral, kd, ks) * l.cosine;
  return m.brdf(l, kd ? *kd : m.kd, ks ? *ks : m.ks) * E_perp * l.cosine;
}

// The directions a model sees; the tangent frame only for the models that use one: the
// material's direction or the interpolated UV tangent, made orthogonal to N (Gram-Schmidt).
static Directions directions(const FrameShading& f, uint32_t mi, vec3 N, vec3 L, vec3 V, vec3 t) {
  Directions d = make_directions(N, L, V);
  if (!f.scene->materials[mi].needs_tangent) return d;
  set_tangent_frame(d, f.material_tangent[mi] ? *f.material_tangent[mi] : t);
  return d;
}

static vec3 vertex_tangent(const ViewGeometry& g, uint32_t v) {
  return g.tangent.empty() ? vec3(0.0f) : g.tangent[v];
}

void compute_vertex_lighting(FrameShading& f, int threads) {
  const ViewGeometry& g = *f.geometry;
  const size_t nl = f.lights.size();
  bool any = false;
  for (ShadingMode m : f.object_shading) any = any || m == ShadingMode::gouraud;
  if (!any || nl == 0) return;
  f.vertex_lighting.assign(g.vertex_count() * nl * 2, rgb(0.0f));
  // Which material lights each vertex: the object of any triangle using it.
  std::vector<int32_t> vertex_object(g.vertex_count(), -1);
  for (size_t t = 0; t < g.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) vertex_object[g.triangles[t][k]] = int32_t(g.triangle_object[t]);
  const size_t step = 4096;
  parallel_for((g.vertex_count() + step - 1) / step, threads, [&](size_t c, int) {
    for (size_t v = c * step; v < std::min(g.vertex_count(), (c + 1) * step); ++v) {
      int32_t o = vertex_object[v];
      if (o < 0 || f.object_shading[size_t(o)] != ShadingMode::gouraud) continue;
      const uint32_t mi = f.object_material[size_t(o)];
      const vec3 p = g.position[v], V = glm::normalize(-p), n = g.normal[v];
      rgb kd = f.scene->materials[mi].kd, ks = f.scene->materials[mi].ks;  // textures' means
      if (g.object_has_uvs[size_t(o)])  // Gouraud: the colours too are per vertex, at its UV
        material_colours(f.scene->materials[mi], g.uv[v], 0.0f, kd, ks);
      const vec3 t = vertex_tangent(g, uint32_t(v));
      const uint32_t pattern = pattern_hash(int(v), 0, 0, f.scene->render.seed);
      for (size_t l = 0; l < nl; ++l) {
        rgb front(0.0f), back(0.0f);
        for (int k = 0; k < f.lights[l].sample_count(); ++k) {
          LightSample ls = f.lights[l].sample(p, k, pattern);
          front += reflected(f, mi, directions(f, mi, n, ls.L, V, t), ls.E_perp, Lobe::all, &kd, &ks);
          back += reflected(f, mi, directions(f, mi, -n, ls.L, V, t), ls.E_perp, Lobe::all, &kd, &ks);
        }
        f.vertex_lighting[(v * nl + l) * 2 + 0] = front;
        f.vertex_lighting[(v * nl + l) * 2 + 1] = back;
      }
    }
  });
}

// The interpolated per-vertex lighting of light l (Gouraud).
static rgb gouraud_contribution(const FrameShading& f, const SurfaceSample& s, size_t l) {
  const ViewGeometry& g = *f.geometry;
  const uvec3 t = g.triangles[s.triangle];
  {
    const size_t nl = f.lights.size();
    rgb sum(0.0f);
    for (int k = 0; k < 3; ++k) {
      const size_t side = glm::dot(g.normal[t[k]], s.ng) < 0.0f ? 1 : 0;  // as in reconstruct()
      sum += s.b[k] * f.vertex_lighting[(t[k] * nl + l) * 2 + side];
    }
    return sum;
  }
}

// The unshadowed contribution of sample k of light l at a surface sample: flat (at the face's
// centroid, with its normal) or Phong (at the sample).
static rgb light_contribution(const FrameShading& f, const SurfaceSample& s, size_t l, const LightPoint& x,
                              const LightSample& at_sample, ShadingMode mode, Lobe lobe) {
  const ViewGeometry& g = *f.geometry;
  const uvec3 t = g.triangles[s.triangle];
  if (mode == ShadingMode::flat) {
    vec3 c = (g.position[t.x] + g.position[t.y] + g.position[t.z]) / 3.0f;
    vec3 tc = (vertex_tangent(g, t.x) + vertex_tangent(g, t.y) + vertex_tangent(g, t.z)) / 3.0f;
    LightSample ls = f.lights[l].sample_from(c, x);
    return reflected(f, s.material, directions(f, s.material, s.ng, ls.L, glm::normalize(-c), tc), ls.E_perp, lobe,
                     &s.kd, &s.ks);
  }
  return reflected(f, s.material, directions(f, s.material, s.n, at_sample.L, s.V, s.t), at_sample.E_perp, lobe,
                   &s.kd, &s.ks);
}

// Lambert's closed form for the diffuse part of a polygonal area light (lights/polygon_irradiance.h).
static rgb exact_diffuse(const FrameShading& f, const SurfaceSample& s, size_t l, ShadingMode mode) {
  const AreaLight& a = std::get<AreaLight>(f.lights[l].model);
  vec3 p = s.p, N = s.n;
  if (mode == ShadingMode::flat) {
    const uvec3 t = f.geometry->triangles[s.triangle];
    p = (f.geometry->position[t.x] + f.geometry->position[t.y] + f.geometry->position[t.z]) / 3.0f;
    N = s.ng;
  }
  float E = polygon_irradiance_factor(p, N, a.outline.data(), int(a.outline.size()), a.emitter_normal, a.two_sided);
  return reflected(f, s.material, directions(f, s.material, N, N, glm::normalize(-p), s.t), a.radiance * E, Lobe::diffuse,
                   &s.kd, &s.ks);
}

// Whether light l's diffuse part takes the closed form: asked for, or unoccluded and polygonal.
static bool uses_exact(const FrameShading& f, size_t l) {
  const auto* a = std::get_if<AreaLight>(&f.lights[l].model);
  if (!a || !a->is_planar() || a->method == AreaLight::Method::sampled) return false;
  return a->method == AreaLight::Method::exact || !f.tracer || !f.lights[l].casts_shadows;
}

// The shadow ray from a surface sample to the light point x (ls: what x gives the sample).
static ShadowRay shadow_ray(const FrameShading& f, const SurfaceSample& s, size_t l, const LightPoint& x,
                            const LightSample& ls, ShadingMode mode) {
  const vec3 start = mode == ShadingMode::flat ? s.p : shadow_ray_start(*f.geometry, s);
  vec3 side = glm::dot(s.ng, ls.L) >= 0.0f ? s.ng : -s.ng;
  vec3 origin = offset_ray_origin(start, side);
  const uint32_t group = f.light_group.empty() ? 0u : f.light_group[l];
  if (std::isinf(ls.distance)) return {origin, ls.L, ls.distance, group};
  vec3 to = x.position - origin;
  float d = glm::length(to);
  // Stop just short of the light, so a light on a surface is not shadowed by that surface.
  return {origin, d > 0.0f ? to / d : ls.L, d * (1.0f - 1e-5f), group};
}

// shadow_ray() for every sample of a batch lit by the point or directional light l, a SIMD
// group at a time (light_group.h); the samples that the light does not reach get no ray (tfar < 0).
// Returns how many start past their own ball.
static size_t batch_shadow_rays(const FrameShading& f, const SampleBatch& b, size_t l, ShadowRayBatch& rays) {
  using namespace simd;
  const size_t count = b.size();
  rays.reserve(count + kMaxWidth);  // (whole groups)
  rays.ignored_group = f.light_group.empty() ? 0u : f.light_group[l];
  const bool directional = std::holds_alternative<DirectionalLight>(f.lights[l].model);
  const vec3 x = f.lights[l].point().position;
  size_t past = 0;
  for (size_t i = 0; i < count; i += kWidth) {
    const GroupLight<floats> g{load(&b.Lx[i]),    load(&b.Ly[i]),    load(&b.Lz[i]),   load(&b.distance[i]),
                               load(&b.out_r[i]), load(&b.out_g[i]), load(&b.out_b[i])};
    const GroupRay<floats> r = shadow_ray_group(load(&b.start_x[i]), load(&b.start_y[i]), load(&b.start_z[i]),
                                                load(&b.gx[i]), load(&b.gy[i]), load(&b.gz[i]), g, reflects(g), x,
                                                directional);
    store(r.ox, rays.ox(i)), store(r.oy, rays.oy(i)), store(r.oz, rays.oz(i));
    store(r.dx, rays.dx(i)), store(r.dy, rays.dy(i)), store(r.dz, rays.dz(i)), store(r.tfar, rays.tfar(i));
    // Past the own ball of the sample's object, where it has one (own_ball.h).
    const uint32s object(&b.own_ball[i], stdx::element_aligned);
    floats tnear(0.0f);
    if (f.own_balls && stdx::any_of(object != SampleBatch::kNoOwnBall)) {
      const mask owned = stdx::__proposed::static_simd_cast<mask>(object != SampleBatch::kNoOwnBall);
      const auto ball = [&](float OwnBall::*field) {
        return floats([&](auto j) { return object[j] == SampleBatch::kNoOwnBall ? 0.0f : f.own_balls[object[j]].*field; });
      };
      tnear = tnear_past_own_ball(r.ox, r.oy, r.oz, r.dx, r.dy, r.dz, r.tfar, load(&b.plane_nx[i]),
                                  load(&b.plane_ny[i]), load(&b.plane_nz[i]), load(&b.plane_offset[i]),
                                  ball(&OwnBall::cx), ball(&OwnBall::cy), ball(&OwnBall::cz), ball(&OwnBall::radius),
                                  ball(&OwnBall::reach2), ball(&OwnBall::clearance), owned);
      past += size_t(stdx::popcount(tnear > 0.0f && first_lanes(count - i)));
    }
    store(tnear, rays.tnear(i));
  }
  return past;
}

// The rays that the objects' balls decide (ball_shadows.h), where there are balls and the rays
// pass through no group of their own.
static void decide_by_balls(const FrameShading& f, vec3 light, bool directional, ShadowRayBatch& rays, size_t count,
                            ShadingScratch& sc) {
  if (!f.own_balls || rays.ignored_group != 0) return;
  const BallDecisions d = decide_by_balls(f.own_balls, f.geometry->object_first_triangle.size() - 1, light, directional,
                                          rays, count, sc.ball_candidates);
  sc.rays_decided_by_balls += d.occluded + d.clear;
}

static void record_batch_rays(const ShadowRayBatch& r, size_t count, std::vector<ShadowRay>& out) {
  for (size_t i = 0; i < count; ++i)
    if (r.tfar_of(i) >= 0.0f) out.push_back(r.ray(i));
}

// Traces the gathered shadow rays and adds what the visible ones carry; empties the batch.
static size_t trace_batch(const FrameShading& f, ShadingScratch& sc) {
  const size_t n = sc.rays.size();
  if (n == 0) return 0;
  sc.visible.resize(n);
  if (sc.recorded) sc.recorded->insert(sc.recorded->end(), sc.rays.begin(), sc.rays.end());
  auto t0 = std::chrono::steady_clock::now();
  if (f.scene->render.ray_packets) f.tracer->trace(sc.rays.data(), n, sc.visible.data());
  else f.tracer->trace_single(sc.rays.data(), n, sc.visible.data());
  sc.shadow_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  for (size_t r = 0; r < n; ++r) {
    if (!sc.visible[r]) continue;
    const uint32_t owner = sc.ray_owner[r];
    if ((owner & kPilotRay) == kPilotRay) sc.pilots[owner & ~kPilotRay].add(sc.ray_contribution[r]);
    else if (owner & kGouraudRay) sc.gouraud[owner & ~kGouraudRay].visible += sc.ray_contribution[r].x;
    else add_radiance(sc, owner, sc.ray_contribution[r]);
  }
  sc.rays.clear();
  sc.ray_owner.clear();
  sc.ray_contribution.clear();
  return n;
}

// Area light l under an error budget ε (error_budget.h), at every visible sample of the tile: a
// pilot of a few points (f.pilot_light[l]) first; then the samples whose pilots vary most take
// the light's own N points through `light_sample` (the fixed path), until the tile's expected
// squared error, Σ of the pilots' squared standard errors (k/N of it where refined), is within
// ε² · spp · Σ (the light's mean)²: a pixel averages its spp samples' independent errors, so the
// image's squared error is the samples' mean one over spp. Each tile within it, the image is too.
template <class Fixed>
static void adaptive_area_light(const FrameShading& f, const TileVisibility& vis, ShadingScratch& sc, size_t l,
                                Fixed&& light_sample, size_t& rays_traced) {
  const ViewLight& pilot = *f.pilot_light[l];
  const bool shadowed = f.tracer && f.lights[l].casts_shadows;
  const auto* area = std::get_if<AreaLight>(&f.lights[l].model);
  const bool closed_form = area && area->is_planar();  // (under the budget, "sampled" gives way too)
  sc.pilots.clear();
  auto start = [&](const SurfaceSample& s, uint32_t owner) {
    const ShadingMode mode = f.object_shading[f.geometry->triangle_object[s.triangle]];
    if (mode == ShadingMode::gouraud) return light_sample(s, owner);  // the vertices' lighting, as fixed
    const ivec2 pos = vis.position(s.sample);
    const uint32_t pattern = pattern_hash(pos.x, pos.y, int(l), f.scene->render.seed);
    PilotSample p{s, owner, mode};
    const uint32_t index = uint32_t(sc.pilots.size());
    for (int k = 0; k < pilot.sample_count(); ++k) {
      const LightPoint x = pilot.point(k, pattern);
      const LightSample ls = pilot.sample_from(s.p, x);
      const rgb c = light_contribution(f, s, l, x, ls, mode, Lobe::all);
      ++p.points;
      if (!(c.x > 0.0f || c.y > 0.0f || c.z > 0.0f)) continue;
      if (closed_form) p.add_specular(light_contribution(f, s, l, x, ls, mode, Lobe::specular));
      ++p.rays;
      if (!shadowed) {
        p.add(c);
        continue;
      }
      sc.rays.push_back(shadow_ray(f, s, l, x, ls, mode));
      sc.ray_owner.push_back(kPilotRay | index);
      sc.ray_contribution.push_back(c);
    }
    sc.pilots.push_back(p);
    if (sc.rays.size() >= kMaxRayBatch) rays_traced += trace_batch(f, sc);
  };
  for (size_t m = 0; m < std::size(sc.batches); ++m)
    for (size_t i = 0; i < sc.batches[m].size(); ++i) start(sc.batches[m].surface(i), batch_owner(m, i));
  for (size_t si = 0; si < sc.surface_count; ++si)
    if (!sc.surfaces[si].black) start(sc.surfaces[si], sc.surfaces[si].sample);
  rays_traced += trace_batch(f, sc);
  for (PilotSample& p : sc.pilots) p.whole = closed_form && p.seen == p.rays;
  if (f.pilot_pass) {
    sc.pilot_square_sum.resize(f.lights.size(), 0.0);
    sc.pilot_variance_sum.resize(f.lights.size(), 0.0);
    sc.pilot_count.resize(f.lights.size(), 0.0);
    for (const PilotSample& p : sc.pilots) {
      sc.pilot_square_sum[l] += p.estimate() * p.estimate(), sc.pilot_variance_sum[l] += p.point_variance();
      sc.pilot_count[l] += 1.0;
    }
    return;
  }
  // The tile's share of the frame's squared error: ε² times its samples' squared means, or, when
  // the pilot pass measured it, its sample count times the frame's mean square (so that bright
  // tiles leave room for dark ones, as the image's relative RMSE does).
  const double budget = f.scene->render.target_error, spp = double(f.scene->render.spp);
  const double frame = l < f.pilot_mean_square.size() ? f.pilot_mean_square[l] : 0.0;
  const double kept = double(pilot.sample_count()) / double(f.lights[l].sample_count());  // variance left
  double error = 0.0, allowed = 0.0;
  sc.pilot_order.resize(sc.pilots.size());
  for (size_t i = 0; i < sc.pilots.size(); ++i) {
    error += sc.pilots[i].variance_of_mean();
    allowed += budget * budget * spp * (frame > 0.0 ? frame : sc.pilots[i].estimate() * sc.pilots[i].estimate());
    sc.pilot_order[i] = uint32_t(i);
  }
  std::sort(sc.pilot_order.begin(), sc.pilot_order.end(), [&](uint32_t a, uint32_t b) {
    return sc.pilots[a].variance_of_mean() > sc.pilots[b].variance_of_mean();
  });
  for (size_t r = 0; r < sc.pilot_order.size() && error > allowed && kept < 1.0; ++r) {
    PilotSample& p = sc.pilots[sc.pilot_order[r]];
    error -= p.variance_of_mean() * (1.0 - kept);
    p.refine = true;
  }
  for (const PilotSample& p : sc.pilots) {
    if (p.refine) {
      light_sample(p.surface, p.owner);  // penumbra or near field: the light's own points
      continue;
    }
    if (p.whole)  // seen whole: the diffuse part in closed form
      add_radiance(sc, p.owner, exact_diffuse(f, p.surface, l, p.mode) + p.specular);
    else
      add_radiance(sc, p.owner, p.reached);
  }
}

// Whether the batched samples can be lit as they are reconstructed, in registers
// (reconstruct_tile): every light a point or directional light, one at most casting shadows
// here, and nothing reading the samples after (the fog, the probe's measures). Fills `lit`.
static bool lights_in_reconstruction(const FrameShading& f, LightsInReconstruction& lit) {
  lit.lights.clear();
  lit.shadowed = -1;
  if (f.pilot_pass || f.measure_lights || f.scene->fog.mode != Fog::Mode::none) return false;
  for (size_t l = 0; l < f.lights.size(); ++l) {
    const ViewLight& light = f.lights[l];
    if (!batchable(light)) return false;
    lit.lights.emplace_back(light);
    if (!(f.tracer && light.casts_shadows)) continue;
    if (lit.shadowed >= 0) return false;
    lit.shadowed = int(l);
    lit.shadow_position = light.point().position;
    lit.shadow_directional = std::holds_alternative<DirectionalLight>(light.model);
    lit.rays.ignored_group = f.light_group.empty() ? 0u : f.light_group[l];
  }
  return true;
}

size_t shade_tile(const FrameShading& f, const TileVisibility& vis, ShadingScratch& sc,
                  float* image, int image_width) {
  const Scene& scene = *f.scene;
  const int w = vis.width(), h = vis.range.y1 - vis.range.y0, spp = vis.spp;
  const size_t max_samples = vis.samples();
  // The visible samples: those lit in batches in sc.batches, the others in sc.surfaces[0, count).
  size_t& count = sc.surface_count;
  count = 0;
  // The tile's pixels, written last, are fetched for writing meanwhile (a frame's image is
  // larger than the caches: at 1024², waiting for them took 5% of the shading), unless they are
  // streamed.
  const bool streamed = spp == 1 && streams_rows(image, image_width, vis.range.x0, vis.range.x1);
  for (int y = 0; y < h && !streamed; ++y) {
    const float* row = image + (size_t(vis.range.y0 + y) * image_width + size_t(vis.range.x0)) * 3;
    for (size_t i = 0; i < size_t(w) * 3; i += 64 / sizeof(float)) __builtin_prefetch(row + i, 1);
    __builtin_prefetch(row + size_t(w) * 3 - 1, 1);
  }
  LightsInReconstruction& lit = sc.lit_in_reconstruction;
  const bool light_in_reconstruction = lights_in_reconstruction(f, lit);
  lit.reset(max_samples);
  sc.radiance.resize(max_samples);  // black: the zero bits, set at once (a loop of rgb(0) took 2% of a frame)
  std::memset(static_cast<void*>(sc.radiance.data()), 0, max_samples * sizeof(rgb));
  reconstruct_tile(f, vis, sc.reconstruction, sc.batches, sc.surfaces, count, f.batch_shadows,
                   light_in_reconstruction ? &lit : nullptr, sc.radiance.data());
  size_t rays_traced = 0;
  if (lit.count > 0) {  // their shadow rays, then each sample's radiance, seen or hidden
    for (size_t i = 0; i < lit.count; i += simd::kWidth) {  // (lit.count: whole groups)
      rays_traced += size_t(simd::stdx::popcount(simd::load(lit.rays.tfar(i)) >= 0.0f));
      sc.rays_past_own_ball += size_t(simd::stdx::popcount(simd::load(lit.rays.tnear(i)) > 0.0f));
    }
    if (sc.recorded) record_batch_rays(lit.rays, lit.count, *sc.recorded);
    const auto t0 = std::chrono::steady_clock::now();
    decide_by_balls(f, lit.shadow_position, lit.shadow_directional, lit.rays, lit.count, sc);
    f.tracer->trace(lit.rays, lit.count);
    sc.shadow_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
    for (size_t i = 0; i < lit.count; i += simd::kWidth) {
      const simd::mask seen = simd::load(lit.rays.tfar(i)) >= 0.0f;
      const auto pick = [&](const std::vector<float>& s, const std::vector<float>& h) {
        return simd::select(seen, simd::load(&s[i]), simd::load(&h[i]));
      };
      alignas(64) float r[simd::kWidth], g[simd::kWidth], b[simd::kWidth];
      simd::store(pick(lit.seen_r, lit.hidden_r), r), simd::store(pick(lit.seen_g, lit.hidden_g), g);
      simd::store(pick(lit.seen_b, lit.hidden_b), b);
      for (size_t j = 0; j < simd::kWidth; ++j) sc.radiance[lit.sample[i + j]] = rgb(r[j], g[j], b[j]);
    }
  }
  for (size_t si = 0; si < count; ++si) {
    const SurfaceSample& s = sc.surfaces[si];
    if (!s.black) sc.radiance[s.sample] = emission_and_ambient(f, s.material, s.kd);
  }
  // The batched samples start with their material's emission and ambient (reconstruct_tile); a
  // textured one's, with its texel's kd where ka follows it, is found here.
  if (f.textured_batch)
    for (SampleBatch& b : sc.batches)
      for (size_t i = 0; i < b.size(); ++i)
        if (f.scene->materials[b.material[i]].textured()) {
          const rgb c = emission_and_ambient(f, b.material[i], rgb(b.kd_r[i], b.kd_g[i], b.kd_b[i]));
          b.rad_r[i] = c.x, b.rad_g[i] = c.y, b.rad_b[i] = c.z;
        }

  // FrameShading::measure_lights: what each light adds to the samples' radiance (before fog,
  // which can only dim it), squared and summed: the radiance kept before the light, compared after.
  auto for_each_radiance = [&](auto&& fn) {  // fn(k, channel k's radiance), every sample's
    size_t k = 0;
    for (size_t i = 0; i < max_samples; ++i)
      for (int c = 0; c < 3; ++c) fn(k++, sc.radiance[i][c]);
    for (SampleBatch& b : sc.batches)
      for (float* radiance : {b.rad_r.data(), b.rad_g.data(), b.rad_b.data()})
        for (size_t i = 0; i < b.size(); ++i) fn(k++, radiance[i]);
  };
  auto keep_radiance = [&] {
    sc.radiance_before.resize(3 * (max_samples + sc.batches[0].size() + sc.batches[1].size() + sc.batches[2].size()));
    for_each_radiance([&](size_t k, float v) { sc.radiance_before[k] = v; });
  };
  auto measure_light = [&](size_t l) {
    double sum = 0.0;
    for_each_radiance([&](size_t k, float v) {
      const double d = double(v) - double(sc.radiance_before[k]);
      sum += d * d;
    });
    sc.light_square_sum.resize(f.lights.size(), 0.0);
    sc.light_square_sum[l] += sum;
  };

  for (size_t l = 0; l < f.lights.size(); ++l) {
    if (f.measure_lights) {
      if (l > 0) measure_light(l - 1);
      keep_radiance();
    }
    const ViewLight& light = f.lights[l];
    const bool shadowed = f.tracer && light.casts_shadows;
    const bool exact = uses_exact(f, l);
    const bool batched = batchable(light);
    const int samples = light.sample_count();
    sc.rays.clear();
    sc.ray_owner.clear();
    sc.ray_contribution.clear();
    sc.gouraud.clear();
    // Light l at one sample, one sample at a time: every light and model, every shading mode.
    auto light_sample = [&](const SurfaceSample& s, uint32_t owner) {
      if (f.poll) (*f.poll)();
      const ShadingMode mode = f.object_shading[f.geometry->triangle_object[s.triangle]];
      const ivec2 pos = vis.position(s.sample);
      const uint32_t pattern = pattern_hash(pos.x, pos.y, int(l), f.scene->render.seed);
      if (mode == ShadingMode::gouraud) {
        // The vertices' lighting, scaled by the fraction of the light seen from this sample:
        // its samples weighted by the irradiance each gives (one sample: 0 or 1).
        rgb c = gouraud_contribution(f, s, l);
        if (!(c.x > 0.0f || c.y > 0.0f || c.z > 0.0f)) return;
        if (!shadowed) {
          add_radiance(sc, owner, c);
          return;
        }
        GouraudShare share{s.sample, c, 0.0f, 0.0f};
        for (int k = 0; k < samples; ++k) {
          const LightPoint x = light.point(k, pattern);
          LightSample ls = light.sample_from(s.p, x);
          // (+1e-3: where the interpolated normal turns from the light, the weights stay defined)
          float w = glm::dot(ls.E_perp, rgb(1.0f)) * (std::max(glm::dot(s.n, ls.L), 0.0f) + 1e-3f);
          if (!(w > 0.0f)) continue;
          share.total += w;
          sc.rays.push_back(shadow_ray(f, s, l, x, ls, mode));
          sc.ray_owner.push_back(uint32_t(sc.gouraud.size()) | kGouraudRay);
          sc.ray_contribution.push_back(rgb(w, 0.0f, 0.0f));
        }
        if (share.total > 0.0f) sc.gouraud.push_back(share);
        return;
      }
      Lobe lobe = Lobe::all;
      if (exact) {  // diffuse in closed form, unoccluded; the specular lobe still sampled
        add_radiance(sc, owner, exact_diffuse(f, s, l, mode));
        if (!f.scene->materials[s.material].has_specular()) return;
        lobe = Lobe::specular;
      }
      for (int k = 0; k < samples; ++k) {
        const LightPoint x = light.point(k, pattern);
        const LightSample ls = light.sample_from(s.p, x);
        rgb c = light_contribution(f, s, l, x, ls, mode, lobe);
        if (!(c.x > 0.0f || c.y > 0.0f || c.z > 0.0f)) continue;
        if (!shadowed) {
          add_radiance(sc, owner, c);
          continue;
        }
        sc.rays.push_back(shadow_ray(f, s, l, x, ls, mode));
        sc.ray_owner.push_back(owner);
        sc.ray_contribution.push_back(c);
      }
      // Memory stays bounded whatever spp x samples: trace what has gathered so far.
      if (sc.rays.size() >= kMaxRayBatch) rays_traced += trace_batch(f, sc);
    };
    if (f.pilot_pass && !(l < f.pilot_light.size() && f.pilot_light[l])) continue;
    if (l < f.pilot_light.size() && f.pilot_light[l]) {  // quality "auto": adaptive sampling (error_budget.h)
      adaptive_area_light(f, vis, sc, l, light_sample, rays_traced);
      rays_traced += trace_batch(f, sc);
      for (const GouraudShare& g : sc.gouraud) sc.radiance[g.sample] += g.lighting * (g.visible / g.total);
      continue;
    }
    for (size_t m = 0; m < std::size(sc.batches); ++m) {
      SampleBatch& b = sc.batches[m];
      if (b.size() == 0) continue;
      if (!batched) {  // a light that batches cannot take: their samples one by one
        for (size_t i = 0; i < b.size(); ++i) light_sample(b.surface(i), batch_owner(m, i));
        continue;
      }
      if (f.poll) (*f.poll)();
      if (!shadowed) {
        add_unshadowed_light(b, light);
        continue;
      }
      light_batch(b, light);
      float *rr = b.rad_r.data(), *rg = b.rad_g.data(), *rb = b.rad_b.data();
      const float *cr = b.out_r.data(), *cg = b.out_g.data(), *cb = b.out_b.data();
      sc.rays_past_own_ball += batch_shadow_rays(f, b, l, sc.batch_rays);
      if (sc.recorded) record_batch_rays(sc.batch_rays, b.size(), *sc.recorded);
      auto t0 = std::chrono::steady_clock::now();
      decide_by_balls(f, light.point().position, std::holds_alternative<DirectionalLight>(light.model), sc.batch_rays,
                      b.size(), sc);
      f.tracer->trace(sc.batch_rays, b.size());
      sc.shadow_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
      for (size_t i = 0; i < b.size(); ++i) rays_traced += reflects(cr[i], cg[i], cb[i]);
      // tfar of each sample's ray, < 0 where it does not reach the light (adding 0 where nothing
      // is reflected or the light is occluded: the same as not adding; &, not &&, so that the
      // loop has no branch)
      const ShadowRayBatch& reached = sc.batch_rays;
      for (size_t i = 0; i < b.size(); ++i) {
        const bool lit = reflects(cr[i], cg[i], cb[i]) & (reached.tfar_of(i) >= 0.0f);
        rr[i] += lit ? cr[i] : 0.0f, rg[i] += lit ? cg[i] : 0.0f, rb[i] += lit ? cb[i] : 0.0f;
      }
    }
    for (size_t si = 0; si < count; ++si)
      if (!sc.surfaces[si].black) light_sample(sc.surfaces[si], sc.surfaces[si].sample);
    rays_traced += trace_batch(f, sc);
    for (const GouraudShare& g : sc.gouraud) sc.radiance[g.sample] += g.lighting * (g.visible / g.total);
  }

  if (f.measure_lights && !f.lights.empty()) measure_light(f.lights.size() - 1);

  for (const SampleBatch& b : sc.batches)
    for (size_t i = 0; i < b.size(); ++i) sc.radiance[b.sample[i]] = rgb(b.rad_r[i], b.rad_g[i], b.rad_b[i]);
  // Radiance beyond the float range (every number of a scene may reach 1e30: their products
  // overflow) saturates at the largest float, before the fog (whose 0 · inf was a NaN) and the
  // average (at one sample a pixel without fog, as the resolve writes it): the image's pixels
  // stay finite.
  constexpr float kLargest = std::numeric_limits<float>::max();
  const bool fog = scene.fog.mode != Fog::Mode::none;
  if (spp > 1 || fog)
    for (size_t i = 0; i < max_samples; ++i) sc.radiance[i] = glm::min(sc.radiance[i], rgb(kLargest));

  if (fog) {
    auto fog = [&](uint32_t sample, vec3 p) { sc.radiance[sample] = scene.fog.apply(sc.radiance[sample], glm::length(p)); };
    for (size_t si = 0; si < count; ++si) fog(sc.surfaces[si].sample, sc.surfaces[si].p);
    for (const SampleBatch& b : sc.batches)
      for (size_t i = 0; i < b.size(); ++i) fog(b.sample[i], vec3(b.px[i], b.py[i], b.pz[i]));
  }

  // Resolve: the box filter, the mean of the pixel's samples (one sample: a copy, row by row,
  // saturated; a sum of saturated samples may overflow again: the mean saturates too).
  static_assert(sizeof(rgb) == 3 * sizeof(float), "rgb is three packed floats");
  if (spp == 1) {
    for (int y = 0; y < h; ++y)
      write_row(&sc.radiance[size_t(y) * w].x, image + (size_t(vis.range.y0 + y) * image_width + size_t(vis.range.x0)) * 3,
                size_t(w) * 3, streamed);
    if (streamed) end_streamed_rows();
    return rays_traced;
  }
  const float inv_spp = 1.0f / float(spp);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      rgb sum(0.0f);
      for (int s = 0; s < spp; ++s) sum += sc.radiance[(size_t(y) * w + x) * spp + s];
      float* px = image + (size_t(vis.range.y0 + y) * image_width + size_t(vis.range.x0 + x)) * 3;
      px[0] = std::min(sum.x * inv_spp, kLargest);
      px[1] = std::min(sum.y * inv_spp, kLargest);
      px[2] = std::min(sum.z * inv_spp, kLargest);
    }
  return rays_traced;
}

}  // namespace lumen
