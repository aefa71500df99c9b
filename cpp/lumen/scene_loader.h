// Scene files (JSON, version 1; docs/scene-format.md, or glTF 2.0: docs/gltf.md) → a validated
// Scene. Every bad value is a SceneError naming the source and the JSON path; unknown keys become
// warnings.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene.h"
#include "texture.h"

namespace lumen {

// A numeric array handed over beside the JSON (numpy arrays from Python, glTF's accessors),
// referenced from the document as {"$array": index}. Row-major, rows x cols: its own values, or
// a borrowed buffer (a numpy array's, kept alive by the caller while the scene loads), read in
// its own element type: a mesh of millions of triangles is not first copied into doubles.
struct NumericArray {
  enum class Type : uint8_t { f64, f32, i64, i32, u64, u32 };
  size_t rows = 0, cols = 0;
  std::vector<double> values;   // its own (when `borrowed` is null)
  const void* borrowed = nullptr;
  Type type = Type::f64;        // of `borrowed`
  size_t size() const { return rows * cols; }
  double operator[](size_t i) const {
    if (!borrowed) return values[i];
    switch (type) {
      case Type::f64: return static_cast<const double*>(borrowed)[i];
      case Type::f32: return static_cast<const float*>(borrowed)[i];
      case Type::i64: return double(static_cast<const int64_t*>(borrowed)[i]);
      case Type::i32: return static_cast<const int32_t*>(borrowed)[i];
      case Type::u64: return double(static_cast<const uint64_t*>(borrowed)[i]);
      case Type::u32: return static_cast<const uint32_t*>(borrowed)[i];
    }
    return 0.0;
  }
  // The same values, borrowed from this one (which must outlive it).
  NumericArray view() const {
    NumericArray v;
    v.rows = rows, v.cols = cols;
    v.borrowed = borrowed ? borrowed : values.data();
    v.type = borrowed ? type : Type::f64;
    return v;
  }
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
// The narrowest field of view: below ~1e-12° the projection's scale (1/tan) pushes a surface's
// clip coordinates past what float resolves, and half of a view-filling surface went missing.
inline constexpr double kMinFovDeg = 1e-6;
void validate_render_settings(const RenderSettings& r, const std::string& source);
ShadingMode parse_shading_mode(const std::string& name, const std::string& where);

}  // namespace lumen
