#include "shading.h"

#include <chrono>
#include <cmath>
#include <iterator>

#include "batched_lighting.h"
#include "parallel.h"
#include "lights/polygon_irradiance.h"
#include "ray_offset.h"
#include "sample_pattern.h"

namespace lumen {

struct SurfaceSample {
  uint32_t sample;     // index into the tile's visibility buffer
  uint32_t triangle;   // index into ViewGeometry::triangles
  uint32_t material;
  vec3 b;              // perspective-correct barycentrics in that triangle
  vec3 p, n, ng, V;    // view-space position, shading normal, geometric normal, toward eye
  vec3 t;              // interpolated tangent (anisotropic materials only), not yet orthogonal
  rgb kd, ks;          // the material's colours here (textures looked up)
  bool black;          // the back of a one-sided surface
  bool batched;        // lit by the batchable lights in a SampleBatch (batched_lighting.h)
};

// A ray owner with this bit set is an index into ShadingScratch::gouraud, not a sample.
static constexpr uint32_t kGouraudRay = 0x80000000u;
static constexpr size_t kMaxRayBatch = 1 << 16;  // shadow rays gathered before tracing them

ShadingScratch::ShadingScratch() = default;
ShadingScratch::~ShadingScratch() = default;

void prepare_materials(FrameShading& f, const mat4& view_from_world) {
  const Scene& scene = *f.scene;
  for (const Object& o : scene.objects) f.object_material.push_back(uint32_t(o.material));
  // Spectral where the scene asks for it, else only for the materials that need it.
  bool any = false;
  for (const Material& m : scene.materials) any = any || m.wants_spectral();
  int bins = scene.render.spectral > 0 ? scene.render.spectral : (any ? kDefaultSpectralBins : 0);
  f.spectral = SpectralSampling(bins);
  for (const Material& m : scene.materials) {
    f.material_tangent.push_back(m.tangent_world ? std::optional<vec3>(glm::normalize(mat3(view_from_world) * *m.tangent_world))
                                                 : std::nullopt);
    const bool spectral = bins > 0 && (scene.render.spectral > 0 || m.wants_spectral());
    f.spectral_material.push_back(spectral ? SpectralMaterial(m, f.spectral) : SpectralMaterial());
    f.material_batch.push_back(spectral ? std::nullopt : batch_model(m));
    f.material_exponent.push_back(specular_exponent(m));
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

// The material's colours at a point: its textures at uv, for a footprint of `footprint` in UV
// units (the mip level follows from it and the texture's size).
static void material_colours(const Material& m, vec2 uv, float footprint, rgb& kd, rgb& ks) {
  kd = m.kd_texture ? m.kd_texture->sample(uv, footprint * float(std::max(m.kd_texture->levels[0].width,
                                                                           m.kd_texture->levels[0].height)))
                    : m.kd;
  ks = m.ks_texture ? m.ks_texture->sample(uv, footprint * float(std::max(m.ks_texture->levels[0].width,
                                                                           m.ks_texture->levels[0].height)))
                    : m.ks;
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

// Perspective-correct barycentrics in the original triangle of raster triangle `id` at the
// fixed-point screen position p (p may lie outside it: the plane's affine extension).
static vec3 surface_barycentrics(const FrameShading& f, uint32_t id, ivec2 p) {
  const RasterTriangle& rt = f.raster->triangle(id);
  // Screen-space barycentrics → perspective-correct ones: weight by 1/w and renormalise.
  // (The edge functions' common factor, the triangle's area, cancels in the normalisation.)
  dvec3 e = edge_functions(rt, p);
  dvec3 bw(e.x * rt.inv_w[0], e.y * rt.inv_w[1], e.z * rt.inv_w[2]);
  vec3 b(bw * (1.0 / (bw.x + bw.y + bw.z)));
  if (rt.clipped != kNoTriangle) {
    const PieceBarycentrics& pb = f.raster->piece(rt, id);
    b = b.x * pb.b[0] + b.y * pb.b[1] + b.z * pb.b[2];
  }
  return b;
}

// What every sample of one triangle shares: read once for a run of samples on the same triangle
// (on large triangles, most of a tile).
struct FaceData {
  uint32_t id = kNoTriangle;  // raster triangle id
  uint32_t triangle, object, material;
  uvec3 t;
  vec3 p0, p1, p2, n0, n1, n2;
  vec3 ng;  // unit geometric normal, if the triangle's view-space area is not 0
  bool has_normal, two_sided, flat, textured;
  bool batched;  // shaded at the sample with a model of batched_lighting.h
};

static void load_face(const FrameShading& f, uint32_t id, FaceData& face) {
  const ViewGeometry& g = *f.geometry;
  const RasterTriangle& rt = f.raster->triangle(id);
  face.id = id;
  face.triangle = rt.triangle;
  face.object = g.triangle_object[rt.triangle];
  face.material = f.object_material[face.object];
  face.t = g.triangles[rt.triangle];
  face.p0 = g.position[face.t.x], face.p1 = g.position[face.t.y], face.p2 = g.position[face.t.z];
  face.n0 = g.normal[face.t.x], face.n1 = g.normal[face.t.y], face.n2 = g.normal[face.t.z];
  const vec3 cross = glm::cross(face.p1 - face.p0, face.p2 - face.p0);
  const float area2 = glm::length(cross);
  face.has_normal = area2 > 0.0f && std::isfinite(area2);
  face.ng = cross * (1.0f / area2);
  face.two_sided = f.scene->objects[face.object].two_sided;
  face.flat = f.object_shading[face.object] == ShadingMode::flat;
  face.batched = f.object_shading[face.object] == ShadingMode::phong && f.material_batch[face.material].has_value();
  face.textured = f.scene->materials[face.material].textured() && g.object_has_uvs[face.object];
}

// Reconstructs the surface at one visible sample from the visibility buffer.
static void reconstruct(const FrameShading& f, const TileVisibility& vis, uint32_t s, FaceData& face,
                        SurfaceSample& out) {
  const ViewGeometry& g = *f.geometry;
  const uint32_t id = vis.id[s];
  if (id != face.id) load_face(f, id, face);
  const vec3 b = surface_barycentrics(f, id, vis.position[s]);
  out.sample = s;
  out.triangle = face.triangle;
  out.material = face.material;
  out.b = b;
  const uvec3 t = face.t;
  out.p = b.x * face.p0 + b.y * face.p1 + b.z * face.p2;
  out.V = glm::normalize(-out.p);
  // A sliver whose view-space area rounds to 0 still covered a sample: face the eye.
  out.ng = face.has_normal ? face.ng : out.V;
  const bool front = glm::dot(out.ng, out.V) >= 0.0f;
  out.black = !front && !face.two_sided;
  out.batched = face.batched && !out.black;
  vec3 n = b.x * face.n0 + b.y * face.n1 + b.z * face.n2;
  float len = glm::length(n);
  out.n = (len > 1e-12f && !face.flat) ? n * (1.0f / len) : out.ng;
  out.t = g.tangent.empty() ? vec3(0.0f)
                            : b.x * g.tangent[t.x] + b.y * g.tangent[t.y] + b.z * g.tangent[t.z];
  const Material& m = f.scene->materials[out.material];
  if (face.textured) {  // without UVs: the textures' mean colours
    // UVs one pixel right and one down, on the same plane: the sample's footprint in UV, for
    // the mip level; with spp samples a sample covers 1/spp of the pixel.
    auto uv_at = [&](vec3 bb) { return bb.x * g.uv[t.x] + bb.y * g.uv[t.y] + bb.z * g.uv[t.z]; };
    const ivec2 pos = vis.position[s];
    vec2 uv = uv_at(b);
    vec2 dx = uv_at(surface_barycentrics(f, id, pos + ivec2(kSubpixelScale, 0))) - uv;
    vec2 dy = uv_at(surface_barycentrics(f, id, pos + ivec2(0, kSubpixelScale))) - uv;
    float footprint = std::max(glm::length(dx), glm::length(dy)) / std::sqrt(float(vis.spp));
    material_colours(m, uv, footprint, out.kd, out.ks);
  } else {
    out.kd = m.kd;
    out.ks = m.ks;
  }
  // Seen from behind a two-sided surface: shade it with its normal flipped. The winding decides
  // front and back; the shading normal then follows the side the eye sees, so that a mesh whose
  // normals disagree with its winding is still lit on the visible side.
  if (!front) out.ng = -out.ng;
  if (glm::dot(out.n, out.ng) < 0.0f) out.n = -out.n;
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
  const ViewGeometry& g = *f.geometry;
  vec3 start = s.p;
  if (mode != ShadingMode::flat) {
    const uvec3 t = g.triangles[s.triangle];
    const vec3 pv[3] = {g.position[t.x], g.position[t.y], g.position[t.z]};
    vec3 nv[3] = {g.normal[t.x], g.normal[t.y], g.normal[t.z]};
    for (vec3& n : nv)
      if (glm::dot(n, s.ng) < 0.0f) n = -n;  // the side the eye sees, as in reconstruct()
    start = terminator_safe_point(s.p, pv, nv, s.b);
  }
  vec3 side = glm::dot(s.ng, ls.L) >= 0.0f ? s.ng : -s.ng;
  vec3 origin = offset_ray_origin(start, side);
  const uint32_t group = f.light_group.empty() ? 0u : f.light_group[l];
  if (std::isinf(ls.distance)) return {origin, ls.L, ls.distance, group};
  vec3 to = x.position - origin;
  float d = glm::length(to);
  // Stop just short of the light, so a light on a surface is not shadowed by that surface.
  return {origin, d > 0.0f ? to / d : ls.L, d * (1.0f - 1e-5f), group};
}

// Traces the gathered shadow rays and adds what the visible ones carry; empties the batch.
static size_t trace_batch(const FrameShading& f, ShadingScratch& sc) {
  const size_t n = sc.rays.size();
  if (n == 0) return 0;
  sc.visible.resize(n);
  auto t0 = std::chrono::steady_clock::now();
  if (f.scene->render.ray_packets) f.tracer->trace(sc.rays.data(), n, sc.visible.data());
  else f.tracer->trace_single(sc.rays.data(), n, sc.visible.data());
  sc.shadow_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  for (size_t r = 0; r < n; ++r) {
    if (!sc.visible[r]) continue;
    const uint32_t owner = sc.ray_owner[r];
    if (owner & kGouraudRay) sc.gouraud[owner & ~kGouraudRay].visible += sc.ray_contribution[r].x;
    else sc.radiance[owner] += sc.ray_contribution[r];
  }
  sc.rays.clear();
  sc.ray_owner.clear();
  sc.ray_contribution.clear();
  return n;
}

size_t shade_tile(const FrameShading& f, const TileVisibility& vis, ShadingScratch& sc,
                  float* image, int image_width) {
  const Scene& scene = *f.scene;
  const int w = vis.width(), h = vis.range.y1 - vis.range.y0, spp = vis.spp;
  const size_t max_samples = size_t(w) * size_t(h) * size_t(spp);
  if (sc.surfaces.size() < max_samples) sc.surfaces.resize(max_samples);
  size_t count = 0;  // the visible samples, sc.surfaces[0, count)
  sc.radiance.assign(max_samples, rgb(0.0f));
  FaceData face;
  // Visit the tile in 4x4-pixel blocks so that the shadow rays of a packet are coherent.
  for (int by = 0; by < h; by += 4)
    for (int bx = 0; bx < w; bx += 4)
      for (int y = by; y < std::min(h, by + 4); ++y)
        for (int x = bx; x < std::min(w, bx + 4); ++x)
          for (int s = 0; s < spp; ++s) {
            uint32_t k = uint32_t((size_t(y) * w + x) * spp + s);
            if (vis.id[k] != kNoTriangle) reconstruct(f, vis, k, face, sc.surfaces[count++]);
          }

  for (size_t si = 0; si < count; ++si) {
    const SurfaceSample& s = sc.surfaces[si];
    if (s.black) continue;
    const Material& m = scene.materials[s.material];
    const SpectralMaterial& sm = f.spectral_material[s.material];
    const rgb ka = m.ka_follows_kd ? s.kd : m.ka;
    sc.radiance[s.sample] = m.emission + (sm.ka.empty() || m.textured() ? scene.ambient * ka : sm.ambient(scene.ambient, f.spectral));
  }

  // The samples that point and directional lights light in batches: shaded at the sample, with
  // a model of batched_lighting.h.
  for (size_t m = 0; m < std::size(sc.batches); ++m) {
    sc.batches[m].model = BatchModel(m);
    sc.batches[m].reset(count);
  }
  for (size_t si = 0; si < count; ++si) {
    const SurfaceSample& s = sc.surfaces[si];
    if (!s.batched) continue;
    sc.batches[size_t(*f.material_batch[s.material])].push(uint32_t(si), s.p, s.n, s.V, s.kd, s.ks,
                                                           f.material_exponent[s.material]);
  }

  size_t rays_traced = 0;
  for (size_t l = 0; l < f.lights.size(); ++l) {
    const ViewLight& light = f.lights[l];
    const bool shadowed = f.tracer && light.casts_shadows;
    const bool exact = uses_exact(f, l);
    const bool batched = batchable(light);
    const int samples = light.sample_count();
    sc.rays.clear();
    sc.ray_owner.clear();
    sc.ray_contribution.clear();
    sc.gouraud.clear();
    if (batched) {
      const LightPoint x = light.point();
      for (SampleBatch& b : sc.batches) {
        if (b.size() == 0) continue;
        light_batch(b, light);
        for (size_t i = 0; i < b.size(); ++i) {
          const rgb c(b.out_r[i], b.out_g[i], b.out_b[i]);
          if (!(c.x > 0.0f || c.y > 0.0f || c.z > 0.0f)) continue;
          const SurfaceSample& s = sc.surfaces[b.owner[i]];
          if (!shadowed) {
            sc.radiance[s.sample] += c;
            continue;
          }
          const LightSample ls{vec3(b.Lx[i], b.Ly[i], b.Lz[i]), b.distance[i], rgb(0.0f)};
          sc.rays.push_back(shadow_ray(f, s, l, x, ls, ShadingMode::phong));
          sc.ray_owner.push_back(s.sample);
          sc.ray_contribution.push_back(c);
          if (sc.rays.size() >= kMaxRayBatch) rays_traced += trace_batch(f, sc);
        }
      }
    }
    for (size_t si = 0; si < count; ++si) {
      const SurfaceSample& s = sc.surfaces[si];
      if (s.black || (batched && s.batched)) continue;
      const ShadingMode mode = f.object_shading[f.geometry->triangle_object[s.triangle]];
      const ivec2 pos = vis.position[s.sample];
      const uint32_t pattern = pattern_hash(pos.x, pos.y, int(l), f.scene->render.seed);
      if (mode == ShadingMode::gouraud) {
        // The vertices' lighting, scaled by the fraction of the light seen from this sample:
        // its samples weighted by the irradiance each gives (one sample: 0 or 1).
        rgb c = gouraud_contribution(f, s, l);
        if (!(c.x > 0.0f || c.y > 0.0f || c.z > 0.0f)) continue;
        if (!shadowed) {
          sc.radiance[s.sample] += c;
          continue;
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
        continue;
      }
      Lobe lobe = Lobe::all;
      if (exact) {  // diffuse in closed form, unoccluded; the specular lobe still sampled
        sc.radiance[s.sample] += exact_diffuse(f, s, l, mode);
        lobe = Lobe::specular;
      }
      for (int k = 0; k < samples; ++k) {
        const LightPoint x = light.point(k, pattern);
        const LightSample ls = light.sample_from(s.p, x);
        rgb c = light_contribution(f, s, l, x, ls, mode, lobe);
        if (!(c.x > 0.0f || c.y > 0.0f || c.z > 0.0f)) continue;
        if (!shadowed) {
          sc.radiance[s.sample] += c;
          continue;
        }
        sc.rays.push_back(shadow_ray(f, s, l, x, ls, mode));
        sc.ray_owner.push_back(s.sample);
        sc.ray_contribution.push_back(c);
      }
      // Memory stays bounded whatever spp x samples: trace what has gathered so far.
      if (sc.rays.size() >= kMaxRayBatch) rays_traced += trace_batch(f, sc);
    }
    rays_traced += trace_batch(f, sc);
    for (const GouraudShare& g : sc.gouraud) sc.radiance[g.sample] += g.lighting * (g.visible / g.total);
  }

  if (scene.fog.mode != Fog::Mode::none)
    for (size_t si = 0; si < count; ++si) {
      const SurfaceSample& s = sc.surfaces[si];
      sc.radiance[s.sample] = scene.fog.apply(sc.radiance[s.sample], glm::length(s.p));
    }

  // Resolve: the box filter, the mean of the pixel's samples.
  const float inv_spp = 1.0f / float(spp);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      rgb sum(0.0f);
      for (int s = 0; s < spp; ++s) sum += sc.radiance[(size_t(y) * w + x) * spp + s];
      float* px = image + (size_t(vis.range.y0 + y) * image_width + size_t(vis.range.x0 + x)) * 3;
      px[0] = sum.x * inv_spp;
      px[1] = sum.y * inv_spp;
      px[2] = sum.z * inv_spp;
    }
  return rays_traced;
}

}  // namespace lumen
