// Surface reconstruction: from a tile's visibility buffer (the nearest triangle at each sample)
// to the surface the shading stage lights there (surface_sample.h). At sample position s in
// raster triangle t with vertices of clip-space w_i and screen-space edge functions e_i(s):
//   b_i = (e_i / w_i) / Σ_j (e_j / w_j)          perspective-correct barycentrics
//   p = Σ b_i p_i,  n = normalize(Σ b_i n_i),  V = normalize(-p)         (view space)
// and the normals are turned to the side the eye sees. Akenine-Möller et al., Real-Time
// Rendering (4th ed.), 23.1.1.
//
// The samples of the batched models (batched_lighting.h) on untextured faces, most
// samples of most scenes, are reconstructed face by face in groups of SIMD lanes (simd.h) into
// structure-of-arrays batches; the others one by one. Both compute the same operations in the
// same order, so a sample's surface does not depend on the path it took.
#pragma once
#include <cstdint>
#include <vector>

#include "batched_lighting.h"
#include "rasterizer.h"
#include "shadow_rays.h"
#include "surface_sample.h"

namespace lumen {

struct FrameShading;  // shading.h
struct Material;

// How a raster triangle's vertices map to its face's (RasterTriangle::clipped).
enum class VertexOrder : int32_t { same, swapped, piece };

// What the SIMD path reads of a face.
struct FaceRecord {
  double a[3], b[3], c[3];  // edge function k at (x, y): a[k]·x + b[k]·y + c[k], exact
  double inv_w[3];
  float piece[9];           // a clipped piece: its vertices' barycentrics in the triangle
  float p[9], n[9], ng[3];  // vertices' positions and normals, unit geometric normal
  float kd[3], ks[3], exponent;
  float base[3];  // emission and ambient (FrameShading::material_base): each sample's radiance to start
  VertexOrder order;
  int32_t integer_n, two_sided, model;  // model: its BatchModel
  uint32_t triangle, material, object;
  // A hull face of an object with an own ball (own_ball.h): its shadow rays start past the ball.
  int32_t past_ball;
  float ball[4], reach2, clearance;  // the ball: centre and radius, OwnBall::reach2 and clearance
  float plane[4];                    // the face's plane (FacePlane)
};

struct ReconstructionScratch {
  std::vector<FaceRecord> faces;
  std::vector<uint32_t> visible;  // the tile's visible samples, in the order met
  // Runs of them on one triangle: visible[run_begin[i], run_begin[i + 1]) are on raster triangle run_id[i].
  std::vector<uint32_t> run_id, run_begin;
  struct Run {
    uint32_t record, begin, count;  // visible[begin, begin + count) are all on faces[record]
  };
  std::vector<Run> runs;  // the SIMD path's
  std::vector<uint32_t> face_start, fill, by_face;  // the same samples sorted by face
  std::vector<uint32_t> keep[3];  // per BatchModel and sample: not on the back of a one-sided face
};

// The lights reconstruct_tile() lights the batched samples of untextured faces with as it
// reconstructs them, where shading.cpp finds that it can: every light of the frame, a point or
// directional light, of which one at most casts shadows. With one that does, each sample's
// radiance is kept as the light would leave it seen and hidden, and its shadow ray: once traced,
// radiance[sample[i]] is seen[i] where rays.tfar[i] >= 0, else hidden[i].
struct LightsInReconstruction {
  std::vector<FlatLight> lights;  // in the scene's order
  int shadowed = -1;              // the one casting shadows, if any
  vec3 shadow_position{0.0f};     // its ViewLight::point()
  bool shadow_directional = false;
  ShadowRayBatch rays;
  std::vector<float> seen_r, seen_g, seen_b, hidden_r, hidden_g, hidden_b;
  std::vector<uint32_t> sample;
  size_t count = 0;
  void reset(size_t capacity);  // room for `capacity` samples, none yet
};

// Reconstructs every visible sample of the tile, in 4x4-pixel blocks (so that the shadow rays
// of neighbouring samples stay together): the batched ones into batches[BatchModel], the others
// into surfaces[0, count) (grown as needed). shadows: whether the batches need their samples'
// shadow_ray_start(). With `lit`, the batched samples of untextured faces, in whole SIMD groups
// of a face, are lit as they are reconstructed, and not batched: their radiance written to
// radiance[sample], or, under a shadowed light, kept in `lit` until their rays are traced.
void reconstruct_tile(const FrameShading& f, const TileVisibility& vis, ReconstructionScratch& scratch,
                      SampleBatch (&batches)[3], std::vector<SurfaceSample>& surfaces, size_t& count, bool shadows,
                      LightsInReconstruction* lit = nullptr, rgb* radiance = nullptr);

// Where the shadow rays of a sample shaded at the sample (Gouraud, Phong) leave from, before
// their offset (ray_offset.h): its point lifted off the facet by terminator_safe_point(), with
// the vertex normals on the side the eye sees.
vec3 shadow_ray_start(const ViewGeometry& g, const SurfaceSample& s);

// A material's colours at a point: its textures at uv, for a footprint of `footprint` in UV
// units (the mip level follows from it and the texture's size).
void material_colours(const Material& m, vec2 uv, float footprint, rgb& kd, rgb& ks);

}  // namespace lumen
