// Materials from JSON (docs/scene-format.md, "Materials"): every model with its parameters,
// ranges and defaults. Used by the scene loader and by lumen_cpp.brdf().
#pragma once
#include <string>
#include <vector>

#include "json_reader.h"
#include "material.h"

namespace lumen {
// `base_dir` resolves relative texture paths; `images` holds the images a texture may name as
// {"$image": k} (texture.h).
Material parse_material(const std::string& name, const JsonField& f, std::vector<std::string>& warnings,
                        const std::string& base_dir = ".", const ImageTable& images = {});
}  // namespace lumen
