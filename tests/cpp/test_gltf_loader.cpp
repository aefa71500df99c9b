// glTF files → lumen scene documents (gltf_loader.h) and Scenes: the mapping of docs/gltf.md in
// numbers (units of the lights, the spot's exponent, F0 and α of the materials, UVs, flat normals,
// the node hierarchy), checked on a small .gltf written here with its buffer as a data URI.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lumen/errors.h"
#include "lumen/gltf_loader.h"
#include "lumen/scene_loader.h"

using namespace lumen;
using nlohmann::json;

namespace {

std::string base64(const std::vector<unsigned char>& in) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    const size_t n = std::min<size_t>(3, in.size() - i);
    unsigned v = unsigned(in[i]) << 16 | (n > 1 ? unsigned(in[i + 1]) << 8 : 0u) | (n > 2 ? unsigned(in[i + 2]) : 0u);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += n > 1 ? table[(v >> 6) & 63] : '=';
    out += n > 2 ? table[v & 63] : '=';
  }
  return out;
}

// One triangle without normals, with UVs; a parent node (translation) over a child (scale) that
// holds it; a point, a spot and a directional light; one material.
json triangle_gltf() {
  const float data[] = {0, 0, 0, 1, 0, 0, 0, 1, 0,   // POSITION
                        0.25f, 0.0f, 1, 0, 0, 1};    // TEXCOORD_0
  std::vector<unsigned char> bytes(sizeof data);
  std::memcpy(bytes.data(), data, sizeof data);
  const double half = std::sqrt(0.5);
  return {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bytes.size()}, {"uri", "data:application/octet-stream;base64," + base64(bytes)}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}}, {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 24}}}},
      {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                     {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC2"}}}},
      {"materials", {{{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1.0, 1.0}}, {"metallicFactor", 0.5},
                                                 {"roughnessFactor", 0.6}}}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}, {"TEXCOORD_0", 1}}}, {"material", 0}}}}}}},
      {"extensionsUsed", {"KHR_lights_punctual"}},
      {"extensions", {{"KHR_lights_punctual", {{"lights", {
          {{"type", "point"}, {"color", {1.0, 0.5, 0.25}}, {"intensity", 8.0}},
          {{"type", "spot"}, {"intensity", 2.0}, {"spot", {{"innerConeAngle", 0.3}, {"outerConeAngle", 0.6}}}},
          {{"type", "directional"}, {"intensity", 3.0}}}}}}}},
      {"nodes", {{{"translation", {1.0, 2.0, 3.0}}, {"children", {1}}},
                 {{"scale", {2.0, 2.0, 2.0}}, {"mesh", 0}},
                 {{"translation", {0.0, 4.0, 0.0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
                 // turned −90° about x: −z becomes −y (down)
                 {{"rotation", {-half, 0.0, 0.0, half}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}},
                 {{"rotation", {-half, 0.0, 0.0, half}}, {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}}}},
      {"scenes", {{{"nodes", {0, 2, 3, 4}}}}},
      {"scene", 0}};
}

std::string write(const json& doc, const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() / "lumen_test_gltf";
  std::filesystem::create_directories(dir);
  std::string path = (dir / name).string();
  std::ofstream(path) << doc.dump();
  return path;
}

vec3 v3(const json& j) { return vec3(j[0].get<float>(), j[1].get<float>(), j[2].get<float>()); }

}  // namespace

TEST(GltfLoader, LightsKeepTheirUnitsAndCones) {
  GltfDocument g = read_gltf(write(triangle_gltf(), "lights.gltf"));
  const json& lights = g.scene["lights"];
  ASSERT_EQ(lights.size(), 3u);
  // Candela → W/sr and lux → W/m² one to one, times the colour.
  EXPECT_EQ(lights[0]["type"], "point");
  EXPECT_EQ(v3(lights[0]["intensity"]), vec3(8.0f, 4.0f, 2.0f));
  EXPECT_EQ(v3(lights[0]["position"]), vec3(0.0f, 4.0f, 0.0f));
  EXPECT_EQ(lights[1]["type"], "spot");
  EXPECT_NEAR(lights[1]["cutoff_deg"].get<double>(), 0.6 * 180.0 / M_PI, 1e-12);
  // Warn's exponent keeps the flux inside the outer cone: (1 − cos_o^(s+1))/(s+1) =
  // (1 − cos_i) + (cos_i − cos_o)/3.
  const double s = lights[1]["exponent"].get<double>(), co = std::cos(0.6), ci = std::cos(0.3);
  EXPECT_NEAR((1.0 - std::pow(co, s + 1.0)) / (s + 1.0), (1.0 - ci) + (ci - co) / 3.0, 1e-12);
  EXPECT_GT(s, 1.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(v3(lights[1]["direction"])[k], vec3(0, -1, 0)[k], 1e-6);
  EXPECT_EQ(lights[2]["type"], "directional");
  EXPECT_EQ(v3(lights[2]["irradiance"]), vec3(3.0f));
}

TEST(GltfLoader, MaterialIsGgxWithSchlickF0) {
  Scene scene = load_scene_file(write(triangle_gltf(), "material.gltf"));
  ASSERT_EQ(scene.materials.size(), 1u);
  const Material& m = scene.materials[0];
  const auto* mf = std::get_if<Microfacet>(&m.model);
  ASSERT_NE(mf, nullptr);
  EXPECT_EQ(mf->distribution, Microfacet::Distribution::ggx);
  EXPECT_EQ(mf->geometry, Microfacet::Geometry::smith);
  EXPECT_EQ(mf->form, Microfacet::Form::normalized);
  EXPECT_FLOAT_EQ(mf->roughness, 0.36f);  // α = roughness²
  EXPECT_EQ(m.fresnel.kind, FresnelTerm::Kind::dielectric_schlick);
  const vec3 base(0.5f, 0.25f, 1.0f);
  for (int c = 0; c < 3; ++c) {
    EXPECT_FLOAT_EQ(m.kd[c], 0.5f * base[c]);  // (1 − metallic)·baseColor
    EXPECT_NEAR(m.fresnel.eval_rgb(1.0f)[c], 0.5f * 0.04f + 0.5f * base[c], 2e-6f);  // F0 = lerp(0.04, base, m)
    EXPECT_NEAR(m.fresnel.eval_rgb(0.0f)[c], 1.0f, 1e-6f);                           // grazing: 1
  }
  EXPECT_FLOAT_EQ(m.ks.x, 1.0f);
}

TEST(GltfLoader, FlatNormalsFlippedUvsAndTheNodeHierarchy) {
  Scene scene = load_scene_file(write(triangle_gltf(), "mesh.gltf"));
  ASSERT_EQ(scene.objects.size(), 1u);
  const Object& o = scene.objects[0];
  ASSERT_TRUE(o.mesh);
  ASSERT_EQ(o.mesh->positions.size(), 3u);
  for (const vec3& n : o.mesh->normals) EXPECT_EQ(n, vec3(0, 0, 1));  // the face normal
  EXPECT_EQ(o.mesh->uvs[0], vec2(0.25f, 1.0f));                     // glTF v = 0 is the top
  EXPECT_EQ(o.mesh->uvs[1], vec2(1.0f, 1.0f));
  EXPECT_EQ(o.mesh->uvs[2], vec2(0.0f, 0.0f));
  // world = parent (translate 1, 2, 3) · child (scale 2)
  EXPECT_EQ(vec3(o.world_from_model * vec4(1, 0, 0, 1)), vec3(3, 2, 3));
  EXPECT_FALSE(o.two_sided);
  EXPECT_TRUE(scene.warnings.empty());
}

TEST(GltfLoader, ErrorsNameTheFileAndTheGltfPath) {
  json doc = triangle_gltf();
  doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 5;
  const std::string path = write(doc, "bad.gltf");
  try {
    read_gltf(path);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": meshes[0].primitives[0].attributes.POSITION: refers to accessors[5], and the file has 2 accessors");
  }
  EXPECT_TRUE(is_gltf_path("a/b.GLB"));
  EXPECT_FALSE(is_gltf_path("a/b.json"));
}
