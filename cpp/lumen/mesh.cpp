#include "mesh.h"

#include <cmath>

#include "errors.h"

namespace lumen {

static bool finite(vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
// Coordinates beyond this square out of float's range in the renderer.
static bool bounded(vec3 v) { return std::fabs(v.x) <= 1e15f && std::fabs(v.y) <= 1e15f && std::fabs(v.z) <= 1e15f; }

void Mesh::shrink_to_fit() {
  positions.shrink_to_fit(), normals.shrink_to_fit(), uvs.shrink_to_fit(), tangents.shrink_to_fit();
  triangles.shrink_to_fit();
}

void Mesh::validate(const std::string& where) const {
  if (!normals.empty() && normals.size() != positions.size())
    throw SceneError(where + ".normals: " + std::to_string(normals.size()) + " normals for " +
                     std::to_string(positions.size()) + " vertices");
  if (!uvs.empty() && uvs.size() != positions.size())
    throw SceneError(where + ".uvs: " + std::to_string(uvs.size()) + " uvs for " +
                     std::to_string(positions.size()) + " vertices");
  for (size_t i = 0; i < positions.size(); ++i)
    if (!finite(positions[i]) || !bounded(positions[i]))
      throw SceneError(where + ".vertices[" + std::to_string(i) + "]: not a finite number of magnitude ≤ 1e15");
  for (size_t i = 0; i < normals.size(); ++i)
    if (!finite(normals[i]))
      throw SceneError(where + ".normals[" + std::to_string(i) + "]: not a finite number");
  for (size_t i = 0; i < uvs.size(); ++i)
    if (!std::isfinite(uvs[i].x) || !std::isfinite(uvs[i].y))
      throw SceneError(where + ".uvs[" + std::to_string(i) + "]: not a finite number");
  const size_t n = positions.size();
  for (size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (triangles[t][k] >= n)
        throw SceneError(where + ".indices[" + std::to_string(t) + "][" + std::to_string(k) +
                         "]: vertex index " + std::to_string(triangles[t][k]) +
                         " out of range (mesh has " + std::to_string(n) + " vertices)");
}

void Mesh::compute_smooth_normals() {
  normals.assign(positions.size(), vec3(0.0f));
  for (const uvec3& t : triangles) {
    // The cross product's length is twice the area: summing it weights faces by area.
    vec3 face = glm::cross(positions[t.y] - positions[t.x], positions[t.z] - positions[t.x]);
    for (int k = 0; k < 3; ++k) normals[t[k]] += face;
  }
  for (vec3& nrm : normals) {
    float len = glm::length(nrm);
    nrm = len > 0.0f ? nrm / len : vec3(0.0f);  // zero: shading falls back to the face normal
  }
}

void Mesh::compute_tangents() {
  tangents.assign(positions.size(), vec3(0.0f));
  if (uvs.empty()) return;
  for (const uvec3& t : triangles) {
    vec3 e1 = positions[t.y] - positions[t.x], e2 = positions[t.z] - positions[t.x];
    vec2 d1 = uvs[t.y] - uvs[t.x], d2 = uvs[t.z] - uvs[t.x];
    float det = d1.x * d2.y - d2.x * d1.y;
    if (std::fabs(det) < 1e-20f) continue;  // the UVs of this face are degenerate
    // Solve e1 = d1.x·Tu + d1.y·Tv, e2 = d2.x·Tu + d2.y·Tv for Tu = dP/du; weight by the area.
    vec3 tu = (e1 * d2.y - e2 * d1.y) / det;
    float len = glm::length(tu);
    if (len > 0.0f) tu *= 0.5f * glm::length(glm::cross(e1, e2)) / len;
    for (int k = 0; k < 3; ++k) tangents[t[k]] += tu;
  }
  for (vec3& tv : tangents) {
    float len = glm::length(tv);
    tv = len > 0.0f ? tv / len : vec3(0.0f);
  }
}

}  // namespace lumen
