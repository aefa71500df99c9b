#include "vertex_stage.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "clipping.h"
#include "parallel.h"
#include "primitives.h"
#include "transform.h"

namespace lumen {

int resolve_thread_count(int requested) {
  if (requested > 0) return requested;
  unsigned n = std::thread::hardware_concurrency();
  return n > 0 ? int(n) : 1;
}

const Mesh& TessellationCache::sphere(int segments) {
  auto it = spheres_.find(segments);
  if (it == spheres_.end()) it = spheres_.emplace(segments, make_uv_sphere(segments)).first;
  return it->second;
}

size_t TessellationCache::bytes() const {
  size_t sum = 0;
  for (const auto& [segments, mesh] : spheres_) sum += mesh.bytes();
  return sum;
}

float sphere_outline_px(const Object& o, const FrameTransforms& t) {
  const mat4 world_from_model = o.world_from_model * glm::translate(mat4(1.0f), o.sphere.center) *
                                glm::scale(mat4(1.0f), vec3(o.sphere.radius));
  // Seen from the sphere's nearest point: conservative.
  const vec3 c = vec3(t.view_from_world * world_from_model * vec4(0, 0, 0, 1));
  const float r = o.sphere.radius * max_scale(o.world_from_model);
  const float depth = std::max(glm::length(c) - r, 1e-6f);
  return std::min(r * t.focal_px / depth, 1e7f);
}

std::vector<FrameObject> frame_objects(const Scene& scene, const FrameTransforms& t, TessellationCache& cache) {
  // First the segment count each sphere's size on screen asks for, then, if their triangles
  // together (about N² each) would pass kSphereTriangleBudget, all scaled down to fit: spheres
  // around the eye must not take the machine's memory.
  constexpr double kSphereTriangleBudget = 4e6;
  std::vector<int> segments(scene.objects.size(), 0);
  double total = 0.0;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& o = scene.objects[i];
    if (o.mesh) continue;
    segments[i] = sphere_segments(sphere_outline_px(o, t), o.tessellation_px.value_or(scene.render.tessellation_px));
    total += double(segments[i]) * segments[i];
  }
  const double shrink = total > kSphereTriangleBudget ? std::sqrt(kSphereTriangleBudget / total) : 1.0;
  std::vector<FrameObject> out;
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& o = scene.objects[i];
    if (o.mesh) {
      out.push_back({o.mesh.get(), o.world_from_model});
      continue;
    }
    mat4 world_from_model = o.world_from_model * glm::translate(mat4(1.0f), o.sphere.center) *
                            glm::scale(mat4(1.0f), vec3(o.sphere.radius));
    int n = std::max(16, int(double(segments[i]) * shrink) & ~1);
    out.push_back({&cache.sphere(n), world_from_model});
  }
  return out;
}

void run_vertex_stage(const std::vector<FrameObject>& objects, const FrameTransforms& t, int threads,
                      ViewGeometry& g) {
  size_t nv = 0, nt = 0;
  bool any_uvs = false, any_tangents = false;
  for (const FrameObject& o : objects) {
    nv += o.mesh->positions.size();
    nt += o.mesh->triangles.size();
    any_uvs = any_uvs || !o.mesh->uvs.empty();
    any_tangents = any_tangents || !o.mesh->tangents.empty();
  }
  g.position.resize(nv + 1);
  g.position[nv] = vec3(0.0f);  // the padding
  g.normal.resize(nv);
  if (any_uvs) g.uv.resize(nv);
  else g.uv.clear();
  if (any_tangents) g.tangent.assign(nv, vec3(0.0f));
  else g.tangent.clear();
  g.clip.resize(nv);
  // A mirroring transform reverses the winding; undo it so that counter-clockwise stays front.
  std::vector<std::pair<const Mesh*, bool>> triangles_from;
  for (const FrameObject& o : objects)
    triangles_from.emplace_back(o.mesh, glm::determinant(mat3(t.view_from_world * o.world_from_model)) < 0.0f);
  // (as last frame's, when the meshes and their windings are: 28 MB of memory traffic at 1M triangles)
  const bool same_triangles = triangles_from == g.triangles_from && g.triangles.size() == nt;
  if (!same_triangles) g.triangles_from.clear();  // (until they are written)
  g.triangles.resize(nt);
  g.triangle_object.resize(nt);
  g.object_first_triangle.clear();
  g.object_has_uvs.clear();
  g.object_hides_back_faces.clear();
  g.object_sources.clear();

  // Work items of about 16k vertices, so that big meshes are split over the threads.
  struct Chunk { size_t object, begin, end, first_vertex, first_triangle; };
  std::vector<Chunk> chunks;
  size_t v0 = 0, t0 = 0;
  const size_t step = 16384;
  for (size_t i = 0; i < objects.size(); ++i) {
    g.object_first_triangle.push_back(t0);
    g.object_has_uvs.push_back(objects[i].mesh->uvs.empty() ? 0 : 1);
    const Mesh& m = *objects[i].mesh;
    g.object_sources.push_back(
        {&m, v0, dmat4(t.clip_from_view) * dmat4(t.view_from_world) * dmat4(objects[i].world_from_model)});
    size_t n = std::max(m.positions.size(), m.triangles.size());
    for (size_t b = 0; b < n; b += step) chunks.push_back({i, b, std::min(n, b + step), v0, t0});
    v0 += m.positions.size();
    t0 += m.triangles.size();
  }
  g.object_first_triangle.push_back(t0);

  std::vector<uint8_t> before_near(chunks.size(), 1);  // every vertex of the chunk in front of the near plane
  parallel_for(chunks.size(), threads, [&](size_t c, int) {
    const Chunk& ch = chunks[c];
    const Mesh& m = *objects[ch.object].mesh;
    const mat4 view_from_model = t.view_from_world * objects[ch.object].world_from_model;
    const mat3 normal_matrix = glm::transpose(glm::inverse(mat3(view_from_model)));
    bool before = true;
    for (size_t i = ch.begin; i < std::min(ch.end, m.positions.size()); ++i) {
      vec4 p = view_from_model * vec4(m.positions[i], 1.0f);
      size_t k = ch.first_vertex + i;
      g.position[k] = vec3(p);
      g.clip[k] = t.clip_from_view * p;
      before = before && near_plane_value(g.clip[k]) >= 0.0f;
      if (!m.normals.empty()) {
        vec3 n = normal_matrix * m.normals[i];
        float len = glm::length(n);
        g.normal[k] = len > 0.0f ? n / len : vec3(0.0f);
      } else {
        g.normal[k] = vec3(0.0f);
      }
      if (any_uvs) g.uv[k] = m.uvs.empty() ? vec2(0.0f) : m.uvs[i];
      if (!m.tangents.empty()) {  // a direction in the surface: transformed like positions
        vec3 t = mat3(view_from_model) * m.tangents[i];
        float len = glm::length(t);
        g.tangent[k] = len > 0.0f ? t / len : vec3(0.0f);
      }
    }
    const bool mirrored = triangles_from[ch.object].second;
    for (size_t i = ch.begin; i < std::min(ch.end, m.triangles.size()) && !same_triangles; ++i) {
      uvec3 tri = m.triangles[i] + uvec3(uint32_t(ch.first_vertex));
      if (mirrored) std::swap(tri.y, tri.z);
      g.triangles[ch.first_triangle + i] = tri;
      g.triangle_object[ch.first_triangle + i] = uint32_t(ch.object);
    }
    before_near[c] = before;
  });
  // A flattening transform would lay back faces on front ones: only those that keep a volume
  // (the thinnest axis at least 1e-6 of the longest).
  for (size_t i = 0; i < objects.size(); ++i) {
    const mat3 a(t.view_from_world * objects[i].world_from_model);
    const float longest = std::max({glm::length(a[0]), glm::length(a[1]), glm::length(a[2])});
    const bool solid = std::fabs(double(glm::determinant(a))) >= 1e-6 * std::pow(double(longest), 3.0);
    g.object_hides_back_faces.push_back(objects[i].mesh->closed && solid);
  }
  for (size_t c = 0; c < chunks.size(); ++c) g.object_hides_back_faces[chunks[c].object] &= before_near[c];
  g.triangles_from = std::move(triangles_from);
}

}  // namespace lumen
