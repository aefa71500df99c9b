// glTF 2.0 files (.gltf and .glb, read by tinygltf: Debian's libtinygltf-dev) translated into a
// lumen scene document (docs/gltf.md), which the scene loader then checks and builds like any
// other: the default scene's node hierarchy with its meshes, the first camera, the
// KHR_lights_punctual lights and the metallic-roughness materials. A malformed file (an index out
// of range, an accessor that overruns its buffer, a truncated .glb) is a SceneError naming the
// file and the glTF path; features lumen does not have are warnings naming them.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene_loader.h"
#include "texture.h"

namespace lumen {

struct GltfDocument {
  nlohmann::json scene;               // docs/scene-format.md: camera, image, materials, objects, lights
  ArrayTable arrays;                  // the mesh data, referenced as {"$array": k}
  ImageTable images;                  // the images held in the file, referenced as {"$image": k}
  std::vector<std::string> warnings;  // features not supported, each named
};

// ".gltf" or ".glb", in any case.
bool is_gltf_path(const std::string& path);
GltfDocument read_gltf(const std::string& path);

}  // namespace lumen
