#include "transform.h"

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace lumen {

mat4 parse_transform(const JsonField& field, std::vector<std::string>& warnings) {
  mat4 m(1.0f);
  if (field.json().is_array()) {
    if (field.size() != 4) field.fail("a matrix must be a list of 4 rows");
    for (int r = 0; r < 4; ++r) {
      auto row = field[r].numbers(4);
      for (int c = 0; c < 4; ++c) m[c][r] = float(row[c]);  // GLM is column-major
    }
  } else {
    field.warn_unknown_keys({"translate", "rotate_deg", "scale"}, warnings);
    vec3 s(1.0f), r(0.0f), t(0.0f);
    if (auto f = field.find("scale")) {
      s = f->json().is_number() ? vec3(float(f->number())) : f->vec3_any();
      if (s.x == 0.0f || s.y == 0.0f || s.z == 0.0f) f->fail("a scale factor of 0 flattens the object");
    }
    if (auto f = field.find("rotate_deg")) r = glm::radians(f->vec3_any());
    if (auto f = field.find("translate")) t = f->vec3_any();
    m = glm::translate(mat4(1.0f), t) * glm::rotate(mat4(1.0f), r.z, vec3(0, 0, 1)) *
        glm::rotate(mat4(1.0f), r.y, vec3(0, 1, 0)) * glm::rotate(mat4(1.0f), r.x, vec3(1, 0, 0)) *
        glm::scale(mat4(1.0f), s);
  }
  float det = glm::determinant(mat3(m));
  if (!std::isfinite(det) || std::fabs(det) < 1e-30f)
    field.fail("the transform's 3x3 part has determinant " + show_number(det) +
               " in float: singular, or scaled too far (it must be finite and at least 1e-30 in size)");
  if (m[0][3] != 0.0f || m[1][3] != 0.0f || m[2][3] != 0.0f || m[3][3] != 1.0f)
    field.fail("the last row of the matrix must be [0, 0, 0, 1] (an affine transform)");
  return m;
}

float max_scale(const mat4& m) {
  return std::max({glm::length(vec3(m[0])), glm::length(vec3(m[1])), glm::length(vec3(m[2]))});
}

}  // namespace lumen
