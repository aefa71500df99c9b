#include "surface_reconstruction.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "light_group.h"
#include "ray_offset.h"
#include "scene_loader.h"
#include "shading.h"
#include "simd.h"

namespace lumen {


void material_colours(const Material& m, vec2 uv, float footprint, rgb& kd, rgb& ks) {
  kd = m.kd_texture ? m.kd_texture->sample(uv, footprint * float(std::max(m.kd_texture->levels[0].width,
                                                                           m.kd_texture->levels[0].height)))
                    : m.kd;
  ks = m.ks_texture ? m.ks_texture->sample(uv, footprint * float(std::max(m.ks_texture->levels[0].width,
                                                                           m.ks_texture->levels[0].height)))
                    : m.ks;
}

vec3 shadow_ray_start(const ViewGeometry& g, const SurfaceSample& s) {
  const uvec3 t = g.triangles[s.triangle];
  const vec3 pv[3] = {g.position[t.x], g.position[t.y], g.position[t.z]};
  vec3 nv[3] = {g.normal[t.x], g.normal[t.y], g.normal[t.z]};
  for (vec3& n : nv)
    if (glm::dot(n, s.ng) < 0.0f) n = -n;  // the side the eye sees, as in reconstruct()
  return terminator_safe_point(s.p, pv, nv, s.b);
}

// Perspective-correct barycentrics in the original triangle of raster triangle `id` at the
// fixed-point screen position p (p may lie outside it: the plane's affine extension).
static vec3 surface_barycentrics(const FrameShading& f, uint32_t id, ivec2 p) {
  const RasterTriangle& rt = f.raster->triangle(id);
  // Screen-space barycentrics → perspective-correct ones: weight by 1/w and renormalise.
  // (The edge functions' common factor, the triangle's area, cancels in the normalisation.)
  dvec3 e = edge_functions(rt, p);
  dvec3 bw(e.x * rt.inv_w[0], e.y * rt.inv_w[1], e.z * rt.inv_w[2]);
  return f.raster->original_barycentrics(rt, id, vec3(bw * (1.0 / (bw.x + bw.y + bw.z))));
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
  bool batched;   // shaded at the sample with a model of batched_lighting.h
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

// Fills r, the face's record for the SIMD path.
static void face_record(const FrameShading& f, const FaceData& face, FaceRecord& r) {
  const Material& m = f.scene->materials[face.material];
  const RasterTriangle& rt = f.raster->triangle(face.id);
  edge_coefficients(rt, r.a, r.b, r.c);
  const vec3 p[3] = {face.p0, face.p1, face.p2}, n[3] = {face.n0, face.n1, face.n2};
  for (int k = 0; k < 3; ++k) {
    r.inv_w[k] = rt.inv_w[k];
    for (int c = 0; c < 3; ++c) r.p[3 * k + c] = p[k][c], r.n[3 * k + c] = n[k][c];
    r.ng[k] = face.ng[k], r.kd[k] = m.kd[k], r.ks[k] = m.ks[k], r.base[k] = f.material_base[face.material][k];
  }
  r.order = rt.clipped == kNoTriangle ? VertexOrder::same : rt.clipped == kSwappedVertices ? VertexOrder::swapped : VertexOrder::piece;
  for (int k = 0; k < 9; ++k)
    r.piece[k] = r.order == VertexOrder::piece ? f.raster->piece(rt, face.id).b[k / 3][k % 3] : 0.0f;
  r.model = int32_t(*f.material_batch[face.material]);
  r.exponent = f.material_exponent[face.material];
  r.integer_n = integer_exponent(r.exponent);
  r.two_sided = face.two_sided;
  r.triangle = face.triangle;
  r.material = face.material;
  r.object = face.object;
  r.past_ball = 0;
  if (f.hull_face && f.hull_face[face.triangle]) {
    const OwnBall& ball = f.own_balls[face.object];
    const FacePlane plane = view_face_plane(f.own_ball_objects[face.object], face.triangle);
    r.past_ball = 1;
    r.ball[0] = ball.cx, r.ball[1] = ball.cy, r.ball[2] = ball.cz, r.ball[3] = ball.radius;
    r.reach2 = ball.reach2, r.clearance = ball.clearance;
    r.plane[0] = plane.nx, r.plane[1] = plane.ny, r.plane[2] = plane.nz, r.plane[3] = plane.offset;
  }
}

// The surface at visible sample s of `face` (loaded for vis.id[s]), one sample at a time.
static void reconstruct(const FrameShading& f, const TileVisibility& vis, uint32_t s, const FaceData& face,
                        SurfaceSample& out) {
  const ViewGeometry& g = *f.geometry;
  const vec3 b = surface_barycentrics(f, face.id, vis.position(s));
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
    const ivec2 pos = vis.position(s);
    vec2 uv = uv_at(b);
    vec2 dx = uv_at(surface_barycentrics(f, face.id, pos + ivec2(kSubpixelScale, 0))) - uv;
    vec2 dy = uv_at(surface_barycentrics(f, face.id, pos + ivec2(0, kSubpixelScale))) - uv;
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

// reconstruct() for a group of samples of one untextured, Phong-shaded face of a batched model
// (with a geometric normal: not a sliver), operation for operation, in SIMD lanes (simd.h).
template <class F>
struct ReconstructedGroup {
  simd::uint32s_for<F> sample;
  F b0, b1, b2, p0, p1, p2, v0, v1, v2, n0, n1, n2, g0, g1, g2;
  F l0, l1, l2;  // shadow_ray_start(), if asked for
  typename F::mask_type kept;  // not on the back of a one-sided face
};

// The group of the face's samples sample_of[i, i + lanes) (the lanes past them repeat its first).
// Order: how the raster triangle's vertices map to the face's; Shadows: whether to find
// shadow_ray_start().
template <class floats, VertexOrder Order, bool Shadows>
LUMEN_KERNEL static ReconstructedGroup<floats> reconstruct_group(const FaceRecord& F, const uint32_t* sample_of,
                                                                 size_t lanes, const TileVisibility& vis) {
  using namespace simd;
  using doubles = doubles_for<floats>;
  using uint32s = uint32s_for<floats>;
  using mask = typename floats::mask_type;
  ReconstructedGroup<floats> r;
  const uint32s k([&](auto j) { return sample_of[size_t(j) < lanes ? size_t(j) : 0]; });
  r.sample = k;
  doubles x, y;
  // At one sample a pixel, the pixels' centres, from the samples' row and column in the tile, not
  // fetched. Exact in float: a frame's tile is kFrameTilePx (64) wide or less, so (index + 1/2) /
  // width lies 1/128 or more from an integer, which the rounding of a product of floats below
  // 2^12 does not cross; the positions are integers below 2^24.
  static_assert(kFrameTilePx <= 64 && kTileSamples <= 4096, "a tile's rows and columns are exact in float");
  static_assert(kMaxImageSide * kSubpixelScale < (1 << 24), "a pixel centre's fixed-point position is exact in float");
  if (vis.spp == 1) {
    const floats index = stdx::static_simd_cast<floats>(k), width = float(vis.width());
    const floats row = stdx::floor((index + 0.5f) * (1.0f / width)), column = index - row * width;
    constexpr float kScale = float(kSubpixelScale), kCentre = float(kSubpixelScale / 2);
    x = stdx::static_simd_cast<doubles>((column + float(vis.range.x0)) * kScale + kCentre);
    y = stdx::static_simd_cast<doubles>((row + float(vis.range.y0)) * kScale + kCentre);
  } else {
    const double *sx = vis.sample_x.data(), *sy = vis.sample_y.data();
    x = doubles([&](auto j) { return sx[k[j]]; }), y = doubles([&](auto j) { return sy[k[j]]; });
  }
  // surface_barycentrics()
  const doubles w0 = (F.a[0] * x + F.b[0] * y + F.c[0]) * F.inv_w[0];
  const doubles w1 = (F.a[1] * x + F.b[1] * y + F.c[1]) * F.inv_w[1];
  const doubles w2 = (F.a[2] * x + F.b[2] * y + F.c[2]) * F.inv_w[2];
  const doubles inv = 1.0 / (w0 + w1 + w2);
  const floats s0 = stdx::static_simd_cast<floats>(w0 * inv), s1 = stdx::static_simd_cast<floats>(w1 * inv),
               s2 = stdx::static_simd_cast<floats>(w2 * inv);
  // RasterSetup::original_barycentrics(); in a clipped piece, Σ s_i (barycentrics of piece
  // vertex i in the triangle)
  constexpr bool swapped = Order == VertexOrder::swapped;
  floats b0 = s0, b1 = swapped ? s2 : s1, b2 = swapped ? s1 : s2;
  if (Order == VertexOrder::piece) {
    b0 = s0 * F.piece[0] + s1 * F.piece[3] + s2 * F.piece[6];
    b1 = s0 * F.piece[1] + s1 * F.piece[4] + s2 * F.piece[7];
    b2 = s0 * F.piece[2] + s1 * F.piece[5] + s2 * F.piece[8];
  }
  r.b0 = b0, r.b1 = b1, r.b2 = b2;
  // p, V = normalize(-p) (glm: v · 1/sqrt(v·v))
  const floats p0 = b0 * F.p[0] + b1 * F.p[3] + b2 * F.p[6];
  const floats p1 = b0 * F.p[1] + b1 * F.p[4] + b2 * F.p[7];
  const floats p2 = b0 * F.p[2] + b1 * F.p[5] + b2 * F.p[8];
  r.p0 = p0, r.p1 = p1, r.p2 = p2;
  const floats q0 = -p0, q1 = -p1, q2 = -p2;
  const floats inv_v = 1.0f / stdx::sqrt(q0 * q0 + q1 * q1 + q2 * q2);
  r.v0 = q0 * inv_v, r.v1 = q1 * inv_v, r.v2 = q2 * inv_v;
  const mask front = F.ng[0] * r.v0 + F.ng[1] * r.v1 + F.ng[2] * r.v2 >= 0.0f;
  r.kept = front || mask(F.two_sided != 0);
  // n = normalize(Σ b_i n_i), or the geometric normal where that vanishes
  const floats m0 = b0 * F.n[0] + b1 * F.n[3] + b2 * F.n[6];
  const floats m1 = b0 * F.n[1] + b1 * F.n[4] + b2 * F.n[7];
  const floats m2 = b0 * F.n[2] + b1 * F.n[5] + b2 * F.n[8];
  const floats len = stdx::sqrt(m0 * m0 + m1 * m1 + m2 * m2);
  const mask smooth = len > 1e-12f;
  const floats inv_len = 1.0f / len;
  floats n0 = select(smooth, m0 * inv_len, F.ng[0]), n1 = select(smooth, m1 * inv_len, F.ng[1]),
         n2 = select(smooth, m2 * inv_len, F.ng[2]);
  // both normals on the eye's side
  const floats g0 = select(front, F.ng[0], -F.ng[0]), g1 = select(front, F.ng[1], -F.ng[1]),
               g2 = select(front, F.ng[2], -F.ng[2]);
  const mask flip = n0 * g0 + n1 * g1 + n2 * g2 < 0.0f;
  r.n0 = select(flip, -n0, n0), r.n1 = select(flip, -n1, n1), r.n2 = select(flip, -n2, n2);
  r.g0 = g0, r.g1 = g1, r.g2 = g2;
  if (Shadows) {  // shadow_ray_start(): terminator_safe_point() with the vertex normals on the eye's side
    const floats b[3] = {b0, b1, b2};
    floats l0 = p0, l1 = p1, l2 = p2;
    for (int v = 0; v < 3; ++v) {
      const float* N = F.n + 3 * v;
      const float* P = F.p + 3 * v;
      const mask away = N[0] * g0 + N[1] * g1 + N[2] * g2 < 0.0f;
      const floats u0 = select(away, -N[0], N[0]), u1 = select(away, -N[1], N[1]), u2 = select(away, -N[2], N[2]);
      const floats d = (p0 - P[0]) * u0 + (p1 - P[1]) * u1 + (p2 - P[2]) * u2;
      const floats lift_by = b[v] * d;
      const mask lift = d < 0.0f;
      l0 = select(lift, l0 - lift_by * u0, l0), l1 = select(lift, l1 - lift_by * u1, l1),
      l2 = select(lift, l2 - lift_by * u2, l2);
    }
    r.l0 = l0, r.l1 = l1, r.l2 = l2;
  }
  return r;
}

// The face's samples reconstructed into the batch `out` (each starting with the face's emission
// and ambient), with keep[i] whether sample i is kept. Returns whether every sample is.
template <class floats, VertexOrder Order, bool Shadows>
static bool reconstruct_face(const FaceRecord& F, const uint32_t* sample_of, size_t count,
                             const TileVisibility& vis, SampleBatch& out, uint32_t* keep) {
  using namespace simd;
  using int32s = int32s_for<floats>;
  using uint32s = uint32s_for<floats>;
  constexpr size_t kWidth = floats::size();
  bool all = true;
  const size_t first = out.extend(count);
  for (size_t i = 0; i < count; i += kWidth) {
    const size_t lanes = std::min(kWidth, count - i), at = first + i;
    // (the lanes past the face's samples are written, never read)
    const ReconstructedGroup<floats> r = reconstruct_group<floats, Order, Shadows>(F, sample_of + i, lanes, vis);
    store(stdx::static_simd_cast<uint32s>(select(r.kept, 1.0f, 0.0f)), keep + at);
    all = all && stdx::all_of(r.kept || !first_lanes<floats>(lanes));
    if (Shadows) store(r.l0, &out.start_x[at]), store(r.l1, &out.start_y[at]), store(r.l2, &out.start_z[at]);
    store(r.b0, &out.bx[at]), store(r.b1, &out.by[at]), store(r.b2, &out.bz[at]);
    store(r.p0, &out.px[at]), store(r.p1, &out.py[at]), store(r.p2, &out.pz[at]);
    store(r.v0, &out.vx[at]), store(r.v1, &out.vy[at]), store(r.v2, &out.vz[at]);
    store(r.n0, &out.nx[at]), store(r.n1, &out.ny[at]), store(r.n2, &out.nz[at]);
    store(r.g0, &out.gx[at]), store(r.g1, &out.gy[at]), store(r.g2, &out.gz[at]);
    // (the face's own values, the same at every sample)
    const auto same = [&](float v, std::vector<float>& to) { store(floats(v), &to[at]); };
    if (Shadows) {
      store(uint32s(F.past_ball ? F.object : SampleBatch::kNoOwnBall), &out.own_ball[at]);
      same(F.plane[0], out.plane_nx), same(F.plane[1], out.plane_ny), same(F.plane[2], out.plane_nz);
      same(F.plane[3], out.plane_offset);
    }
    same(F.kd[0], out.kd_r), same(F.kd[1], out.kd_g), same(F.kd[2], out.kd_b);
    same(F.ks[0], out.ks_r), same(F.ks[1], out.ks_g), same(F.ks[2], out.ks_b);
    same(F.base[0], out.rad_r), same(F.base[1], out.rad_g), same(F.base[2], out.rad_b);
    same(F.exponent, out.n);
    store(int32s(F.integer_n), &out.integer_n[at]);
    store(r.sample, &out.sample[at]), store(uint32s(F.triangle), &out.triangle[at]);
    store(uint32s(F.material), &out.material[at]);
  }
  return all;
}

void LightsInReconstruction::reset(size_t capacity) {
  count = 0;
  capacity += simd::kMaxWidth;
  rays.reserve(capacity);
  if (sample.size() >= capacity) return;
  for (auto* v : {&seen_r, &seen_g, &seen_b, &hidden_r, &hidden_g, &hidden_b}) v->resize(capacity);
  sample.resize(capacity);
}

// The face's samples, a whole number of groups, reconstructed and lit at once by every light of
// `lit` (in the scene's order) as light_groups() lights a batch, from the face's emission and
// ambient: their radiance into radiance[sample] (black on the back of a one-sided face), or with
// Shadowed (lit.shadowed >= 0) into `lit`, seen and hidden, with their rays.
template <class floats, VertexOrder Order, BatchModel Model, bool Shadowed>
static void shade_face(const FaceRecord& F, const uint32_t* sample_of, size_t count, const TileVisibility& vis,
                       LightsInReconstruction& lit, rgb* radiance) {
  using namespace simd;
  constexpr size_t kWidth = floats::size();
  // lobe^n, n the face's exponent (power.h): in double where n is an integer, else std::pow
  const auto power = [&](const floats& lobe) LUMEN_KERNEL_LAMBDA {
    if (F.integer_n >= 0) return uniform_power(lobe, F.integer_n);
    return floats([&](auto j) { return lumen::power(lobe[j], F.exponent); });
  };
  const size_t lights = lit.lights.size(), shadowed = Shadowed ? size_t(lit.shadowed) : lights;
  for (size_t i = 0; i < count; i += kWidth) {
    const ReconstructedGroup<floats> r = reconstruct_group<floats, Order, Shadowed>(F, sample_of + i, kWidth, vis);
    const GroupSurface<floats> s{r.p0, r.p1, r.p2, r.n0, r.n1, r.n2, r.v0, r.v1, r.v2,
                                 floats(F.kd[0]), floats(F.kd[1]), floats(F.kd[2]),
                                 floats(F.ks[0]), floats(F.ks[1]), floats(F.ks[2])};
    floats red(F.base[0]), green(F.base[1]), blue(F.base[2]);  // (seen)
    floats hidden_red, hidden_green, hidden_blue;
    GroupRay<floats> ray;
    for (size_t l = 0; l < lights; ++l) {
      const FlatLight& light = lit.lights[l];
      const GroupLight<floats> g = light.point ? light_group<Model, true>(s, light, power)
                                               : light_group<Model, false>(s, light, power);
      const auto reflected = reflects(g);
      const floats add_r = select(reflected, g.r, 0.0f), add_g = select(reflected, g.g, 0.0f),
                   add_b = select(reflected, g.b, 0.0f);
      if (Shadowed && l == shadowed) {  // (hidden, it adds 0, as the batches add it)
        hidden_red = red + 0.0f, hidden_green = green + 0.0f, hidden_blue = blue + 0.0f;
        ray = shadow_ray_group(r.l0, r.l1, r.l2, r.g0, r.g1, r.g2, g, reflected && r.kept, lit.shadow_position,
                               lit.shadow_directional);
      } else if (Shadowed && l > shadowed) {
        hidden_red += add_r, hidden_green += add_g, hidden_blue += add_b;
      }
      red += add_r, green += add_g, blue += add_b;
    }
    if (Shadowed) {
      const size_t at = lit.count;
      lit.count += kWidth;
      store(select(r.kept, red, 0.0f), &lit.seen_r[at]), store(select(r.kept, green, 0.0f), &lit.seen_g[at]);
      store(select(r.kept, blue, 0.0f), &lit.seen_b[at]);
      store(select(r.kept, hidden_red, 0.0f), &lit.hidden_r[at]);
      store(select(r.kept, hidden_green, 0.0f), &lit.hidden_g[at]);
      store(select(r.kept, hidden_blue, 0.0f), &lit.hidden_b[at]);
      store(r.sample, &lit.sample[at]);
      store(ray.ox, lit.rays.ox(at)), store(ray.oy, lit.rays.oy(at)), store(ray.oz, lit.rays.oz(at));
      store(ray.dx, lit.rays.dx(at)), store(ray.dy, lit.rays.dy(at)), store(ray.dz, lit.rays.dz(at));
      store(ray.tfar, lit.rays.tfar(at));
      const floats tnear =
          F.past_ball ? tnear_past_own_ball(ray.ox, ray.oy, ray.oz, ray.dx, ray.dy, ray.dz, ray.tfar,
                                            floats(F.plane[0]), floats(F.plane[1]), floats(F.plane[2]),
                                            floats(F.plane[3]), floats(F.ball[0]), floats(F.ball[1]),
                                            floats(F.ball[2]), floats(F.ball[3]), floats(F.reach2),
                                            floats(F.clearance), ray.tfar >= 0.0f)
                      : floats(0.0f);
      store(tnear, lit.rays.tnear(at));
      continue;
    }
    // (through memory: faster than taking the lanes from the registers one by one)
    alignas(64) float R[kWidth], G[kWidth], B[kWidth];
    alignas(64) uint32_t K[kWidth];
    store(select(r.kept, red, 0.0f), R), store(select(r.kept, green, 0.0f), G);
    store(select(r.kept, blue, 0.0f), B), store(r.sample, K);
    for (size_t j = 0; j < kWidth; ++j) {
      float* to = &radiance[K[j]].x;
      to[0] = R[j], to[1] = G[j], to[2] = B[j];
    }
  }
}

// If the n samples ids[0, n) all have the id `id`, writes their indices k0, k0 + 1, ... to `out`
// and returns true. N: n when known at compile time (a block's row of 4 pixels at 1 spp), so that
// the comparisons and the writes are one SIMD instruction each.
template <uint32_t N = 0>
static bool on_one_triangle(const uint32_t* ids, uint32_t n, uint32_t id, uint32_t k0, uint32_t* out) {
  const uint32_t len = N ? N : n;
  bool same = true;
  for (uint32_t j = 0; j < len; ++j) same &= ids[j] == id;
  if (!same) return false;
  for (uint32_t j = 0; j < len; ++j) out[j] = k0 + j;
  return true;
}

// The tile's visible samples in 4x4-pixel blocks (so that the shadow rays of neighbouring
// samples stay together), into sc.visible, as runs of samples on one triangle (sc.run_id,
// sc.run_begin); returns the number of runs. A block's row of 4·spp samples at once where all
// are on one triangle or none (most rows on triangles larger than a pixel), else sample
// by sample without a branch (on triangles of a pixel or two, where a branch would be
// mispredicted at every other sample). A run goes on across samples that no triangle covers.
static uint32_t find_runs(const TileVisibility& vis, ReconstructionScratch& sc) {
  const int w = vis.width(), h = vis.range.y1 - vis.range.y0, spp = vis.spp;
  const size_t max_samples = vis.samples();
  if (sc.visible.size() < max_samples) sc.visible.resize(max_samples);
  if (sc.run_id.size() < max_samples + 1) sc.run_id.resize(max_samples + 1), sc.run_begin.resize(max_samples + 1);
  uint32_t *visible = sc.visible.data(), *run_id = sc.run_id.data(), *run_begin = sc.run_begin.data();
  const uint32_t* ids = vis.id.data();
  uint32_t visible_count = 0, run_count = 0, last = kNoTriangle;
  for (int by = 0; by < h; by += 4)
    for (int bx = 0; bx < w; bx += 4)
      for (int y = by; y < std::min(h, by + 4); ++y) {
        const uint32_t k0 = uint32_t((size_t(y) * w + bx) * spp);
        const uint32_t len = uint32_t((std::min(w, bx + 4) - bx) * spp);
        const uint32_t first = ids[k0];
        if (len == 4 ? on_one_triangle<4>(ids + k0, len, first, k0, visible + visible_count)
                     : on_one_triangle(ids + k0, len, first, k0, visible + visible_count)) {
          if (first == kNoTriangle) continue;  // (the background)
          run_id[run_count] = first, run_begin[run_count] = visible_count;  // kept if it starts a run
          run_count += first != last;
          last = first;
          visible_count += len;
          continue;
        }
        for (uint32_t k = k0; k < k0 + len; ++k) {
          const uint32_t id = ids[k];
          const bool seen = id != kNoTriangle, starts = seen & (id != last);
          run_id[run_count] = id, run_begin[run_count] = visible_count;  // kept if it starts a run
          run_count += starts;
          last = starts ? id : last;
          visible[visible_count] = k;
          visible_count += seen;
        }
      }
  run_begin[run_count] = visible_count;
  return run_count;
}

// Whether the faces a frame's runs read (their raster triangles, indices, objects and vertices:
// ~64 bytes a triangle) outgrow the caches: then they are fetched a few runs ahead. That took the
// 1M-triangle frame from 35.2 to 32.8 ms, but the 99k-triangle one, whose 6 MB of faces stay in
// the last-level cache (32 MB here), from 9.27 to 9.67 ms. (sysconf's size of that cache is not
// to be trusted under a hypervisor: it said 384 MB here.)
static bool faces_outgrow_the_caches(const ViewGeometry& g) { return g.triangles.size() > (size_t(1) << 18); }

// to[0, n) = from[0, n), in SIMD groups, the last one masked: most runs are a few samples long,
// and std::copy_n's call to memmove took 2% of the 11k-triangle frame.
static void copy_indices(const uint32_t* from, uint32_t n, uint32_t* to) {
  using namespace simd;
  uint32_t i = 0;
  for (; i + kWidth <= n; i += kWidth) store(uint32s(from + i, stdx::element_aligned), to + i);
  if (i == n) return;
  const auto tail = uint32s([](auto j) { return uint32_t(size_t(j)); }) < n - i;
  uint32s v;
  stdx::where(tail, v).copy_from(from + i, stdx::element_aligned);
  stdx::where(tail, v).copy_to(to + i, stdx::element_aligned);
}

void reconstruct_tile(const FrameShading& f, const TileVisibility& vis, ReconstructionScratch& sc,
                      SampleBatch (&batches)[3], std::vector<SurfaceSample>& surfaces, size_t& count,
                      bool shadows, LightsInReconstruction* lit, rgb* radiance) {
  const size_t max_samples = vis.samples();
  if (surfaces.size() < max_samples) surfaces.resize(max_samples);
  count = 0;
  sc.faces.clear();
  for (size_t m = 0; m < 3; ++m) {
    batches[m].model = BatchModel(m);
    batches[m].reset(max_samples);
  }
  // 1. The visible samples, in runs on one triangle.
  const uint32_t run_count = find_runs(vis, sc);
  const uint32_t *visible = sc.visible.data(), *run_id = sc.run_id.data(), *run_begin = sc.run_begin.data();

  // 2. Run by run, its face: loaded once while it stays among the faces met lately (a tile's
  // samples come back to the same few faces, block after block), with whether its samples take
  // the SIMD path and with which record. Small triangles make many runs, each on a face far
  // from the last one in memory: the faces a few runs ahead are fetched meanwhile.
  struct Recent {
    uint32_t id = kNoTriangle;
    int32_t record = -1;
  };
  // (1024, not 64: a 64-px tile holds hundreds of faces, and with 64 entries 26% of the bench's
  // 99k-triangle faces were loaded, and recorded, again; 11k frame x0.98)
  Recent recent[1024];
  sc.runs.resize(run_count);
  size_t simd_runs = 0;
  const ViewGeometry& g = *f.geometry;
  const bool fetch_ahead = faces_outgrow_the_caches(g);
  FaceData face;
  for (uint32_t i = 0; i < run_count; ++i) {
    if (fetch_ahead) {
      if (i + 24 < run_count) __builtin_prefetch(&f.raster->triangle(run_id[i + 24]));
      if (i + 12 < run_count) {
        const uint32_t t = f.raster->triangle(run_id[i + 12]).triangle;
        __builtin_prefetch(&g.triangles[t]);
        __builtin_prefetch(&g.triangle_object[t]);
      }
      if (i + 6 < run_count) {
        const uvec3 t = g.triangles[f.raster->triangle(run_id[i + 6]).triangle];
        for (int v = 0; v < 3; ++v) __builtin_prefetch(&g.position[t[v]]), __builtin_prefetch(&g.normal[t[v]]);
      }
    }
    const uint32_t id = run_id[i], begin = run_begin[i], end = run_begin[i + 1];
    Recent& r = recent[id % std::size(recent)];
    if (r.id != id) {
      load_face(f, id, face);
      r = Recent{id, -1};
      if (face.batched && !face.textured && face.has_normal) {
        r.record = int32_t(sc.faces.size());
        face_record(f, face, sc.faces.emplace_back());  // (in place: a record is 272 bytes)
      }
    }
    if (r.record >= 0) {
      sc.runs[simd_runs++] = {uint32_t(r.record), begin, end - begin};
      continue;
    }
    if (face.id != id) load_face(f, id, face);
    for (uint32_t j = begin; j < end; ++j) {
      SurfaceSample& out = surfaces[count];
      reconstruct(f, vis, visible[j], face, out);
      if (out.batched)
        batches[size_t(*f.material_batch[out.material])].push(
            out, f.material_exponent[out.material], shadows ? shadow_ray_start(g, out) : out.p,
            f.material_base[out.material]);
      else
        ++count;
    }
  }

  // 3. The SIMD path, face by face: its samples sorted by face (a counting sort, stable, of the
  // runs).
  const size_t records = sc.faces.size();
  sc.face_start.assign(records + 1, 0);
  sc.runs.resize(simd_runs);
  for (const auto& run : sc.runs) sc.face_start[run.record + 1] += run.count;
  for (size_t r = 0; r < records; ++r) sc.face_start[r + 1] += sc.face_start[r];
  sc.by_face.resize(sc.face_start[records]);
  sc.fill.assign(sc.face_start.begin(), sc.face_start.end() - 1);
  for (const auto& run : sc.runs) {
    copy_indices(visible + run.begin, run.count, sc.by_face.data() + sc.fill[run.record]);
    sc.fill[run.record] += run.count;
  }
  for (size_t m = 0; m < 3; ++m) {
    sc.keep[m].resize(max_samples + simd::kMaxWidth);  // (whole groups)
    std::fill(sc.keep[m].begin(), sc.keep[m].begin() + batches[m].size(), 1u);
  }
  size_t first[3];
  bool all[3] = {true, true, true};  // every sample of the SIMD path kept, per model
  for (size_t m = 0; m < 3; ++m) first[m] = batches[m].size();
  for (size_t r = 0; r < records; ++r) {
    const FaceRecord& F = sc.faces[r];
    SampleBatch& b = batches[F.model];
    uint32_t* keep = sc.keep[F.model].data();
    const uint32_t* samples = sc.by_face.data() + sc.face_start[r];
    size_t n = sc.face_start[r + 1] - sc.face_start[r];
    // (a face of a few samples, as most are where triangles are a pixel or two, in a group of 4
    // or 8)
    auto face = [&](auto order) {
      constexpr VertexOrder o = decltype(order)::value;
      using wide = simd::floats;
      using middle = simd::floats_of<8>;
      using narrow = simd::floats_of<4>;
      // With `lit`, the face's whole groups are lit as they are reconstructed; the rest of its
      // samples join the batch (where the samples of several faces fill a group's lanes).
      const size_t whole = lit ? n / simd::kWidth * simd::kWidth : 0;
      if (whole > 0) {
        auto shade = [&](auto model) {
          constexpr BatchModel M = decltype(model)::value;
          if (lit->shadowed >= 0) shade_face<wide, o, M, true>(F, samples, whole, vis, *lit, radiance);
          else shade_face<wide, o, M, false>(F, samples, whole, vis, *lit, radiance);
        };
        using M = BatchModel;
        if (F.model == int32_t(M::lambert)) shade(std::integral_constant<M, M::lambert>());
        else if (F.model == int32_t(M::phong)) shade(std::integral_constant<M, M::phong>());
        else shade(std::integral_constant<M, M::blinn_phong>());
        if (whole == n) return true;
        samples += whole, n -= whole;
      }
      // (a group partly filled costs less than two narrower ones: 99k cells' reconstruction
      // ~15% less than in groups of 4 beyond 16)
      if (n > 8)
        return shadows ? reconstruct_face<wide, o, true>(F, samples, n, vis, b, keep)
                       : reconstruct_face<wide, o, false>(F, samples, n, vis, b, keep);
      if (n > 4)
        return shadows ? reconstruct_face<middle, o, true>(F, samples, n, vis, b, keep)
                       : reconstruct_face<middle, o, false>(F, samples, n, vis, b, keep);
      return shadows ? reconstruct_face<narrow, o, true>(F, samples, n, vis, b, keep)
                     : reconstruct_face<narrow, o, false>(F, samples, n, vis, b, keep);
    };
    using Order = VertexOrder;
    if (F.order == Order::same) all[F.model] &= face(std::integral_constant<Order, Order::same>());
    else if (F.order == Order::swapped) all[F.model] &= face(std::integral_constant<Order, Order::swapped>());
    else all[F.model] &= face(std::integral_constant<Order, Order::piece>());
  }
  // Its samples on the back of one-sided surfaces (black, unlit) move to the others.
  for (size_t m = 0; m < 3; ++m) {
    if (all[m]) continue;
    SampleBatch& b = batches[m];
    const uint32_t* keep = sc.keep[m].data();
    for (size_t i = first[m]; i < b.size(); ++i) {
      if (keep[i]) continue;
      surfaces[count] = b.surface(i);
      surfaces[count].black = true;
      surfaces[count++].batched = false;
    }
    b.keep_only(keep);
  }
}

}  // namespace lumen
