// Scene documents → Scene (scene_loader.h): defaults, transforms, error messages naming the JSON
// path, warnings for unknown keys, and a real OBJ mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>
#include <unistd.h>

#include "lumen/errors.h"
#include "lumen/scene_loader.h"

using namespace lumen;
using nlohmann::json;

namespace {

json minimal() {
  return json::parse(R"({
    "camera": {"eye": [0, 0, 5], "target": [0, 0, 0]},
    "materials": {"grey": {"model": "lambert"}},
    "objects": [{"type": "rectangle", "material": "grey"}]
  })");
}

// The SceneError message for `doc`, or "" when it loads.
std::string error_of(const json& doc) {
  try {
    load_scene(doc, "test.json", "");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

vec3 apply(const mat4& m, vec3 p) { return vec3(m * vec4(p, 1.0f)); }

void expect_vec_near(vec3 a, vec3 b, float eps, const char* what) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], eps) << what << " component " << k;
}

bool any_contains(const std::vector<std::string>& v, const std::string& s) {
  for (const std::string& x : v)
    if (x.find(s) != std::string::npos) return true;
  return false;
}

std::string meshes_dir() { return std::string(LUMEN_SOURCE_DIR) + "/../shared/meshes"; }

}  // namespace

TEST(SceneLoader, Defaults) {
  Scene s = load_scene(minimal(), "test.json", "");
  EXPECT_EQ(s.source, "test.json");
  EXPECT_EQ(s.camera.eye, vec3(0, 0, 5));
  EXPECT_EQ(s.camera.target, vec3(0));
  EXPECT_EQ(s.camera.up, vec3(0, 1, 0));
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 40.0f);
  EXPECT_FALSE(s.camera.fov_axis_x);
  EXPECT_FLOAT_EQ(s.camera.near, 0.01f);
  EXPECT_FLOAT_EQ(s.camera.far, 1000.0f);
  EXPECT_EQ(s.render.width, 512);
  EXPECT_EQ(s.render.height, 512);
  EXPECT_EQ(s.render.spp, 1);
  EXPECT_EQ(s.render.seed, 0u);
  EXPECT_EQ(s.render.threads, 0);
  EXPECT_TRUE(s.render.shadows);
  EXPECT_EQ(s.render.shading, ShadingMode::phong);
  EXPECT_EQ(s.ambient, rgb(0.0f));
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "grey");
  ASSERT_TRUE(std::holds_alternative<Lambert>(s.materials[0].model));
  EXPECT_EQ(s.materials[0].kd, rgb(0.8f));
  EXPECT_EQ(s.materials[0].ka, rgb(0.8f));  // ka defaults to kd
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].where, "objects[0]");
  EXPECT_TRUE(s.objects[0].two_sided);
  EXPECT_EQ(s.objects[0].world_from_model, mat4(1.0f));
  ASSERT_TRUE(s.objects[0].mesh);
  EXPECT_EQ(s.objects[0].mesh->triangles.size(), 2u);
  EXPECT_TRUE(s.lights.empty());
  // No lights, no ambient: a warning, not an error.
  EXPECT_TRUE(any_contains(s.warnings, "no lights"));
  EXPECT_EQ(s.tone_mapping.exposure, 0.0);  // the PNG as before: clamp, no exposure
  EXPECT_EQ(s.tone_mapping.curve, ToneCurve::clamp);
}

TEST(SceneLoader, ImageToneMapping) {
  json doc = minimal();
  doc["image"] = {{"exposure", -1.5}, {"tonemap", "aces"}};
  Scene s = load_scene(doc, "test.json", "");
  EXPECT_EQ(s.tone_mapping.exposure, -1.5);
  EXPECT_EQ(s.tone_mapping.curve, ToneCurve::aces);
  EXPECT_FALSE(any_contains(s.warnings, "exposure"));
  EXPECT_FALSE(any_contains(s.warnings, "tonemap"));
  doc["image"]["tonemap"] = "reinhard";
  EXPECT_EQ(load_scene(doc, "test.json", "").tone_mapping.curve, ToneCurve::reinhard);
}

TEST(SceneLoader, ExplicitSettings) {
  json doc = minimal();
  doc["camera"]["up"] = {0, 0, 1};
  doc["camera"]["eye"] = {0, -5, 0};
  doc["camera"]["fov_deg"] = 60;
  doc["camera"]["fov_axis"] = "x";
  doc["camera"]["near"] = 0.5;
  doc["camera"]["far"] = 50;
  doc["image"] = {{"width", 320}, {"height", 200}};
  doc["render"] = {{"spp", 16}, {"seed", 42}, {"threads", 3}, {"shadows", false}, {"shading", "gouraud"}};
  doc["ambient"] = {0.1, 0.2, 0.3};
  doc["materials"]["shiny"] = {{"model", "blinn_phong"}, {"kd", 0.5}, {"ks", {0.1, 0.2, 0.3}}, {"n", 64}};
  doc["lights"] = json::array({{{"type", "point"}, {"position", {1, 2, 3}}, {"intensity", 10}, {"attenuation", {1, 0, 0.5}}},
                               {{"type", "directional"}, {"direction", {0, -2, 0}}, {"irradiance", {1, 2, 3}}, {"shadows", false}}});
  Scene s = load_scene(doc, "test.json", "");
  EXPECT_EQ(s.camera.up, vec3(0, 0, 1));
  EXPECT_FLOAT_EQ(s.camera.fov_deg, 60.0f);
  EXPECT_TRUE(s.camera.fov_axis_x);
  EXPECT_FLOAT_EQ(s.camera.near, 0.5f);
  EXPECT_FLOAT_EQ(s.camera.far, 50.0f);
  EXPECT_EQ(s.render.width, 320);
  EXPECT_EQ(s.render.height, 200);
  EXPECT_EQ(s.render.spp, 16);
  EXPECT_EQ(s.render.seed, 42u);
  EXPECT_EQ(s.render.threads, 3);
  EXPECT_FALSE(s.render.shadows);
  EXPECT_EQ(s.render.shading, ShadingMode::gouraud);
  EXPECT_EQ(s.ambient, rgb(0.1f, 0.2f, 0.3f));
  // Materials in key order: "grey", "shiny".
  ASSERT_EQ(s.materials.size(), 2u);
  ASSERT_TRUE(std::holds_alternative<BlinnPhong>(s.materials[1].model));
  const BlinnPhong& bp = std::get<BlinnPhong>(s.materials[1].model);
  EXPECT_EQ(s.materials[1].kd, rgb(0.5f));
  EXPECT_EQ(s.materials[1].ks, rgb(0.1f, 0.2f, 0.3f));
  EXPECT_FLOAT_EQ(bp.n, 64.0f);
  ASSERT_EQ(s.lights.size(), 2u);
  const PointLight& pl = std::get<PointLight>(s.lights[0].model);
  EXPECT_EQ(pl.position, vec3(1, 2, 3));
  EXPECT_EQ(pl.intensity, rgb(10.0f));
  EXPECT_FALSE(pl.attenuation.inverse_square);
  EXPECT_EQ(pl.attenuation.a, vec3(1.0f, 0.0f, 0.5f));
  EXPECT_TRUE(s.lights[0].casts_shadows);
  const DirectionalLight& dl = std::get<DirectionalLight>(s.lights[1].model);
  EXPECT_EQ(dl.direction, vec3(0, -1, 0));  // normalised
  EXPECT_EQ(dl.irradiance, rgb(1, 2, 3));
  EXPECT_FALSE(s.lights[1].casts_shadows);
  EXPECT_FALSE(any_contains(s.warnings, "no lights"));
}

// M = T · Rz · Ry · Rx · S. The point (1, 1, 1): scale (2, 3, 4) → (2, 3, 4); Rx 90°:
// (x, y, z) → (x, -z, y) = (2, -4, 3); Ry 90°: (x, y, z) → (z, y, -x) = (3, -4, -2);
// Rz 90°: (x, y, z) → (-y, x, z) = (4, 3, -2); translate (10, 20, 30) → (14, 23, 28).
TEST(SceneLoader, TransformOrder) {
  json doc = minimal();
  doc["objects"][0]["transform"] = {{"scale", {2, 3, 4}}, {"rotate_deg", {90, 90, 90}}, {"translate", {10, 20, 30}}};
  Scene s = load_scene(doc, "test.json", "");
  const mat4& m = s.objects[0].world_from_model;
  expect_vec_near(apply(m, vec3(1, 1, 1)), vec3(14, 23, 28), 1e-5f, "(1,1,1)");
  expect_vec_near(apply(m, vec3(0, 0, 0)), vec3(10, 20, 30), 1e-5f, "origin");
  // Each part alone.
  doc["objects"][0]["transform"] = {{"rotate_deg", {0, 0, 90}}};
  expect_vec_near(apply(load_scene(doc, "t", "").objects[0].world_from_model, vec3(1, 0, 0)), vec3(0, 1, 0), 1e-6f, "Rz");
  doc["objects"][0]["transform"] = {{"rotate_deg", {90, 0, 0}}};
  expect_vec_near(apply(load_scene(doc, "t", "").objects[0].world_from_model, vec3(0, 1, 0)), vec3(0, 0, 1), 1e-6f, "Rx");
  doc["objects"][0]["transform"] = {{"rotate_deg", {0, 90, 0}}};
  expect_vec_near(apply(load_scene(doc, "t", "").objects[0].world_from_model, vec3(0, 0, 1)), vec3(1, 0, 0), 1e-6f, "Ry");
  doc["objects"][0]["transform"] = {{"scale", 3}};
  expect_vec_near(apply(load_scene(doc, "t", "").objects[0].world_from_model, vec3(1, -2, 0.5f)), vec3(3, -6, 1.5f), 1e-6f,
                  "uniform scale");
  // Rotation does not commute with translation: translate is last.
  doc["objects"][0]["transform"] = {{"translate", {1, 0, 0}}, {"rotate_deg", {0, 0, 90}}};
  expect_vec_near(apply(load_scene(doc, "t", "").objects[0].world_from_model, vec3(0)), vec3(1, 0, 0), 1e-6f, "T last");
}

// A row-major 4x4 matrix: the rows as written, translation in the last column.
TEST(SceneLoader, MatrixTransformIsRowMajor) {
  json doc = minimal();
  doc["objects"][0]["transform"] = {{1, 0, 0, 5}, {0, 2, 0, 6}, {0, 0, 3, 7}, {0, 0, 0, 1}};
  Scene s = load_scene(doc, "test.json", "");
  const mat4& m = s.objects[0].world_from_model;
  expect_vec_near(apply(m, vec3(1, 1, 1)), vec3(6, 8, 10), 1e-6f, "p");
  EXPECT_EQ(m[3][0], 5.0f);  // GLM is column-major: column 3 holds the translation
  EXPECT_EQ(m[1][1], 2.0f);
  // A rotation written as rows: x → y.
  doc["objects"][0]["transform"] = {{0, -1, 0, 0}, {1, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  expect_vec_near(apply(load_scene(doc, "t", "").objects[0].world_from_model, vec3(1, 0, 0)), vec3(0, 1, 0), 1e-6f, "rot");
  // Not affine: refused, naming the field.
  doc["objects"][0]["transform"] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}};
  std::string e = error_of(doc);
  EXPECT_NE(e.find("objects[0].transform"), std::string::npos) << e;
  // Singular.
  doc["objects"][0]["transform"] = {{1, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  e = error_of(doc);
  EXPECT_NE(e.find("objects[0].transform"), std::string::npos) << e;
  EXPECT_NE(e.find("singular"), std::string::npos) << e;
  // Wrong shape: a row of 3.
  doc["objects"][0]["transform"] = {{1, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
  e = error_of(doc);
  EXPECT_NE(e.find("objects[0].transform[0]"), std::string::npos) << e;
}

TEST(SceneLoader, ErrorsNameTheJsonPath) {
  struct Case { std::function<void(json&)> edit; std::string path, words; };
  const Case cases[] = {
      {[](json& d) { d["objects"].push_back({{"type", "sphere"}, {"material", "grey"}, {"radius", -1}}); },
       "test.json: objects[1].radius", "must be > 0"},
      {[](json& d) { d["objects"].push_back({{"type", "sphere"}, {"material", "grey"}}); },
       "test.json: objects[1].radius", "missing"},
      {[](json& d) { d["camera"]["fov_deg"] = 200; }, "test.json: camera.fov_deg", "180"},
      {[](json& d) { d["camera"]["eye"] = {1, 2}; }, "test.json: camera.eye", "3 numbers"},
      {[](json& d) { d["camera"]["target"] = d["camera"]["eye"]; }, "test.json: camera.target", "differ"},
      {[](json& d) { d["materials"]["grey"]["kd"] = {0.5, -0.1, 0.2}; }, "test.json: materials.grey.kd[1]", "≥ 0"},
      {[](json& d) { d["materials"]["grey"]["model"] = "cook"; }, "test.json: materials.grey.model", "lambert"},
      {[](json& d) { d["materials"]["p"] = {{"model", "phong"}, {"n", 0.5}}; }, "test.json: materials.p.n", "≥ 1"},
      {[](json& d) { d["objects"][0]["material"] = "gold"; }, "test.json: objects[0].material", "gold"},
      {[](json& d) { d["objects"][0]["type"] = "cone"; }, "test.json: objects[0].type", "cone"},
      {[](json& d) { d["objects"][0]["transform"] = {{"scale", 0}}; }, "test.json: objects[0].transform.scale", "0"},
      {[](json& d) { d["render"] = {{"spp", 0}}; }, "test.json: render.spp", "[1, 1024]"},
      {[](json& d) { d["render"] = {{"spp", 2.5}}; }, "test.json: render.spp", "integer"},
      {[](json& d) { d["image"] = {{"width", "big"}}; }, "test.json: image.width", "number"},
      {[](json& d) { d["image"] = {{"tonemap", "foo"}}; }, "test.json: image.tonemap",
       "unknown value \"foo\" (expected one of \"clamp\", \"reinhard\", \"aces\")"},
      {[](json& d) { d["image"] = {{"tonemap", 1}}; }, "test.json: image.tonemap", "string"},
      {[](json& d) { d["image"] = {{"exposure", 65}}; }, "test.json: image.exposure", "must be in [-64, 64], got 65"},
      {[](json& d) { d["image"] = {{"exposure", "bright"}}; }, "test.json: image.exposure", "number"},
      {[](json& d) { d["lights"] = json::array({{{"type", "point"}, {"position", {0, 1, 0}}}}); },
       "test.json: lights[0].intensity", "missing"},
      {[](json& d) { d["lights"] = json::array({{{"type", "point"}, {"position", {0, 1, 0}}, {"intensity", 1}, {"attenuation", {0, 0, 0}}}}); },
       "test.json: lights[0].attenuation", "cannot all be 0"},
      {[](json& d) { d["lights"] = json::array({{{"type", "directional"}, {"direction", {0, 0, 0}}, {"irradiance", 1}}}); },
       "test.json: lights[0].direction", "zero"},
      {[](json& d) { d["objects"][0] = {{"type", "mesh"}, {"material", "grey"}, {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
                                        {"indices", {{0, 1, 3}}}}; },
       "test.json: objects[0].indices[0][2]", "out of range"},
      {[](json& d) { d.erase("camera"); }, "test.json: camera", "missing"},
      {[](json& d) { d["camera"].erase("target"); }, "test.json: camera.target", "missing"},
      {[](json& d) { d["camera"]["eye"] = {0, 1e40, 0}; }, "test.json: camera.eye[1]", "range"},
  };
  for (const Case& c : cases) {
    json doc = minimal();
    c.edit(doc);
    std::string e = error_of(doc);
    EXPECT_NE(e.find(c.path), std::string::npos) << "expected \"" << c.path << "\" in: " << e;
    EXPECT_NE(e.find(c.words), std::string::npos) << "expected \"" << c.words << "\" in: " << e;
  }
}

TEST(SceneLoader, UnknownKeysWarn) {
  json doc = minimal();
  doc["camera"]["fovv"] = 30;
  doc["lightz"] = json::array();
  doc["materials"]["grey"]["kS"] = 0.5;
  doc["objects"][0]["raduis"] = 2;
  doc["objects"][0]["transform"] = {{"rotate", {0, 0, 0}}};
  Scene s = load_scene(doc, "test.json", "");
  EXPECT_TRUE(any_contains(s.warnings, "camera.fovv: unknown key")) << ::testing::PrintToString(s.warnings);
  EXPECT_TRUE(any_contains(s.warnings, "test.json: lightz: unknown key"));
  EXPECT_TRUE(any_contains(s.warnings, "materials.grey.kS"));
  EXPECT_TRUE(any_contains(s.warnings, "objects[0].raduis"));
  EXPECT_TRUE(any_contains(s.warnings, "objects[0].transform.rotate"));
  // Known keys do not warn.
  Scene clean = load_scene(minimal(), "test.json", "");
  EXPECT_FALSE(any_contains(clean.warnings, "unknown key"));
}

TEST(SceneLoader, InlineMeshAndArrays) {
  json doc = minimal();
  doc["objects"][0] = {{"type", "mesh"}, {"material", "grey"}};
  doc["objects"][0]["vertices"] = {{"$array", 0}};
  doc["objects"][0]["indices"] = {{"$array", 1}};
  ArrayTable arrays(2);
  arrays[0] = {4, 3, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}};
  arrays[1] = {2, 3, {0, 1, 2, 0, 2, 3}};
  Scene s = load_scene(doc, "<dict>", "", arrays);
  ASSERT_EQ(s.objects.size(), 1u);
  const Mesh& m = *s.objects[0].mesh;
  EXPECT_EQ(m.positions.size(), 4u);
  EXPECT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[1], uvec3(0, 2, 3));
  ASSERT_EQ(m.normals.size(), 4u);  // computed: +z
  for (const vec3& n : m.normals) expect_vec_near(n, vec3(0, 0, 1), 1e-6f, "smooth normal");
  // A wrong shape names the field.
  arrays[1] = {3, 2, {0, 1, 2, 0, 2, 3}};
  try {
    load_scene(doc, "<dict>", "", arrays);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("<dict>: objects[0].indices"), std::string::npos) << e.what();
  }
}

// A real OBJ with quads and triangles and normals (f v//vn): quads are split in two, normals unit.
TEST(SceneLoader, ObjMeshSuzanne) {
  const std::string dir = meshes_dir();
  const std::string path = dir + "/suzanne.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
  // Count the triangles a correct triangulation gives: a k-gon becomes k - 2 triangles.
  size_t expect_triangles = 0, polygons = 0, quads = 0;
  {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("f ", 0) != 0) continue;
      std::istringstream ss(line.substr(2));
      std::string tok;
      size_t k = 0;
      while (ss >> tok) ++k;
      expect_triangles += k - 2;
      ++polygons;
      quads += k == 4;
    }
  }
  ASSERT_GT(quads, 0u);
  json doc = minimal();
  doc["objects"][0] = {{"type", "mesh"}, {"material", "grey"}, {"file", "suzanne.obj"}};
  doc["objects"].push_back({{"type", "mesh"}, {"material", "grey"}, {"file", path}});  // absolute path
  Scene s = load_scene(doc, "test.json", dir);
  ASSERT_EQ(s.objects.size(), 2u);
  const Mesh& m = *s.objects[0].mesh;
  EXPECT_EQ(m.triangles.size(), expect_triangles) << polygons << " polygons, " << quads << " quads";
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (size_t i = 0; i < m.normals.size(); ++i) ASSERT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-5f) << i;
  for (const uvec3& t : m.triangles)
    for (int k = 0; k < 3; ++k) ASSERT_LT(t[k], m.positions.size());
  EXPECT_NO_THROW(m.validate("suzanne"));
  // The same file twice: loaded once, shared.
  EXPECT_EQ(s.objects[0].mesh, s.objects[1].mesh);
  // A missing file names the field.
  doc["objects"][1]["file"] = "no-such-mesh.obj";
  std::string e;
  try {
    load_scene(doc, "test.json", dir);
  } catch (const SceneError& err) {
    e = err.what();
  }
  EXPECT_NE(e.find("objects[1].file"), std::string::npos) << e;
  EXPECT_NE(e.find("no-such-mesh.obj"), std::string::npos) << e;
}

TEST(SceneLoader, SceneFileErrors) {
  namespace fs = std::filesystem;
  EXPECT_THROW(load_scene_file("/nonexistent/dir/scene.json"), SceneError);
  fs::path p = fs::temp_directory_path() / ("lumen_test_scene_" + std::to_string(::getpid()) + ".json");
  {
    std::ofstream out(p);
    out << "{ \"camera\": { \"eye\": [0, 0, 5], ";  // truncated
  }
  try {
    load_scene_file(p.string());
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("JSON"), std::string::npos) << e.what();
  }
  {
    std::ofstream out(p);
    out << minimal().dump();
  }
  Scene s = load_scene_file(p.string());
  EXPECT_EQ(s.source, p.string());
  EXPECT_EQ(s.objects.size(), 1u);
  fs::remove(p);
}
