// Triangle set-up, binning and rasterisation into a visibility buffer.
//
// Set-up: the back faces of the objects that hide them (vertex_stage.h) are dropped; each other
// triangle is clipped in homogeneous space (clipping.h), divided by w, and snapped
// to a fixed-point grid of 1/256 pixel (sub-pixel precision, exact edge functions in 64-bit
// integers). Degenerate triangles (zero area on that grid) produce nothing.
// Binning: the screen is cut into square tiles (frame_tile_px(); smaller ones for the error
// budget's small passes); each triangle is listed in the tiles its bounding box touches, in
// submission order, so a tile can be rasterised on its own.
// Rasterisation: edge functions E_ab(p) = (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x) with the
// top-left fill rule (a sample on an edge shared by two triangles belongs to exactly one), and a
// depth test on 1/w (affine in screen space; larger is nearer; ties keep the earlier triangle).
// The result per sample is the nearest triangle's id: a visibility buffer, shaded later, once.
#pragma once
#include <cstdint>
#include <vector>

#include "clipping.h"
#include "sample_pattern.h"
#include "vertex_stage.h"

namespace lumen {

inline constexpr int kTileSize = 32;  // pixels (a set-up's tiles unless it is told otherwise)
// The most samples a frame's tile holds: its pixels' samples with their visibility and shading
// (~200 B a sample) stay in the L2 cache (1 MB a core here). So the tiles shrink as the pixels
// take more samples (scenes/cornell.json at 256², 64 spp: 124 → 73 ms in tiles of 8 px).
inline constexpr int kTileSamples = 4096;
// A frame's largest tiles, 64 px: 4096 samples at one sample a pixel. (Against 32 px, a quarter
// as many tiles, and as many fewer tiles for each large triangle to be set up in: the 11k-triangle
// bench frame's raster 2.32 → 2.15 threads' ms.)
inline constexpr int kFrameTilePx = 64;
// kFrameTilePx, halved down to 4 px while a tile would hold more than kTileSamples samples.
inline int frame_tile_px(int spp) {
  int t = kFrameTilePx;
  while (t > 4 && t * t * spp > kTileSamples) t /= 2;
  return t;
}
inline constexpr size_t kSampleLanes = 8;  // the most samples the raster loop takes at once (8 doubles: an AVX-512 register)
inline constexpr uint32_t kNoTriangle = 0xffffffffu;
inline constexpr uint32_t kSwappedVertices = 0xfffffffeu;  // RasterTriangle::clipped, below

struct RasterTriangle {
  int32_t x[3], y[3];  // fixed-point screen position (x right, y down), positive orientation
  float inv_w[3];      // 1/w of each vertex, for depth and perspective-correct interpolation
  uint32_t triangle;   // index into ViewGeometry::triangles
  // Its vertices in the original triangle: kNoTriangle, the original's 0, 1, 2; kSwappedVertices,
  // its 0, 2, 1 (a triangle of negative orientation on screen, as a mesh's front faces are when
  // wound counter-clockwise); else it is a clipped piece, and this the index of its vertices'
  // barycentrics (RasterSetup::piece).
  uint32_t clipped;
};

// For a clipped piece: each of its vertices' barycentric coordinates in the original triangle.
struct PieceBarycentrics {
  vec3 b[3];
};

struct TileRange {
  int x0, y0, x1, y1;  // pixels [x0, x1) x [y0, y1)
};

class RasterSetup {
 public:
  // Clip, project, snap and bin every triangle of `g` for a width x height image.
  RasterSetup(const ViewGeometry& g, int width, int height, int threads) { build(g, width, height, threads); }
  RasterSetup() = default;
  // The same, into this set-up's buffers (kept from the last frame: no allocation where they fit),
  // with tiles of tile_px² pixels. centred_samples: every sample is its pixel's centre (one a
  // pixel), so that a triangle whose box holds no centre is dropped (10% of those a 1M-triangle
  // frame keeps).
  void build(const ViewGeometry& g, int width, int height, int threads, int tile_px = kTileSize,
             bool centred_samples = false);

  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  size_t tile_count() const { return size_t(tiles_x_) * size_t(tiles_y_); }
  size_t bytes() const;  // the memory it holds: the snapped vertices, the raster triangles, the bins
  TileRange tile(size_t t) const;
  size_t triangle_count() const;  // raster triangles after clipping

  const RasterTriangle& triangle(uint32_t id) const { return chunks_[id >> kChunkBits].triangles[id & kChunkMask]; }
  const PieceBarycentrics& piece(const RasterTriangle& t, uint32_t id) const {
    return chunks_[id >> kChunkBits].clipped[t.clipped];
  }
  // Barycentrics b in raster triangle t (of this id) → in its original triangle.
  vec3 original_barycentrics(const RasterTriangle& t, uint32_t id, vec3 b) const {
    if (t.clipped == kNoTriangle) return b;
    if (t.clipped == kSwappedVertices) return vec3(b.x, b.z, b.y);
    const PieceBarycentrics& pb = piece(t, id);
    return b.x * pb.b[0] + b.y * pb.b[1] + b.z * pb.b[2];
  }

  // Calls fn(id, triangle) for each triangle binned to tile t, in submission order.
  template <class Fn>
  void for_each_in_tile(size_t t, Fn&& fn) const {
    for (size_t c = 0; c < chunks_.size(); ++c) {
      const Chunk& chunk = chunks_[c];
      const uint32_t end = chunk.bin_start[t + 1];
      for (uint32_t k = chunk.bin_start[t]; k < end; ++k) {
        // (a tile's triangles lie apart in memory, in a frame of many: fetched a few ahead)
        if (k + 8 < end) __builtin_prefetch(&chunk.triangles[chunk.binned[k + 8]]);
        fn(uint32_t(c << kChunkBits) | chunk.binned[k], chunk.triangles[chunk.binned[k]]);
      }
    }
  }

 private:
  // Triangles are set up in fixed chunks of the input (independent of the thread count, so the
  // result is too); an id is (chunk << kChunkBits) | index in chunk.
  static constexpr int kChunkBits = 16;
  static constexpr uint32_t kChunkMask = (1u << kChunkBits) - 1;
  struct Chunk {
    std::vector<RasterTriangle> triangles;  // up to ~3 per input triangle when clipped
    std::vector<PieceBarycentrics> clipped;
    // The bins, flat: tile t's triangles are binned[bin_start[t] .. bin_start[t + 1]).
    std::vector<uint32_t> bin_start, binned;
    std::vector<uint32_t> pending_tile, pending_id;  // (tile, triangle) pairs before sorting
    std::vector<uint32_t> bin_fill;                  // the sort's next free place in each bin
  };
  // A vertex divided by w and snapped to the grid, with its outcode (clipping.h), and kUnsnapped
  // in it where w <= 0 or the position is not finite on screen.
  struct SnappedVertex {
    int32_t x, y;
    float inv_w;
    uint32_t outcode;
  };
  static constexpr uint32_t kUnsnapped = 1u << 6;
  SnappedVertex snap(const vec4& clip) const;
  void setup_chunk(const ViewGeometry& g, size_t begin, size_t end, Chunk& out) const;
  void clip_and_emit(const ViewGeometry& g, uvec3 vertices, uint32_t triangle, Chunk& out) const;
  // A clipped piece of the triangle of `vertices`.
  void emit(const ClipVertexD* v, uvec3 vertices, uint32_t triangle, Chunk& out) const;
  // (vertex_bary: each vertex's barycentrics in the original triangle)
  void emit(const SnappedVertex* s, const vec3* vertex_bary, uint32_t triangle, bool clipped, Chunk& out) const;

  int width_ = 0, height_ = 0, tile_px_ = kTileSize, tiles_x_ = 0, tiles_y_ = 0;
  bool centred_samples_ = false;
  // The frame's vertices snapped once, not at each of their triangles (~6 a vertex in a closed
  // mesh): the 1M-triangle set-up took 18.6 thread-ms with each triangle dividing its own.
  std::vector<SnappedVertex> snapped_;
  std::vector<Chunk> chunks_;
};

// Per-tile visibility buffer: for each pixel of the tile and each of its samples, the nearest
// raster triangle id (kNoTriangle where none) and the sample's fixed-point position.
struct TileVisibility {
  TileRange range;
  int spp;
  std::vector<uint32_t> id;  // [(y * width + x) * spp + s], then kSampleLanes of padding
  std::vector<float> depth;  // 1/w (and the padding)
  // Each sample's fixed-point screen position, as doubles (exact: integers below 2^31; the
  // SIMD edge functions read them), and the padding.
  std::vector<double> sample_x, sample_y;
  std::vector<ivec2> row_offsets;  // (a row's sample offsets in their pixels, while they are set)
  size_t bytes() const { return heap_bytes(id, depth, sample_x, sample_y, row_offsets); }
  ivec2 position(size_t k) const { return ivec2(int(sample_x[k]), int(sample_y[k])); }
  int width() const { return range.x1 - range.x0; }
  size_t samples() const { return size_t(width()) * size_t(range.y1 - range.y0) * size_t(spp); }
};

// `footprint`: the share of the pixel, per axis, its samples spread over about its centre (the
// error budget's measuring passes: the pixels of a finer image, RenderSettings::sample_footprint).
void rasterize_tile(const RasterSetup& setup, size_t tile, int spp, uint64_t seed, TileVisibility& vis,
                    vec2 footprint = vec2(1.0f));

// The edge function of a→b at p, (b.x-a.x)(p.y-a.y) - (b.y-a.y)(p.x-a.x): exact in 64 bits.
inline int64_t edge_function(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t px, int64_t py) {
  return (bx - ax) * (py - ay) - (by - ay) * (px - ax);
}
// The edge functions of triangle t at the fixed-point point p: its screen-space barycentric
// coordinates times twice its area (exact integers).
inline dvec3 edge_functions(const RasterTriangle& t, ivec2 p) {
  return dvec3(double(edge_function(t.x[1], t.y[1], t.x[2], t.y[2], p.x, p.y)),
               double(edge_function(t.x[2], t.y[2], t.x[0], t.y[0], p.x, p.y)),
               double(edge_function(t.x[0], t.y[0], t.x[1], t.y[1], p.x, p.y)));
}
// The same as a·x + b·y + c for edge k (the one opposite vertex k), with integer coefficients
// below 2^48, so exact in double as in 64-bit integers, and SIMD-friendly:
//   e_k(p) = (x_j - x_i)(p.y - y_i) - (y_j - y_i)(p.x - x_i),  i = k + 1, j = k + 2 (mod 3).
inline void edge_coefficients(const RasterTriangle& t, double a[3], double b[3], double c[3]) {
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    a[k] = -double(t.y[j] - t.y[i]);
    b[k] = double(t.x[j] - t.x[i]);
    c[k] = double(int64_t(t.y[j] - t.y[i]) * t.x[i] - int64_t(t.x[j] - t.x[i]) * t.y[i]);
  }
}
// Screen-space barycentric coordinates of fixed-point point p in triangle t (they sum to 1).
dvec3 screen_barycentrics(const RasterTriangle& t, ivec2 p);

}  // namespace lumen
