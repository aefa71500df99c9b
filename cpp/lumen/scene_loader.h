// Scene files (JSON, version 1; docs/scene-format.md, or glTF 2.0: docs/gltf.md) → a validated
// Scene. Every bad value is a SceneError naming the source and the JSON path; unknown keys become
// warnings.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene.h"
#include "texture.h"

namespace lumen {

// A numeric array handed over beside the JSON (numpy arrays from Python), referenced from the
// document as {"$array": index}. Row-major, rows x cols.
struct NumericArray {
  size_t rows = 0, cols = 0;
  std::vector<double> values;
};
using ArrayTable = std::vector<NumericArray>;

// A JSON scene, or a glTF file (.gltf, .glb) as a whole scene.
Scene load_scene_file(const std::string& path);
// `base_dir` resolves relative mesh paths; `source` names the document in messages; `arrays`
// and `images` hold what the document refers to as {"$array": k} and {"$image": k}.
Scene load_scene(const nlohmann::json& doc, const std::string& source, const std::string& base_dir,
                 const ArrayTable& arrays = {}, const ImageTable& images = {});

// Limits shared by the loader and by command-line / Python overrides.
inline constexpr int kMaxImageSide = 32768;
inline constexpr int kMaxSpp = 1024;
inline constexpr float kMinTessellationPx = 0.01f, kMaxTessellationPx = 100.0f;
inline constexpr float kMinTargetError = 1e-4f, kMaxTargetError = 0.5f;
void validate_render_settings(const RenderSettings& r, const std::string& source);
ShadingMode parse_shading_mode(const std::string& name, const std::string& where);

}  // namespace lumen
