// An indexed triangle mesh in its model space. Normals and UVs are per vertex and optional.
#pragma once
#include <string>
#include <vector>

#include "memory_use.h"
#include "types.h"

namespace lumen {
struct Mesh {
  std::vector<vec3> positions;
  std::vector<vec3> normals;  // empty, or one per position
  std::vector<vec2> uvs;      // empty, or one per position
  std::vector<vec3> tangents; // empty, or one per position: dP/du, unit (anisotropic models)
  std::vector<uvec3> triangles;
  // It bounds a solid (mesh_topology.h): seen from outside, its back faces are hidden. Set where
  // the mesh is made: by the loaders from encloses_volume(), by the primitives that are.
  bool closed = false;

  // Checks indices and finiteness; `where` names the source in the error message.
  void validate(const std::string& where) const;
  // Area-weighted vertex normals (for meshes whose file carries none).
  void compute_smooth_normals();
  // Per-vertex tangents dP/du from the UVs (needs uvs), area-weighted over the faces.
  void compute_tangents();
  // Its arrays' capacities cut to their sizes, once it is made: the loaders grow them row by row,
  // and the scene would keep up to twice its memory.
  void shrink_to_fit();
  size_t bytes() const { return heap_bytes(positions, normals, uvs, tangents, triangles); }
};
}  // namespace lumen
