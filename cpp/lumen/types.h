// Basic vector types: GLM, single precision, as in GLSL.
#pragma once
#include <cstdint>
#include <glm/glm.hpp>

namespace lumen {
using glm::ivec2;
using glm::mat3;
using glm::mat4;
using glm::uvec3;
using glm::vec2;
using glm::vec3;
using glm::vec4;
using glm::dmat3;
using glm::dmat4;
using glm::dvec3;
using glm::dvec4;
using rgb = glm::vec3;  // linear RGB, one float per channel
}  // namespace lumen
