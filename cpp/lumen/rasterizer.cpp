#include "rasterizer.h"

#include <algorithm>
#include <cmath>

#include "memory_use.h"
#include "parallel.h"
#include "simd.h"

namespace lumen {

// Top-left rule for a positively oriented triangle in y-down screen space: an edge a→b is
// inclusive when it is a left edge (going up, dy < 0) or a top edge (horizontal, going right).
// The same edge seen from the neighbouring triangle runs the other way, so exactly one of the
// two owns the samples on it.
static inline int64_t fill_bias(int32_t ax, int32_t ay, int32_t bx, int32_t by) {
  int32_t dx = bx - ax, dy = by - ay;
  bool inclusive = dy < 0 || (dy == 0 && dx > 0);
  return inclusive ? 0 : -1;
}

void RasterSetup::build(const ViewGeometry& g, int width, int height, int threads, int tile_px, bool centred_samples) {
  width_ = width;
  height_ = height;
  centred_samples_ = centred_samples;
  tile_px_ = std::max(1, tile_px);
  tiles_x_ = (width + tile_px_ - 1) / tile_px_;
  tiles_y_ = (height + tile_px_ - 1) / tile_px_;
  // A chunk holds at most 2^16 raster triangles; an input triangle yields at most 7 pieces.
  const size_t per_chunk = (size_t(1) << kChunkBits) / 8;
  snapped_.resize(g.clip.size());
  constexpr size_t kVerticesPerItem = size_t(1) << 14;
  parallel_for((snapped_.size() + kVerticesPerItem - 1) / kVerticesPerItem, threads, [&](size_t i, int) {
    const size_t end = std::min(snapped_.size(), (i + 1) * kVerticesPerItem);
    for (size_t v = i * kVerticesPerItem; v < end; ++v) snapped_[v] = snap(g.clip[v]);
  });
  size_t n = g.triangles.size();
  chunks_.resize((n + per_chunk - 1) / per_chunk);
  parallel_for(chunks_.size(), threads, [&](size_t c, int) {
    setup_chunk(g, c * per_chunk, std::min(n, (c + 1) * per_chunk), chunks_[c]);
  });
}

TileRange RasterSetup::tile(size_t t) const {
  int tx = int(t % size_t(tiles_x_)), ty = int(t / size_t(tiles_x_));
  return {tx * tile_px_, ty * tile_px_, std::min(width_, (tx + 1) * tile_px_),
          std::min(height_, (ty + 1) * tile_px_)};
}

size_t RasterSetup::triangle_count() const {
  size_t n = 0;
  for (const Chunk& c : chunks_) n += c.triangles.size();
  return n;
}

// A triangle seen from behind: the eye (the origin of view space) on the back of its plane,
// n · (0 - p0) < 0 with n = (p1 - p0) × (p2 - p0), by more than 1e-4 rad, so that no rounding
// can take a face seen edge-on, or from the front, for one seen from behind.
static bool faces_away(const ViewGeometry& g, uvec3 t) {
  const vec3 p0 = g.position[t.x], n = glm::cross(g.position[t.y] - p0, g.position[t.z] - p0);
  return glm::dot(n, p0) > 1e-4f * glm::length(n) * glm::length(p0);
}

void RasterSetup::setup_chunk(const ViewGeometry& g, size_t begin, size_t end, Chunk& out) const {
  out.triangles.clear();
  out.clipped.clear();
  out.pending_tile.clear();
  out.pending_id.clear();
  const std::vector<uint8_t>& hides = g.object_hides_back_faces;
  for (size_t t = begin; t < end; ++t) {
    const uvec3 tri = g.triangles[t];
    const uint32_t o = g.triangle_object[t];
    if (o < hides.size() && hides[o] && faces_away(g, tri)) continue;  // back-face culling
    const SnappedVertex s[3] = {snapped_[tri.x], snapped_[tri.y], snapped_[tri.z]};
    const unsigned c0 = s[0].outcode & ~kUnsnapped, c1 = s[1].outcode & ~kUnsnapped, c2 = s[2].outcode & ~kUnsnapped;
    if (c0 & c1 & c2) continue;  // wholly outside one plane
    if ((c0 | c1 | c2) == 0) {   // wholly inside: the common case, no clipping
      static constexpr vec3 kCorners[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
      if (((s[0].outcode | s[1].outcode | s[2].outcode) & kUnsnapped) == 0) emit(s, kCorners, uint32_t(t), false, out);
      continue;
    }
    clip_and_emit(g, tri, uint32_t(t), out);
  }
  // Counting sort of the (tile, triangle) pairs by tile; stable, so each bin keeps submission order.
  out.bin_start.assign(tile_count() + 1, 0u);
  for (uint32_t tile : out.pending_tile) ++out.bin_start[tile + 1];
  for (size_t t = 0; t < tile_count(); ++t) out.bin_start[t + 1] += out.bin_start[t];
  out.binned.resize(out.pending_id.size());
  out.bin_fill.assign(out.bin_start.begin(), out.bin_start.end() - 1);
  for (size_t k = 0; k < out.pending_id.size(); ++k)
    out.binned[out.bin_fill[out.pending_tile[k]]++] = out.pending_id[k];
}

// In double, from the model-space vertices (ViewGeometry::object_sources): at vertices 1e6 away,
// float clip coordinates put the point made on the near plane ~0.05 off, where its w is the near
// distance (0.01). (Cold: out of the set-up's loop, which it slowed by 5% when inlined there.)
[[gnu::cold]] void RasterSetup::clip_and_emit(const ViewGeometry& g, uvec3 vertices, uint32_t triangle,
                                              Chunk& out) const {
  const uint32_t o = g.triangle_object[triangle];
  const ViewGeometry::ObjectSource* from = o < g.object_sources.size() ? &g.object_sources[o] : nullptr;
  ClipVertexD v[3];
  for (int k = 0; k < 3; ++k) {
    const uint32_t i = vertices[k];
    v[k].clip = from ? from->clip_from_model * dvec4(dvec3(from->mesh->positions[i - from->first_vertex]), 1.0)
                     : dvec4(g.clip[i]);
    v[k].bary = dvec3(0.0), v[k].bary[k] = 1.0;
  }
  ClipVertexD poly[kMaxClippedVertices];
  const int m = clip_polygon_homogeneous(v, 3, poly);
  for (int k = 1; k + 1 < m; ++k) {  // a fan over the convex clipped polygon
    const ClipVertexD piece[3] = {poly[0], poly[k], poly[k + 1]};
    emit(piece, vertices, triangle, out);
  }
}

size_t RasterSetup::bytes() const {
  size_t sum = heap_bytes(snapped_, chunks_);
  for (const Chunk& c : chunks_)
    sum += heap_bytes(c.triangles, c.clipped, c.bin_start, c.binned, c.pending_tile, c.pending_id, c.bin_fill);
  return sum;
}

RasterSetup::SnappedVertex RasterSetup::snap(const vec4& c) const {
  SnappedVertex s{0, 0, 0.0f, clip_outcode(c) | kUnsnapped};
  if (!(c.w > 0.0f)) return s;  // (behind the eye: its triangles are clipped first, or dropped)
  s.inv_w = 1.0f / c.w;
  // NDC [-1, 1] → pixels [0, width] x [0, height], row 0 at the top.
  const double sx = (0.5 + 0.5 * double(c.x) * s.inv_w) * width_;
  const double sy = (0.5 - 0.5 * double(c.y) * s.inv_w) * height_;
  if (!std::isfinite(sx) || !std::isfinite(sy)) return s;
  s.x = int32_t(std::lround(sx * kSubpixelScale));
  s.y = int32_t(std::lround(sy * kSubpixelScale));
  s.outcode &= ~kUnsnapped;
  return s;
}

void RasterSetup::emit(const ClipVertexD* v, uvec3 vertices, uint32_t triangle, Chunk& out) const {
  SnappedVertex s[3];
  vec3 bary[3];
  for (int k = 0; k < 3; ++k) {
    // (a vertex of the triangle where it is one, as its unclipped neighbours snap it: no crack)
    s[k] = v[k].source >= 0 ? snapped_[vertices[v[k].source]] : snap(vec4(v[k].clip));
    if (s[k].outcode & kUnsnapped) return;
    bary[k] = vec3(v[k].bary);
  }
  emit(s, bary, triangle, true, out);
}

void RasterSetup::emit(const SnappedVertex* s, const vec3* vertex_bary, uint32_t triangle, bool clipped,
                       Chunk& out) const {
  const int64_t area2 = edge_function(s[0].x, s[0].y, s[1].x, s[1].y, s[2].x, s[2].y);
  if (area2 == 0) return;  // degenerate on the sub-pixel grid: covers no sample
  // Its vertices in positive orientation: 0, 2, 1 where it is seen from behind.
  const int v1 = area2 < 0 ? 2 : 1, v2 = area2 < 0 ? 1 : 2;
  // Pixels whose samples can lie inside: every sample of pixel p is in [p, p + 1).
  const int32_t xl = std::min({s[0].x, s[1].x, s[2].x}), xh = std::max({s[0].x, s[1].x, s[2].x});
  const int32_t yl = std::min({s[0].y, s[1].y, s[2].y}), yh = std::max({s[0].y, s[1].y, s[2].y});
  const int x0 = std::max(0, xl >> kSubpixelBits), y0 = std::max(0, yl >> kSubpixelBits);
  const int x1 = std::min(width_ - 1, xh >> kSubpixelBits), y1 = std::min(height_ - 1, yh >> kSubpixelBits);
  if (x0 > x1 || y0 > y1) return;
  // The pixel centres p + 1/2 whose x (or y) lies within the box, edges included: none, none inside.
  constexpr int32_t kHalf = kSubpixelScale / 2;
  const auto holds_a_centre = [](int32_t lo, int32_t hi) {
    return (hi - kHalf) >> kSubpixelBits >= (lo - kHalf + kSubpixelScale - 1) >> kSubpixelBits;
  };
  if (centred_samples_ && !(holds_a_centre(xl, xh) && holds_a_centre(yl, yh))) return;
  // (written in place, field by field: a copy of one built on the stack waited for the stores of
  // its fields, 4% of the 99k-triangle frame)
  const uint32_t id = uint32_t(out.triangles.size());
  RasterTriangle& r = out.triangles.emplace_back();
  const int order[3] = {0, v1, v2};
  for (int k = 0; k < 3; ++k) r.x[k] = s[order[k]].x, r.y[k] = s[order[k]].y, r.inv_w[k] = s[order[k]].inv_w;
  r.triangle = triangle;
  r.clipped = area2 < 0 ? kSwappedVertices : kNoTriangle;
  if (clipped) {
    r.clipped = uint32_t(out.clipped.size());
    out.clipped.push_back({{vertex_bary[0], vertex_bary[v1], vertex_bary[v2]}});
  }
  // The tiles it touches; tiles of a power of two by shifts, not divisions (which took the set-up
  // of 1M triangles from 15 to 18-19 ms).
  const auto bin = [&](auto tile_of) {
    for (int ty = tile_of(y0); ty <= tile_of(y1); ++ty)
      for (int tx = tile_of(x0); tx <= tile_of(x1); ++tx)
        out.pending_tile.push_back(uint32_t(ty * tiles_x_ + tx)), out.pending_id.push_back(id);
  };
  if ((tile_px_ & (tile_px_ - 1)) == 0) bin([shift = __builtin_ctz(unsigned(tile_px_))](int p) { return p >> shift; });
  else bin([tile = tile_px_](int p) { return p / tile; });
}

// Samples in the machine's doubles (8: one AVX-512 register, a group of kSampleLanes; 4 with
// AVX2, where a fixed group of 8 took small triangles' rasterisation 7% longer).
using SampleDoubles = simd::stdx::native_simd<double>;
static_assert(kSampleLanes % SampleDoubles::size() == 0, "a group of samples is whole registers");
using SampleFloats = simd::stdx::rebind_simd_t<float, SampleDoubles>;
using SampleIds = simd::stdx::rebind_simd_t<uint32_t, SampleDoubles>;

dvec3 screen_barycentrics(const RasterTriangle& t, ivec2 p) {
  const dvec3 e = edge_functions(t, p);
  return e / (e.x + e.y + e.z);
}

void rasterize_tile(const RasterSetup& setup, size_t tile, int spp, uint64_t seed, TileVisibility& vis,
                    vec2 footprint) {
  const TileRange r = setup.tile(tile);
  const int w = r.x1 - r.x0, h = r.y1 - r.y0;
  vis.range = r;
  vis.spp = spp;
  const size_t n = vis.samples();
  // (with kSampleLanes more: the raster loop below reads and writes whole groups of samples)
  vis.id.assign(n + kSampleLanes, kNoTriangle);
  vis.depth.assign(n + kSampleLanes, 0.0f);
  vis.sample_x.resize(n + kSampleLanes);
  vis.sample_y.resize(n + kSampleLanes);
  std::fill_n(vis.sample_x.begin() + n, kSampleLanes, 0.0);
  std::fill_n(vis.sample_y.begin() + n, kSampleLanes, 0.0);
  const bool centred = spp <= 1;  // one sample: the pixel's centre (sample_offset's own rule)
  const bool whole = footprint == vec2(1.0f);
  auto shrunk = [&](ivec2 o) {  // towards the centre
    const vec2 d = (vec2(o) - vec2(kSubpixelScale / 2)) * footprint;
    return ivec2(kSubpixelScale / 2) + ivec2(glm::round(d));
  };
  for (int y = 0; y < h && centred; ++y) {  // (the centre stays where any footprint shrinks to)
    const double py = double((r.y0 + y) * kSubpixelScale + kSubpixelScale / 2);
    double *sx = vis.sample_x.data() + size_t(y) * w, *sy = vis.sample_y.data() + size_t(y) * w;
    for (int x = 0; x < w; ++x) sx[x] = double((r.x0 + x) * kSubpixelScale + kSubpixelScale / 2), sy[x] = py;
  }
  if (!centred) vis.row_offsets.resize(size_t(w) * spp);
  for (int y = 0; y < h && !centred; ++y) {
    sample_offsets_row(r.x0, r.y0 + y, w, spp, seed, vis.row_offsets.data());
    for (int x = 0; x < w; ++x) {
      const size_t first = (size_t(y) * w + x) * spp;
      for (int s = 0; s < spp; ++s) {
        ivec2 o = vis.row_offsets[size_t(x) * spp + s];
        if (!whole) o = shrunk(o);
        vis.sample_x[first + s] = double((r.x0 + x) * kSubpixelScale + o.x);
        vis.sample_y[first + s] = double((r.y0 + y) * kSubpixelScale + o.y);
      }
    }
  }

  const SampleDoubles lane([](auto j) { return double(size_t(j)); });
  setup.for_each_in_tile(tile, [&](uint32_t id, const RasterTriangle& t) {
    // Edge k, opposite vertex k, gives vertex k's (unnormalised) barycentric (rasterizer.h).
    double a[3], b[3], c[3], bias[3];
    edge_coefficients(t, a, b, c);
    for (int k = 0; k < 3; ++k) {
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      bias[k] = double(fill_bias(t.x[i], t.y[i], t.x[j], t.y[j]));
    }
    const double inv_area = 1.0 / double(edge_function(t.x[0], t.y[0], t.x[1], t.y[1], t.x[2], t.y[2]));
    const double iw0 = t.inv_w[0], iw1 = t.inv_w[1], iw2 = t.inv_w[2];
    int bx0 = std::max(r.x0, std::min({t.x[0], t.x[1], t.x[2]}) >> kSubpixelBits) - r.x0;
    int by0 = std::max(r.y0, std::min({t.y[0], t.y[1], t.y[2]}) >> kSubpixelBits) - r.y0;
    int bx1 = std::min(r.x1 - 1, std::max({t.x[0], t.x[1], t.x[2]}) >> kSubpixelBits) - r.x0;
    int by1 = std::min(r.y1 - 1, std::max({t.y[0], t.y[1], t.y[2]}) >> kSubpixelBits) - r.y0;
    // No sample of the box's pixels in the tile can be inside where some edge is negative (with
    // its bias) over the whole rectangle they lie in, at its largest corner. Exact, as the edge
    // functions are: a triangle binned by its box that misses them. (Not asked again of each
    // row: its branch, either way on small triangles, cost more than the rows it saved, 14.1
    // against 11.8 raster threads' ms at 1M triangles.)
    const double xl = double((r.x0 + bx0) * kSubpixelScale), xh = double((r.x0 + bx1 + 1) * kSubpixelScale - 1);
    const double yl = double((r.y0 + by0) * kSubpixelScale), yh = double((r.y0 + by1 + 1) * kSubpixelScale - 1);
    bool misses = false;  // (without a branch: on small triangles each would go either way)
    for (int k = 0; k < 3; ++k)
      misses |= a[k] * (a[k] > 0.0 ? xh : xl) + b[k] * (b[k] > 0.0 ? yh : yl) + c[k] + bias[k] < 0.0;
    if (misses) return;
    // The inside test e_k + bias_k >= 0 as e_k >= -bias_k (exact: integers).
    const double t0 = -bias[0], t1 = -bias[1], t2 = -bias[2];
    uint32_t* ids = vis.id.data();
    float* depths = vis.depth.data();
    const double *sx = vis.sample_x.data(), *sy = vis.sample_y.data();
    for (int y = by0; y <= by1; ++y) {
      // The samples of pixels bx0..bx1 of row y are contiguous: in whole registers (a row of a
      // small triangle is shorter than one), those past the row's end left as they are.
      const size_t k0 = (size_t(y) * w + size_t(bx0)) * spp, k1 = (size_t(y) * w + size_t(bx1) + 1) * spp;
      for (size_t g = k0; g < k1; g += SampleDoubles::size()) {
        const SampleDoubles xs(sx + g, simd::stdx::element_aligned), ys(sy + g, simd::stdx::element_aligned);
        const SampleDoubles e0 = a[0] * xs + b[0] * ys + c[0];
        const SampleDoubles e1 = a[1] * xs + b[1] * ys + c[1];
        const SampleDoubles e2 = a[2] * xs + b[2] * ys + c[2];
        const auto inside = (e0 >= t0) && (e1 >= t1) && (e2 >= t2) && (lane < double(k1 - g));
        const SampleFloats depth = simd::stdx::static_simd_cast<SampleFloats>((e0 * iw0 + e1 * iw1 + e2 * iw2) * inv_area);
        SampleFloats nearest(depths + g, simd::stdx::element_aligned);
        SampleIds nearest_id(ids + g, simd::stdx::element_aligned);
        const auto nearer = simd::stdx::__proposed::static_simd_cast<SampleFloats>(inside) && (depth > nearest);
        simd::stdx::where(nearer, nearest) = depth;
        simd::stdx::where(simd::stdx::__proposed::static_simd_cast<SampleIds>(nearer), nearest_id) = id;
        simd::store(nearest, depths + g), simd::store(nearest_id, ids + g);
      }
    }
  });
}

}  // namespace lumen
