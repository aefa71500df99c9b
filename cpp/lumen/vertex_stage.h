// The vertex stage: every object's vertices from model space into view space (where lighting is
// computed) and clip space (for clipping and projection). Normals go through the inverse
// transpose of view_from_model. All objects are concatenated into one indexed triangle list.
#pragma once
#include <map>
#include <utility>
#include <vector>

#include "memory_use.h"
#include "scene.h"

namespace lumen {

struct ViewGeometry {
  std::vector<vec3> position;   // view space; one padding element at the end (Embree reads 16 B)
  std::vector<vec3> normal;     // view space, unit; zero where the mesh had none
  std::vector<vec2> uv;         // zero where the mesh had none; empty when no mesh has UVs
  std::vector<vec3> tangent;    // view space, unit; empty when no mesh has tangents
  std::vector<vec4> clip;       // clip space, clip_from_view · position
  // Per object, for the set-up, which clips the triangles that cross a plane in double from the
  // model-space vertices (in float, a vertex 1e8 away is off by ~8 in view space: a floor that
  // large had no height under the eye): its mesh, its first vertex here, and its transform
  // clip_from_model. Empty for geometry built by hand: then clipped from `clip`.
  struct ObjectSource {
    const Mesh* mesh;
    size_t first_vertex;
    dmat4 clip_from_model;
  };
  std::vector<ObjectSource> object_sources;
  std::vector<uvec3> triangles;              // indices into the arrays above
  std::vector<uint32_t> triangle_object;     // the scene object each triangle belongs to
  std::vector<size_t> object_first_triangle; // per object, and one past the last
  std::vector<uint8_t> object_has_uvs;       // per object: its mesh carries UVs
  // Per object: its back faces are hidden this frame (a closed mesh, mesh_topology.h, wholly in
  // front of the near plane, so that the eye is outside it and sees none of its inside).
  std::vector<uint8_t> object_hides_back_faces;
  // The meshes `triangles` was written from, in order, each with whether its winding was turned
  // (a mirroring transform): the same next frame, the triangles are kept, not written again.
  std::vector<std::pair<const Mesh*, bool>> triangles_from;
  size_t vertex_count() const { return clip.size(); }
  size_t bytes() const {
    return heap_bytes(position, normal, uv, tangent, clip, object_sources, triangles, triangle_object,
                      object_first_triangle, object_has_uvs, object_hides_back_faces, triangles_from);
  }
};

struct FrameTransforms {
  mat4 view_from_world, clip_from_view;
  float focal_px;  // pixels per unit at the image plane (sphere tessellation)
};

// Meshes that the frame makes for analytic shapes (tessellated spheres), kept between frames.
class TessellationCache {
 public:
  const Mesh& sphere(int segments);
  size_t bytes() const;  // the meshes'
 private:
  std::map<int, Mesh> spheres_;
};

// The mesh and world_from_model of each object for this frame (spheres tessellated for their
// size on screen).
struct FrameObject {
  const Mesh* mesh;
  mat4 world_from_model;
  bool operator==(const FrameObject& o) const { return mesh == o.mesh && world_from_model == o.world_from_model; }
};
std::vector<FrameObject> frame_objects(const Scene& scene, const FrameTransforms& t, TessellationCache& cache);
// The radius in pixels of sphere object o's outline (its tessellation rule's ρ, primitives.h).
float sphere_outline_px(const Object& o, const FrameTransforms& t);

// Fills g (its buffers are reused: a frame allocates only where it has more to hold).
void run_vertex_stage(const std::vector<FrameObject>& objects, const FrameTransforms& t, int threads,
                      ViewGeometry& g);

}  // namespace lumen
