#include "obj_loader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include <tiny_obj_loader.h>

#include "errors.h"

namespace lumen {

// The text as tinyobjloader should read it: without a UTF-8 byte-order mark (it took "\xEF\xBB\xBFv"
// for an unknown keyword, and lost the first vertex) and without comments after a line's content
// ("f 1 2 3  # the lid": it read "#" as a face index, "zero value for face index"). Lines keep
// their numbers.
static std::string plain_obj_text(const std::string& text) {
  const size_t start = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  std::string out;
  out.reserve(text.size() - start);
  bool comment = false;
  for (size_t i = start; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '\n') comment = false;
    else if (ch == '#') comment = true;
    if (!comment) out += ch;
  }
  return out;
}

// What tinyobjloader takes without a word: a coordinate that is not a number ("nan", "abc") read
// as 0, a vertex of 2 coordinates, a face index that is not an integer ("2.5" read as 2) or beyond
// 32 bits (4294967299 wrapped to 3). One pass over the text's v, vn, vt and f lines first.
static void check_obj_numbers(const std::string& text, const std::string& path, const std::string& where) {
  std::istringstream in(text);
  std::string line;
  size_t number = 0;
  auto fail = [&](const std::string& problem) {
    throw SceneError(where + ".file: \"" + path + "\": line " + std::to_string(number) + ": " + problem);
  };
  auto shown = [](const char* b, const char* e) {
    const std::string t(b, e);
    return "\"" + (t.size() > 40 ? t.substr(0, 40) + "..." : t) + "\"";
  };
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (std::getline(in, line)) {
    ++number;
    const char *c = line.c_str(), *end = c + line.size();
    while (c < end && space(*c)) ++c;
    const char* key = c;
    while (c < end && !space(*c)) ++c;
    const std::string k(key, c);
    const bool coords = k == "v" || k == "vn" || k == "vt";
    if (!coords && k != "f") continue;
    int count = 0;
    while (true) {
      while (c < end && space(*c)) ++c;
      if (c == end || *c == '#') break;
      const char* token = c;
      while (c < end && !space(*c)) ++c;
      ++count;
      if (coords) {
        char* stop = nullptr;
        const double x = std::strtod(token, &stop);
        if (stop != c) fail(k + ": " + shown(token, c) + " is not a number");
        if (!std::isfinite(x)) fail(k + ": " + shown(token, c) + " is not a finite number");
        continue;
      }
      // f: v, v/t, v//n or v/t/n, each index a nonzero integer of 32 bits (negative: relative)
      for (const char* part = token; part < c;) {
        const char* slash = std::find(part, c, '/');
        if (slash == part && part != token) {  // (an empty uv index: v//n)
          part = slash + 1;
          continue;
        }
        char* stop = nullptr;
        const long long i = std::strtoll(part, &stop, 10);
        if (slash == part || stop != slash || i == 0 || i > 2147483647LL || i < -2147483647LL)
          fail("f: " + shown(token, c) + ": an index must be a nonzero integer of at most 2147483647");
        part = slash + 1;
      }
    }
    if (k == "v" && count < 3) fail("v: a vertex needs 3 coordinates, got " + std::to_string(count));
    if (k == "vn" && count < 3) fail("vn: a normal needs 3 coordinates, got " + std::to_string(count));
  }
}

Mesh load_obj(const std::string& path, const std::string& where) {
  std::error_code ec;  // (a regular file first: opening a FIFO would wait for a writer)
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw SceneError(where + ".file: \"" + path + "\" is not a regular file");
  if (!std::ifstream(path).good())
    throw SceneError(where + ".file: cannot open \"" + path + "\"");
  std::ostringstream file;
  file << std::ifstream(path).rdbuf();
  const std::string text = plain_obj_text(file.str());  // (read once: checked, then parsed)
  check_obj_numbers(text, path, where);
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, "", config)) {  // (no .mtl: materials come from the scene)
    std::string msg = reader.Error();
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
    throw SceneError(where + ".file: \"" + path + "\" does not parse as OBJ: " + msg);
  }
  const tinyobj::attrib_t& a = reader.GetAttrib();
  const size_t nv = a.vertices.size() / 3, nn = a.normals.size() / 3, nt = a.texcoords.size() / 2;

  for (size_t i = 0; i < a.vertices.size(); ++i)
    if (!std::isfinite(a.vertices[i]) || std::fabs(a.vertices[i]) > 1e15f)
      throw SceneError(where + ".file: \"" + path + "\": vertex " + std::to_string(i / 3 + 1) +
                       " is not a finite number of magnitude ≤ 1e15");
  for (size_t i = 0; i < a.normals.size(); ++i)
    if (!std::isfinite(a.normals[i]))
      throw SceneError(where + ".file: \"" + path + "\": normal " + std::to_string(i / 3 + 1) +
                       " is not a finite number");
  for (size_t i = 0; i < a.texcoords.size(); ++i)
    if (!std::isfinite(a.texcoords[i]))
      throw SceneError(where + ".file: \"" + path + "\": uv " + std::to_string(i / 2 + 1) +
                       " is not a finite number");
  Mesh mesh;
  bool has_normals = true, has_uvs = true;
  std::vector<uint32_t> source_position;  // the OBJ position each new vertex comes from
  std::map<std::tuple<int, int, int>, uint32_t> remap;
  auto vertex_of = [&](const tinyobj::index_t& idx, size_t face) -> uint32_t {
    auto bad = [&](const char* what, int i, size_t n) {
      throw SceneError(where + ".file: \"" + path + "\": face " + std::to_string(face) + " refers to " +
                       what + " " + std::to_string(i + 1) + " of " + std::to_string(n));
    };
    if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= nv) bad("vertex", idx.vertex_index, nv);
    if (idx.normal_index >= 0 && size_t(idx.normal_index) >= nn) bad("normal", idx.normal_index, nn);
    if (idx.texcoord_index >= 0 && size_t(idx.texcoord_index) >= nt) bad("uv", idx.texcoord_index, nt);
    has_normals = has_normals && idx.normal_index >= 0;
    has_uvs = has_uvs && idx.texcoord_index >= 0;
    auto key = std::make_tuple(idx.vertex_index, idx.normal_index, idx.texcoord_index);
    auto [it, inserted] = remap.emplace(key, uint32_t(mesh.positions.size()));
    if (inserted) {
      source_position.push_back(uint32_t(idx.vertex_index));
      const float* p = &a.vertices[3 * size_t(idx.vertex_index)];
      mesh.positions.push_back({p[0], p[1], p[2]});
      const float* n = idx.normal_index >= 0 ? &a.normals[3 * size_t(idx.normal_index)] : nullptr;
      mesh.normals.push_back(n ? vec3(n[0], n[1], n[2]) : vec3(0.0f));
      const float* t = idx.texcoord_index >= 0 ? &a.texcoords[2 * size_t(idx.texcoord_index)] : nullptr;
      mesh.uvs.push_back(t ? vec2(t[0], t[1]) : vec2(0.0f));
    }
    return it->second;
  };

  size_t face = 0;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const auto& ids = shape.mesh.indices;
    size_t offset = 0;
    for (unsigned char fv : shape.mesh.num_face_vertices) {
      if (fv == 3) {
        uvec3 t(vertex_of(ids[offset], face), vertex_of(ids[offset + 1], face),
                vertex_of(ids[offset + 2], face));
        mesh.triangles.push_back(t);
      }
      offset += fv;
      ++face;
    }
  }
  if (mesh.triangles.empty()) throw SceneError(where + ".file: \"" + path + "\" has no faces");
  if (!has_uvs) mesh.uvs.clear();
  if (!has_normals) {
    // Smooth normals over the OBJ's positions, so that vertices split only by their UVs (a
    // texture seam) still share one normal and the seam does not show in the shading.
    Mesh by_position;
    by_position.positions.assign(a.vertices.size() / 3, vec3(0.0f));
    for (size_t i = 0; i < nv; ++i)
      by_position.positions[i] = {a.vertices[3 * i], a.vertices[3 * i + 1], a.vertices[3 * i + 2]};
    for (const uvec3& t : mesh.triangles)
      by_position.triangles.push_back(
          {source_position[t.x], source_position[t.y], source_position[t.z]});
    by_position.compute_smooth_normals();
    for (size_t i = 0; i < mesh.positions.size(); ++i)
      mesh.normals[i] = by_position.normals[source_position[i]];
  } else {
    for (vec3& n : mesh.normals) {
      float len = glm::length(n);
      n = len > 0.0f ? n / len : vec3(0.0f);
    }
  }
  mesh.validate(where);
  mesh.shrink_to_fit();
  return mesh;
}

}  // namespace lumen
