#include "gltf_loader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <glm/gtc/quaternion.hpp>
#include <tiny_gltf.h>

#include "errors.h"

namespace lumen {
namespace fs = std::filesystem;
using nlohmann::json;
using glm::dmat3;

bool is_gltf_path(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".gltf" || ext == ".glb";
}

namespace {

constexpr double kPi = 3.14159265358979323846;
// Elements an accessor without a bufferView (all zeros) may claim: its memory is not in the file.
constexpr size_t kMaxZeroElements = size_t(1) << 26;

// tinygltf's image callback: keep the encoded bytes (lumen decodes them, sRGB or linear as the
// texture needs). The bytes of an image in a bufferView are not read here: tinygltf 2.7 does not
// check that the view lies inside its buffer, so the translator reads them itself.
bool keep_encoded_image(tinygltf::Image* image, int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  if (image->bufferView < 0) image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

// tinygltf's file callbacks for the buffers and images a glTF names, regular files only (its own
// callbacks open the file to see that it exists: a FIFO would wait for a writer, and the load hang).
bool regular_file_exists(const std::string& path, void*) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}
bool read_regular_file(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    if (err) *err += "\"" + path + "\" is not a regular file\n";
    return false;
  }
  return tinygltf::ReadWholeFile(out, err, path, user);
}

// The deepest node hierarchy walked (each level a call: far deeper would overflow the stack).
constexpr int kMaxNodeDepth = 1000;

// One component of an accessor element (little-endian, as glTF stores it), with normalised
// integers mapped to [0, 1] or [−1, 1] as glTF 2.0 §3.11 gives it: max(c/127, −1), c/255,
// max(c/32767, −1), c/65535.
double read_component(const unsigned char* p, int type, bool normalized) {
  auto load = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return normalized ? std::max(load(int8_t()) / 127.0, -1.0) : load(int8_t());
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? load(uint8_t()) / 255.0 : load(uint8_t());
    case TINYGLTF_COMPONENT_TYPE_SHORT: return normalized ? std::max(load(int16_t()) / 32767.0, -1.0) : load(int16_t());
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return normalized ? load(uint16_t()) / 65535.0 : load(uint16_t());
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load(uint32_t());
    default: return load(float());
  }
}

std::string type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    default: return "type " + std::to_string(type);
  }
}

std::string show(double x) { return json(x).dump(); }
std::string indexed(const std::string& list, size_t i) { return list + "[" + std::to_string(i) + "]"; }

json vec3_json(dvec3 v) { return {v.x, v.y, v.z}; }

// Warn's exponent s for a KHR_lights_punctual spot (docs/gltf.md): the same intensity on the axis
// and the same flux inside the outer cone. Per 2π·I, the KHR cone's smooth step
// ((cosθ − cos_o)/(cos_i − cos_o))², clamped to [0, 1], holds (1 − cos_i) + (cos_i − cos_o)/3, and
// Warn's cos^s θ holds (1 − cos_o^(s+1))/(s + 1), which falls from 1 − cos_o at s = 0 as s grows:
// solved by bisection. inner = outer gives s = 0, a flat cone.
double warn_exponent(double inner, double outer) {
  const double ci = std::cos(inner), co = std::cos(outer);
  const double target = (1.0 - ci) + (ci - co) / 3.0;
  auto flux = [co](double s) { return (1.0 - std::pow(co, s + 1.0)) / (s + 1.0); };
  double lo = 0.0, hi = 1.0;
  while (flux(hi) > target && hi < 1e6) hi *= 2.0;
  for (int i = 0; i < 100; ++i) {
    double mid = 0.5 * (lo + hi);
    (flux(mid) > target ? lo : hi) = mid;
  }
  return std::min(0.5 * (lo + hi), 1e6);
}

struct Bounds {
  dvec3 lo{std::numeric_limits<double>::infinity()}, hi{-std::numeric_limits<double>::infinity()};
  bool empty() const { return !(lo.x <= hi.x); }
  void add(dvec3 p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
};

// The translation of one file. Paths in messages are the glTF's own: "meshes[0].primitives[1].indices".
struct Translator {
  const std::string& path;
  const tinygltf::Model& model;
  GltfDocument out;
  struct Primitive {
    json mesh;      // the mesh object's data keys ({"$array": k} each), null when skipped
    Bounds bounds;  // model space
  };
  std::map<std::pair<int, int>, Primitive> primitives;  // (mesh, primitive) → its arrays
  std::map<int, json> image_refs;                       // glTF image → a texture's file value
  std::set<std::string> warned;
  Bounds world_bounds;
  std::vector<std::string> reached_from;  // per node: where the hierarchy first reached it ("" not yet)
  json camera;  // the first camera met, or null
  int width = 512, height = 512;

  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw SceneError(path + ": " + where + ": " + problem);
  }
  void warn(const std::string& where, const std::string& problem) {
    std::string w = path + ": " + where + ": " + problem;
    if (warned.insert(w).second) out.warnings.push_back(w);
  }

  template <class T>
  const T& element(const std::vector<T>& list, int index, const char* list_name, const std::string& where) const {
    if (index < 0 || size_t(index) >= list.size())
      fail(where, std::string("refers to ") + list_name + "[" + std::to_string(index) + "], and the file has " +
                      std::to_string(list.size()) + " " + list_name);
    return list[size_t(index)];
  }

  // The bytes of bufferViews[v], checked to lie inside its buffer.
  std::pair<const unsigned char*, size_t> view_bytes(int v, const std::string& where) const {
    const tinygltf::BufferView& view = element(model.bufferViews, v, "bufferViews", where);
    const std::string vw = indexed("bufferViews", size_t(v));
    const tinygltf::Buffer& buffer = element(model.buffers, view.buffer, "buffers", vw + ".buffer");
    const size_t n = buffer.data.size();
    if (view.byteOffset > n || view.byteLength > n - view.byteOffset)
      fail(vw, "bytes " + std::to_string(view.byteOffset) + " to " + std::to_string(view.byteOffset + view.byteLength) +
                   " lie outside buffers[" + std::to_string(view.buffer) + "] (" + std::to_string(n) + " bytes)");
    return {buffer.data.data() + view.byteOffset, view.byteLength};
  }

  // accessors[a] as rows of doubles, checked: its type, its bounds inside the buffer, finiteness.
  NumericArray accessor(int a, int type, const std::string& where) {
    const tinygltf::Accessor& acc = element(model.accessors, a, "accessors", where);
    const std::string aw = indexed("accessors", size_t(a));
    const int comps = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
    const int size = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    if (size <= 0) fail(aw + ".componentType", "unknown component type " + std::to_string(acc.componentType));
    if (acc.type != type) fail(where, aw + " holds " + type_name(acc.type) + " elements, expected " + type_name(type));
    if (acc.sparse.isSparse) warn(aw, "sparse accessors are not supported: its sparse values are ignored");
    NumericArray out{acc.count, size_t(comps), {}};
    const size_t element_bytes = size_t(comps) * size_t(size);
    const unsigned char* bytes = nullptr;
    size_t stride = element_bytes;
    if (acc.bufferView >= 0) {
      auto [data, length] = view_bytes(acc.bufferView, aw + ".bufferView");
      const tinygltf::BufferView& view = model.bufferViews[size_t(acc.bufferView)];
      if (view.byteStride != 0) stride = view.byteStride;
      if (stride < element_bytes)
        fail(indexed("bufferViews", size_t(acc.bufferView)) + ".byteStride",
             std::to_string(stride) + " is less than an element of " + aw + " (" + std::to_string(element_bytes) +
                 " bytes)");
      if (acc.count > 0 && (acc.byteOffset > length || element_bytes > length - acc.byteOffset ||
                            acc.count - 1 > (length - acc.byteOffset - element_bytes) / stride))
        fail(aw, std::to_string(acc.count) + " elements of " + std::to_string(element_bytes) + " bytes from byte " +
                     std::to_string(acc.byteOffset) + " overrun bufferViews[" + std::to_string(acc.bufferView) + "] (" +
                     std::to_string(length) + " bytes)");
      bytes = data + acc.byteOffset;
    } else if (acc.count > kMaxZeroElements) {
      fail(aw + ".count", std::to_string(acc.count) + " elements without a bufferView is more than lumen takes");
    }
    out.values.assign(acc.count * size_t(comps), 0.0);  // no bufferView: zeros (glTF 2.0, §5.1)
    if (!bytes) return out;
    for (size_t i = 0; i < acc.count; ++i)
      for (int c = 0; c < comps; ++c) {
        double x = read_component(bytes + i * stride + size_t(c) * size_t(size), acc.componentType, acc.normalized);
        if (!std::isfinite(x)) fail(aw, "element " + std::to_string(i) + " is not a finite number");
        out.values[i * size_t(comps) + size_t(c)] = x;
      }
    return out;
  }

  json add_array(NumericArray a) {
    out.arrays.push_back(std::move(a));
    return {{"$array", out.arrays.size() - 1}};
  }

  // The vertex indices of a primitive's triangles (glTF 2.0, §3.7.2.1: lists, strips and fans).
  std::vector<uint32_t> triangle_corners(const tinygltf::Primitive& prim, int mode, size_t vertex_count,
                                         const std::string& where) {
    std::vector<uint32_t> ids;
    if (prim.indices >= 0) {
      const std::string iw = where + ".indices";
      NumericArray idx = accessor(prim.indices, TINYGLTF_TYPE_SCALAR, iw);
      const int type = model.accessors[size_t(prim.indices)].componentType;
      if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        fail(iw, "indices must be unsigned integers, got component type " + std::to_string(type));
      for (size_t i = 0; i < idx.values.size(); ++i) {
        if (idx.values[i] >= double(vertex_count))
          fail(iw, "element " + std::to_string(i) + " is vertex " + std::to_string(uint64_t(idx.values[i])) +
                       ", out of range (POSITION has " + std::to_string(vertex_count) + " vertices)");
        ids.push_back(uint32_t(idx.values[i]));
      }
    } else {
      for (size_t i = 0; i < vertex_count; ++i) ids.push_back(uint32_t(i));
    }
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      if (ids.size() % 3 != 0)
        fail(where, std::to_string(ids.size()) + " vertex indices for a triangle list: not a multiple of 3");
      return ids;
    }
    std::vector<uint32_t> tris;
    for (size_t i = 0; i + 2 < ids.size(); ++i) {
      if (mode == TINYGLTF_MODE_TRIANGLE_STRIP)  // every other triangle reversed, to keep the winding
        tris.insert(tris.end(), {ids[i], ids[i + 1 + i % 2], ids[i + 2 - i % 2]});
      else  // a fan around the first vertex
        tris.insert(tris.end(), {ids[i + 1], ids[i + 2], ids[0]});
    }
    return tris;
  }

  // meshes[m].primitives[p] as lumen mesh data: positions, triangles, normals and UVs (TEXCOORD_0,
  // v flipped: glTF's (0, 0) is the image's top-left corner, lumen's its bottom-left).
  const Primitive& primitive(int m, int p) {
    auto found = primitives.find({m, p});
    if (found != primitives.end()) return found->second;
    Primitive& result = primitives[{m, p}];
    const tinygltf::Primitive& prim = model.meshes[size_t(m)].primitives[size_t(p)];
    const std::string where = indexed("meshes", size_t(m)) + "." + indexed("primitives", size_t(p));
    const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      warn(where, "mode " + std::to_string(mode) + " (points or lines) is not supported: not drawn");
      return result;
    }
    auto attribute = [&](const char* name) {
      auto it = prim.attributes.find(name);
      return it == prim.attributes.end() ? -1 : it->second;
    };
    if (attribute("POSITION") < 0) {
      warn(where, "has no POSITION attribute: not drawn");
      return result;
    }
    if (attribute("COLOR_0") >= 0) warn(where + ".attributes.COLOR_0", "vertex colours are not supported: ignored");
    if (!prim.targets.empty()) warn(where + ".targets", "morph targets are not supported: the base shape is drawn");
    NumericArray positions = accessor(attribute("POSITION"), TINYGLTF_TYPE_VEC3, where + ".attributes.POSITION");
    const size_t n = positions.rows;
    auto per_vertex = [&](const char* name, int type) {
      NumericArray a;
      if (attribute(name) < 0) return a;
      const std::string aw = where + ".attributes." + name;
      a = accessor(attribute(name), type, aw);
      if (a.rows != n) fail(aw, std::to_string(a.rows) + " elements for " + std::to_string(n) + " positions");
      return a;
    };
    NumericArray normals = per_vertex("NORMAL", TINYGLTF_TYPE_VEC3), uvs = per_vertex("TEXCOORD_0", TINYGLTF_TYPE_VEC2);
    for (size_t i = 1; i < uvs.values.size(); i += 2) uvs.values[i] = 1.0 - uvs.values[i];
    std::vector<uint32_t> corners = triangle_corners(prim, mode, n, where);
    for (size_t i = 0; i < n; ++i)
      result.bounds.add(dvec3(positions.values[3 * i], positions.values[3 * i + 1], positions.values[3 * i + 2]));
    if (normals.rows == 0) {
      // No normals: flat ones (glTF 2.0, §3.7.2.1), each triangle with vertices of its own.
      NumericArray flat_p{corners.size(), 3, {}}, flat_n{corners.size(), 3, {}};
      NumericArray flat_uv{uvs.rows ? corners.size() : 0, 2, {}};
      const std::vector<double>& xyz = positions.values;
      for (size_t t = 0; t + 2 < corners.size(); t += 3) {
        dvec3 v[3];
        for (int k = 0; k < 3; ++k) v[k] = dvec3(xyz[3 * corners[t + k]], xyz[3 * corners[t + k] + 1], xyz[3 * corners[t + k] + 2]);
        dvec3 face = glm::cross(v[1] - v[0], v[2] - v[0]);
        double len = glm::length(face);
        face = len > 0.0 ? face / len : dvec3(0.0);  // zero: lumen falls back to the face normal
        for (int k = 0; k < 3; ++k) {
          flat_p.values.insert(flat_p.values.end(), {v[k].x, v[k].y, v[k].z});
          flat_n.values.insert(flat_n.values.end(), {face.x, face.y, face.z});
          if (uvs.rows)
            flat_uv.values.insert(flat_uv.values.end(), {uvs.values[2 * corners[t + k]], uvs.values[2 * corners[t + k] + 1]});
          corners[t + k] = uint32_t(t + k);
        }
      }
      positions = std::move(flat_p);
      normals = std::move(flat_n);
      uvs = std::move(flat_uv);
    }
    NumericArray triangles{corners.size() / 3, 3, std::vector<double>(corners.begin(), corners.end())};
    result.mesh = {{"vertices", add_array(std::move(positions))}, {"indices", add_array(std::move(triangles))},
                   {"normals", add_array(std::move(normals))}};
    if (uvs.rows) result.mesh["uvs"] = add_array(std::move(uvs));
    return result;
  }

  // A texture's file value: a path (an external image tinygltf did not read, so that lumen's
  // own message names it) or {"$image": k}.
  json image(int i, const std::string& where) {
    auto found = image_refs.find(i);
    if (found != image_refs.end()) return found->second;
    const tinygltf::Image& img = element(model.images, i, "images", where);
    const std::string iw = indexed("images", size_t(i));
    std::vector<unsigned char> bytes = img.image;
    if (img.bufferView >= 0) {
      auto [data, length] = view_bytes(img.bufferView, iw + ".bufferView");
      bytes.assign(data, data + length);
    }
    json ref;
    if (!bytes.empty()) {
      out.images.push_back({path + ": " + iw, std::move(bytes)});
      ref = {{"$image", out.images.size() - 1}};
    } else if (!img.uri.empty() && img.uri.rfind("data:", 0) != 0) {
      ref = img.uri;
    } else {
      fail(iw, "holds no image data");
    }
    return image_refs[i] = ref;
  }

  // The base colour texture as a lumen texture object scaled by `scale` (glTF 2.0, §3.9.2, §3.8).
  json base_colour_texture(const tinygltf::TextureInfo& info, const dvec3& scale, const std::string& where) {
    const tinygltf::Texture& tex = element(model.textures, info.index, "textures", where + ".index");
    const std::string tw = indexed("textures", size_t(info.index));
    if (tex.source < 0) {
      warn(tw, "has no source image (only an extension's): not used");
      return nullptr;
    }
    if (info.texCoord != 0)
      warn(where + ".texCoord", "TEXCOORD_" + std::to_string(info.texCoord) + " is not supported: TEXCOORD_0 is used");
    json t = {{"texture", image(tex.source, tw + ".source")}, {"srgb", true}, {"scale", vec3_json(scale)},
              {"wrap", "repeat"}, {"filter", "trilinear"}};
    if (tex.sampler >= 0) {
      const tinygltf::Sampler& s = element(model.samplers, tex.sampler, "samplers", tw + ".sampler");
      const std::string sw = indexed("samplers", size_t(tex.sampler));
      if (s.wrapS != s.wrapT) warn(sw, "wrapS and wrapT differ: lumen uses wrapS for both");
      if (s.wrapS == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT)
        warn(sw + ".wrapS", "MIRRORED_REPEAT is not supported: REPEAT is used");
      if (s.wrapS == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) t["wrap"] = "clamp";
      if (s.minFilter == TINYGLTF_TEXTURE_FILTER_NEAREST) t["filter"] = "nearest";
      if (s.minFilter == TINYGLTF_TEXTURE_FILTER_LINEAR) t["filter"] = "bilinear";
    }
    return t;
  }

  double unit_factor(double x, const std::string& where) const {
    if (!(x >= 0.0 && x <= 1.0)) fail(where, "must be in [0, 1], got " + show(x));
    return x;
  }

  // materials[index] (or the default material, index −1) as a lumen microfacet material
  // (docs/gltf.md): GGX with α = roughness², Smith G, Schlick's F with
  // F0 = lerp(0.04, baseColor, metallic), kd = (1 − metallic)·baseColor. Returns its name.
  std::string material(int index, bool& two_sided, const std::string& where) {
    tinygltf::Material mat;
    std::string key = "default";
    if (index >= 0) {
      mat = element(model.materials, index, "materials", where);
      key = indexed("materials", size_t(index));
    }
    two_sided = mat.doubleSided;
    json& materials = out.scene["materials"];
    if (materials.contains(key)) return key;
    const std::string pw = key + ".pbrMetallicRoughness";
    const tinygltf::PbrMetallicRoughness& pbr = mat.pbrMetallicRoughness;
    if (pbr.baseColorFactor.size() != 4) fail(pw + ".baseColorFactor", "must hold 4 numbers");
    dvec3 base;
    for (int c = 0; c < 3; ++c)
      base[c] = unit_factor(pbr.baseColorFactor[size_t(c)], pw + indexed(".baseColorFactor", size_t(c)));
    const double metallic = unit_factor(pbr.metallicFactor, pw + ".metallicFactor");
    const double roughness = unit_factor(pbr.roughnessFactor, pw + ".roughnessFactor");
    const dvec3 kd = (1.0 - metallic) * base, f0 = glm::mix(dvec3(0.04), base, metallic);
    // Schlick's F0 given as lumen's index: F0 = ((η − 1)/(η + 1))², so η = (1 + √F0)/(1 − √F0);
    // F0 is kept below 1 − 1e-6, where η stays finite.
    dvec3 ior;
    for (int c = 0; c < 3; ++c) {
      double r = std::sqrt(std::min(f0[c], 1.0 - 1e-6));
      ior[c] = (1.0 + r) / (1.0 - r);
    }
    json m = {{"model", "microfacet"}, {"distribution", "ggx"}, {"geometry", "smith"}, {"form", "normalized"},
              {"fresnel", "schlick"}, {"roughness", roughness * roughness}, {"kd", vec3_json(kd)}, {"ks", 1.0},
              {"ior", vec3_json(ior)}};
    if (pbr.baseColorTexture.index >= 0) {
      json t = base_colour_texture(pbr.baseColorTexture, kd, pw + ".baseColorTexture");
      if (!t.is_null()) m["kd"] = t;
      if (!t.is_null() && metallic > 0.0)
        warn(pw + ".baseColorTexture",
             "colours the diffuse part only: F0 = lerp(0.04, baseColorFactor, metallic) does not follow it");
    }
    dvec3 emission(0.0);
    for (size_t c = 0; c < std::min<size_t>(3, mat.emissiveFactor.size()); ++c)
      emission[int(c)] = unit_factor(mat.emissiveFactor[c], key + indexed(".emissiveFactor", c));
    auto strength = mat.extensions.find("KHR_materials_emissive_strength");
    if (strength != mat.extensions.end() && strength->second.Has("emissiveStrength")) {
      double s = strength->second.Get("emissiveStrength").GetNumberAsDouble();
      if (!(s >= 0.0 && std::isfinite(s)))
        fail(key + ".extensions.KHR_materials_emissive_strength.emissiveStrength", "must be ≥ 0, got " + show(s));
      emission *= s;
    }
    if (emission != dvec3(0.0)) m["emission"] = vec3_json(emission);
    for (const auto& [name, used] : {std::pair<const char*, bool>{"metallicRoughnessTexture",
                                                                   pbr.metallicRoughnessTexture.index >= 0},
                                     {"normalTexture", mat.normalTexture.index >= 0},
                                     {"occlusionTexture", mat.occlusionTexture.index >= 0},
                                     {"emissiveTexture", mat.emissiveTexture.index >= 0}})
      if (used) warn(key + "." + name, "not supported: ignored");
    if (mat.alphaMode != "OPAQUE") warn(key + ".alphaMode", mat.alphaMode + " is not supported: drawn opaque");
    materials[key] = m;
    return key;
  }

  // A node's own transform: its matrix (column-major) or T·R·S (glTF 2.0, §3.5.2).
  dmat4 local_transform(const tinygltf::Node& node, const std::string& where) const {
    if (!node.matrix.empty()) {
      if (node.matrix.size() != 16) fail(where + ".matrix", "must hold 16 numbers");
      dmat4 m;
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[size_t(4 * c + r)];
      if (m[0][3] != 0.0 || m[1][3] != 0.0 || m[2][3] != 0.0 || m[3][3] != 1.0)
        fail(where + ".matrix", "is not affine: its last row must be [0, 0, 0, 1]");
      return m;
    }
    auto numbers = [&](const std::vector<double>& v, size_t n, const char* name) {
      if (!v.empty() && v.size() != n) fail(where + "." + name, "must hold " + std::to_string(n) + " numbers");
      return !v.empty();
    };
    dmat4 t(1.0), r(1.0), s(1.0);
    if (numbers(node.translation, 3, "translation"))
      t[3] = glm::dvec4(node.translation[0], node.translation[1], node.translation[2], 1.0);
    if (numbers(node.rotation, 4, "rotation")) {
      glm::dquat q(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);  // stored x, y, z, w
      if (!(glm::length(q) > 0.0)) fail(where + ".rotation", "must not be the zero quaternion");
      r = glm::mat4_cast(glm::normalize(q));
    }
    if (numbers(node.scale, 3, "scale")) s = glm::scale(dmat4(1.0), dvec3(node.scale[0], node.scale[1], node.scale[2]));
    return t * r * s;
  }

  static json rows(const dmat4& m) {
    json out = json::array();
    for (int r = 0; r < 4; ++r) out.push_back({m[0][r], m[1][r], m[2][r], m[3][r]});
    return out;
  }

  // KHR_lights_punctual light `index`, placed by its node (it shines down the node's −z).
  json light(int index, const dmat4& world, const std::string& where) {
    const tinygltf::Light& l = element(model.lights, index, "KHR_lights_punctual lights", where);
    const std::string lw = "extensions.KHR_lights_punctual." + indexed("lights", size_t(index));
    dvec3 colour(1.0);
    if (!l.color.empty()) {
      if (l.color.size() != 3) fail(lw + ".color", "must hold 3 numbers");
      for (int c = 0; c < 3; ++c)
        if (!(l.color[size_t(c)] >= 0.0))
          fail(lw + indexed(".color", size_t(c)), "must be ≥ 0, got " + show(l.color[size_t(c)]));
      colour = dvec3(l.color[0], l.color[1], l.color[2]);
    }
    if (!(l.intensity >= 0.0)) fail(lw + ".intensity", "must be ≥ 0, got " + show(l.intensity));
    const dvec3 position(world[3]), direction = glm::normalize(dmat3(world) * dvec3(0, 0, -1));
    if (l.range > 0.0 && l.type != "directional")
      warn(lw + ".range", "a cut-off distance is not supported: the light falls off as 1/d² without one");
    // Candela → intensity and lux → irradiance one to one (docs/gltf.md).
    const json value = vec3_json(colour * l.intensity);
    if (l.type == "point") return {{"type", "point"}, {"position", vec3_json(position)}, {"intensity", value}};
    if (l.type == "directional")
      return {{"type", "directional"}, {"direction", vec3_json(direction)}, {"irradiance", value}};
    if (l.type != "spot") fail(lw + ".type", "unknown light type \"" + l.type + "\" (expected point, spot or directional)");
    const double inner = l.spot.innerConeAngle, outer = l.spot.outerConeAngle;
    if (!(outer > 0.0 && outer <= kPi / 2)) fail(lw + ".spot.outerConeAngle", "must be in (0, π/2], got " + show(outer));
    if (!(inner >= 0.0 && inner < outer))
      fail(lw + ".spot.innerConeAngle", "must be in [0, outerConeAngle), got " + show(inner));
    return {{"type", "spot"}, {"position", vec3_json(position)}, {"direction", vec3_json(direction)}, {"intensity", value},
            {"cutoff_deg", outer * 180.0 / kPi}, {"exponent", warn_exponent(inner, outer)}};
  }

  // cameras[index], placed by its node (it looks down the node's −z, with +y up).
  void first_camera(int index, const dmat4& world, const std::string& where) {
    const tinygltf::Camera& c = element(model.cameras, index, "cameras", where);
    const std::string cw = indexed("cameras", size_t(index));
    if (c.type != "perspective") {
      warn(cw, "\"" + c.type + "\" cameras are not supported: the default framing is used");
      return;
    }
    const tinygltf::PerspectiveCamera& p = c.perspective;
    if (!(p.yfov >= kMinFovDeg * kPi / 180.0 && p.yfov < kPi))
      fail(cw + ".perspective.yfov", "must be in [" + show(kMinFovDeg * kPi / 180.0) + ", π) radians, got " + show(p.yfov));
    if (!(p.znear > 0.0)) fail(cw + ".perspective.znear", "must be > 0, got " + show(p.znear));
    if (!(p.zfar == 0.0 || p.zfar > p.znear))
      fail(cw + ".perspective.zfar", "must be greater than znear, got " + show(p.zfar));
    if (!(p.aspectRatio >= 0.0 && p.aspectRatio <= 1e4))
      fail(cw + ".perspective.aspectRatio", "must be in (0, 1e4], got " + show(p.aspectRatio));
    // Its axes through the node's transform: none where that squashes them (a scale of 0).
    const dvec3 eye(world[3]), axis = dmat3(world) * dvec3(0, 0, -1), up_axis = dmat3(world) * dvec3(0, 1, 0);
    const double det = glm::determinant(dmat3(world));
    if (!(std::fabs(det) >= 1e-30) || !std::isfinite(det) || !(glm::length(glm::cross(axis, up_axis)) > 0.0)) {
      warn(where, "its node's transform is singular (a scale of 0?): the default framing is used");
      return;
    }
    const dvec3 forward = glm::normalize(axis);
    camera = {{"eye", vec3_json(eye)}, {"target", vec3_json(eye + forward)},
              {"up", vec3_json(glm::normalize(up_axis))},
              {"fov_deg", p.yfov * 180.0 / kPi}, {"near", p.znear}};
    if (p.zfar > 0.0) camera["far"] = p.zfar;
    // The longer side 512 pixels; the shorter from the aspect ratio (width / height).
    if (p.aspectRatio >= 1.0) height = std::max(1, int(std::lround(512.0 / p.aspectRatio)));
    else if (p.aspectRatio > 0.0) width = std::max(1, int(std::lround(512.0 * p.aspectRatio)));
  }

  void node(int n, const dmat4& parent, std::vector<bool>& on_path, const std::string& where, int depth = 1) {
    const tinygltf::Node& nd = element(model.nodes, n, "nodes", where);
    const std::string nw = indexed("nodes", size_t(n));
    if (on_path[size_t(n)]) fail(nw, "is its own ancestor: the node hierarchy has a cycle");
    // (a node met twice would be instanced once per path: twice as many at every such level)
    if (!reached_from[size_t(n)].empty())
      fail(nw, "is reached from " + reached_from[size_t(n)] + " and from " + where +
                   ": a glTF node has one parent at most (glTF 2.0, 3.5.3), and is in a scene once");
    reached_from[size_t(n)] = where;
    if (depth > kMaxNodeDepth) fail(nw, "lies deeper than " + std::to_string(kMaxNodeDepth) + " levels of the node hierarchy");
    on_path[size_t(n)] = true;
    const dmat4 world = parent * local_transform(nd, nw);
    if (nd.skin >= 0) warn(nw + ".skin", "skins are not supported: the mesh is drawn in its bind pose");
    if (nd.mesh >= 0) {
      const tinygltf::Mesh& mesh = element(model.meshes, nd.mesh, "meshes", nw + ".mesh");
      const double det = glm::determinant(dmat3(world));
      if (!(std::fabs(det) >= 1e-30) || !std::isfinite(det)) {
        warn(nw, "its transform is singular (a scale of 0?): its mesh is not drawn");
      } else {
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
          const std::string pw = indexed("meshes", size_t(nd.mesh)) + "." + indexed("primitives", p);
          bool two_sided = false;
          std::string mat = material(mesh.primitives[p].material, two_sided, pw + ".material");
          const Primitive& prim = primitive(nd.mesh, int(p));
          if (prim.mesh.is_null()) continue;
          json object = prim.mesh;
          object.update({{"type", "mesh"}, {"name", nw + " " + pw}, {"material", mat}, {"two_sided", two_sided},
                         {"transform", rows(world)}});
          out.scene["objects"].push_back(object);
          for (int k = 0; k < 8; ++k)
            world_bounds.add(dvec3(world * glm::dvec4(k & 1 ? prim.bounds.hi.x : prim.bounds.lo.x,
                                                      k & 2 ? prim.bounds.hi.y : prim.bounds.lo.y,
                                                      k & 4 ? prim.bounds.hi.z : prim.bounds.lo.z, 1.0)));
        }
      }
    }
    if (nd.camera >= 0 && camera.is_null()) first_camera(nd.camera, world, nw + ".camera");
    auto ext = nd.extensions.find("KHR_lights_punctual");
    if (ext != nd.extensions.end() && ext->second.Has("light")) {
      const tinygltf::Value& v = ext->second.Get("light");
      if (!v.IsNumber()) fail(nw + ".extensions.KHR_lights_punctual.light", "must be an index");
      out.scene["lights"].push_back(light(v.GetNumberAsInt(), world, nw + ".extensions.KHR_lights_punctual.light"));
    }
    for (size_t c = 0; c < nd.children.size(); ++c)
      node(nd.children[c], world, on_path, nw + indexed(".children", c), depth + 1);
    on_path[size_t(n)] = false;
  }

  void unsupported_features() {
    static const std::set<std::string> supported = {"KHR_lights_punctual", "KHR_materials_emissive_strength"};
    for (const std::string& e : model.extensionsUsed)
      if (!supported.count(e)) {
        bool required = std::find(model.extensionsRequired.begin(), model.extensionsRequired.end(), e) !=
                        model.extensionsRequired.end();
        warn("extensionsUsed", "\"" + e + "\" is not supported" +
                                   (required ? " (the file requires it): the scene may look wrong" : ": ignored"));
      }
    if (!model.animations.empty())
      warn("animations", std::to_string(model.animations.size()) + " animation(s) not supported: the scene is drawn at rest");
    if (!model.skins.empty())
      warn("skins", std::to_string(model.skins.size()) + " skin(s) not supported: meshes are drawn in their bind pose");
  }

  // Without a camera in the file: the bounding sphere of the scene, seen from +z (the front of a
  // glTF asset) with lumen's default 40° field of view, filling the image's height.
  json default_camera() const {
    dvec3 centre(0.0);
    double radius = 1.0;
    if (!world_bounds.empty()) {
      centre = 0.5 * (world_bounds.lo + world_bounds.hi);
      radius = std::max(0.5 * glm::length(world_bounds.hi - world_bounds.lo), 1e-6);
    }
    const double distance = radius / std::sin(20.0 * kPi / 180.0);
    return {{"eye", vec3_json(centre + dvec3(0, 0, distance))}, {"target", vec3_json(centre)}, {"fov_deg", 40.0},
            {"near", 0.5 * (distance - radius)}, {"far", 2.0 * (distance + radius)}};
  }

  void run() {
    out.scene = {{"materials", json::object()}, {"objects", json::array()}, {"lights", json::array()}};
    unsupported_features();
    std::vector<int> roots;
    std::string roots_where = "nodes";
    if (!model.scenes.empty()) {
      const int s = model.defaultScene >= 0 ? model.defaultScene : 0;
      roots = element(model.scenes, s, "scenes", "scene").nodes;
      roots_where = indexed("scenes", size_t(s)) + ".nodes";
    } else {  // no scenes: every node that is nobody's child
      std::vector<bool> child(model.nodes.size(), false);
      for (const tinygltf::Node& nd : model.nodes)
        for (int c : nd.children)
          if (c >= 0 && size_t(c) < child.size()) child[size_t(c)] = true;
      for (size_t i = 0; i < child.size(); ++i)
        if (!child[i]) roots.push_back(int(i));
    }
    std::vector<bool> on_path(model.nodes.size(), false);
    reached_from.assign(model.nodes.size(), std::string());
    for (size_t i = 0; i < roots.size(); ++i) node(roots[i], dmat4(1.0), on_path, indexed(roots_where, i));
    if (camera.is_null()) {
      camera = default_camera();
    } else if (!camera.contains("far")) {  // an infinite projection: far enough for the whole scene
      const dvec3 eye(camera["eye"][0].get<double>(), camera["eye"][1].get<double>(), camera["eye"][2].get<double>());
      double reach = 1.0;
      if (!world_bounds.empty())
        reach = glm::length(eye - 0.5 * (world_bounds.lo + world_bounds.hi)) +
                glm::length(world_bounds.hi - world_bounds.lo);
      camera["far"] = std::max(2.0 * reach, 2.0 * camera["near"].get<double>());
    }
    out.scene["camera"] = camera;
    out.scene["image"] = {{"width", width}, {"height", height}};
    // No lights in the file: a directional light from the camera, E⊥ = π, under which a white
    // Lambertian surface facing the camera shows its base colour (kd/π · π).
    if (out.scene["lights"].empty()) {
      dvec3 eye, target;
      for (int c = 0; c < 3; ++c) {
        eye[c] = camera["eye"][size_t(c)].get<double>();
        target[c] = camera["target"][size_t(c)].get<double>();
      }
      out.scene["lights"].push_back({{"type", "directional"}, {"direction", vec3_json(target - eye)}, {"irradiance", kPi},
                                     {"name", "default light (the file has none)"}});
    }
  }
};

}  // namespace

GltfDocument read_gltf(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw SceneError(path + ": cannot open the glTF file");
  char magic[4] = {0};
  std::ifstream(path, std::ios::binary).read(magic, 4);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_encoded_image, nullptr);
  loader.SetFsCallbacks({&regular_file_exists, &tinygltf::ExpandFilePath, &read_regular_file, &tinygltf::WriteWholeFile,
                         nullptr});
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    ok = std::memcmp(magic, "glTF", 4) == 0 ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                                            : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  } catch (const std::exception& e) {
    err = e.what();
  }
  auto lines = [](std::string s) {
    std::vector<std::string> out;
    size_t start = 0;
    for (size_t end; (end = s.find('\n', start)) != std::string::npos || start < s.size(); start = end + 1) {
      if (end == std::string::npos) end = s.size();
      if (end > start) out.push_back(s.substr(start, end - start));
    }
    return out;
  };
  if (!ok) {
    std::string why;
    for (const std::string& l : lines(err)) why += (why.empty() ? "" : "; ") + l;
    throw SceneError(path + ": not a valid glTF file: " + (why.empty() ? "tinygltf could not read it" : why));
  }
  Translator t{path, model};
  for (const std::string& l : lines(warn)) t.out.warnings.push_back(path + ": " + l);
  if (model.asset.version.rfind("2.", 0) != 0)
    throw SceneError(path + ": asset.version: \"" + model.asset.version + "\" is not glTF 2.x");
  t.run();
  return std::move(t.out);
}

}  // namespace lumen
