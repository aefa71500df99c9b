#include "scene_loader.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <set>
#include <cstdio>
#include <sstream>

#include <unistd.h>

#include "errors.h"
#include "gltf_loader.h"
#include "json_reader.h"
#include "light_loader.h"
#include "material_loader.h"
#include "mesh_topology.h"
#include "obj_loader.h"
#include "primitives.h"
#include "transform.h"

namespace lumen {
namespace fs = std::filesystem;

ShadingMode parse_shading_mode(const std::string& name, const std::string& where) {
  if (name == "phong") return ShadingMode::phong;
  if (name == "gouraud") return ShadingMode::gouraud;
  if (name == "flat") return ShadingMode::flat;
  throw SceneError(where + ": unknown shading mode \"" + show_text(name) +
                   "\" (expected \"phong\", \"gouraud\" or \"flat\")");
}

void validate_render_settings(const RenderSettings& r, const std::string& source) {
  auto check = [&](long long v, long long lo, long long hi, const char* what) {
    if (v < lo || v > hi)
      throw SceneError(source + ": " + what + ": must be in [" + std::to_string(lo) + ", " +
                       std::to_string(hi) + "], got " + std::to_string(v));
  };
  check(r.width, 1, kMaxImageSide, "image.width");
  check(r.height, 1, kMaxImageSide, "image.height");
  check(r.spp, 1, kMaxSpp, "render.spp");
  check(r.threads, 0, 1024, "render.threads");
  check(r.spectral, 0, kMaxSpectralBins, "render.spectral");
  check(r.area_samples, 0, 65536, "render.area_samples");
  if (r.automatic_quality && r.area_samples > 0)
    throw SceneError(source + ": render.area_samples: it and \"quality\": \"auto\" exclude each other (auto chooses "
                     "every light's samples)");
  if (!(r.tessellation_px >= kMinTessellationPx && r.tessellation_px <= kMaxTessellationPx))
    throw SceneError(source + ": render.tessellation_px: must be in [" + std::to_string(kMinTessellationPx) + ", " +
                     std::to_string(kMaxTessellationPx) + "]");
  if (!(r.target_error >= kMinTargetError && r.target_error <= kMaxTargetError))
    throw SceneError(source + ": render.target_error: must be in [" + std::to_string(kMinTargetError) + ", " +
                     std::to_string(kMaxTargetError) + "]");
  // The frame is 12 bytes a pixel (plus a copy when written): refuse up front what the machine
  // cannot hold, rather than be killed by the out-of-memory handler halfway through.
  double bytes = 2.0 * 12.0 * double(r.width) * double(r.height);
  double physical = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
  if (physical > 0.0 && bytes > 0.5 * physical) {
    char msg[200];
    std::snprintf(msg, sizeof msg, "%dx%d needs %.1f GB for the frame, more than half of this machine's %.1f GB",
                  r.width, r.height, bytes / 1e9, physical / 1e9);
    throw SceneError(source + ": image: " + msg);
  }
}

namespace {

// A glTF file as a scene: its translation (gltf_loader.h) loaded as any scene document is, the
// glTF's own warnings first.
Scene load_gltf(const std::string& path) {
  GltfDocument g = read_gltf(path);
  try {
    Scene s = load_scene(g.scene, path, fs::path(path).parent_path().string(), g.arrays, g.images);
    s.warnings.insert(s.warnings.begin(), g.warnings.begin(), g.warnings.end());
    return s;
  } catch (const SceneError& e) {
    // A value beyond lumen's range: named by its glTF node and primitive, not by objects[k] of
    // the translation.
    std::string msg = e.what();
    std::smatch m;
    const nlohmann::json& objects = g.scene["objects"];
    if (std::regex_search(msg, m, std::regex(R"(objects\[(\d+)\])")) && std::stoul(m[1]) < objects.size())
      msg.replace(size_t(m.position()), size_t(m.length()), objects[std::stoul(m[1])]["name"].get<std::string>());
    throw SceneError(msg);
  }
}

struct Loader {
  const std::string& source;
  fs::path base_dir;
  const ArrayTable& arrays;
  const ImageTable& images;
  Scene scene;
  std::map<std::string, std::shared_ptr<Mesh>> mesh_cache;
  std::map<std::string, int> material_index;

  void camera(const JsonField& f) {
    f.warn_unknown_keys({"eye", "target", "up", "fov_deg", "fov_axis", "near", "far"}, scene.warnings);
    Camera& c = scene.camera;
    c.eye = f.at("eye").vec3_any();
    c.target = f.at("target").vec3_any();
    if (auto u = f.find("up")) c.up = u->vec3_any();
    if (auto v = f.find("fov_deg")) {
      c.fov_deg = float(v->number());
      if (!(c.fov_deg >= float(kMinFovDeg) && c.fov_deg < 180.0f))
        v->fail("must be at least " + show_number(kMinFovDeg) + " and below 180 degrees, got " + show_number(c.fov_deg));
    }
    if (auto v = f.find("fov_axis")) c.fov_axis_x = v->one_of({"x", "y"}) == "x";
    if (auto v = f.find("near")) c.near = float(v->positive());
    if (auto v = f.find("far")) c.far = float(v->positive());
    if (!(c.far > c.near)) f.at(f.has("far") ? "far" : "near").fail("far must be greater than near");
    vec3 forward = c.target - c.eye;
    if (glm::length(forward) == 0.0f)
      f.at("target").fail(f.at("target").numbers(3) == f.at("eye").numbers(3)
                              ? "must differ from camera.eye"
                              : "is camera.eye's point in float, the renderer's precision (move the scene "
                                "nearer to the origin)");
    if (glm::length(c.up) == 0.0f) f.at("up").fail("must not be the zero vector");
    vec3 side = glm::cross(glm::normalize(forward), glm::normalize(c.up));
    if (glm::length(side) < 1e-6f) f.at(f.has("up") ? "up" : "target").fail("camera.up is parallel to the view direction");
  }

  void image(const JsonField& f) {
    f.warn_unknown_keys({"width", "height", "exposure", "tonemap"}, scene.warnings);
    if (auto v = f.find("width")) scene.render.width = int(v->integer(1, kMaxImageSide));
    if (auto v = f.find("height")) scene.render.height = int(v->integer(1, kMaxImageSide));
    if (auto v = f.find("exposure")) scene.tone_mapping.exposure = v->number_in(-kMaxExposureStops, kMaxExposureStops);
    if (auto v = f.find("tonemap")) scene.tone_mapping.curve = parse_tone_curve(v->string(), v->source_prefix());
  }

  void render(const JsonField& f) {
    f.warn_unknown_keys({"shading", "shadows", "spp", "seed", "threads", "spectral", "area_samples", "ray_packets",
                         "tessellation_px", "quality", "target_error"},
                        scene.warnings);
    RenderSettings& r = scene.render;
    if (auto v = f.find("shading")) r.shading = parse_shading_mode(v->one_of({"phong", "gouraud", "flat"}), v->path());
    if (auto v = f.find("shadows")) r.shadows = v->boolean();
    if (auto v = f.find("spp")) r.spp = int(v->integer(1, kMaxSpp));
    if (auto v = f.find("seed")) r.seed = uint64_t(v->integer(0, (1LL << 53)));
    if (auto v = f.find("threads")) r.threads = int(v->integer(0, 1024));
    if (auto v = f.find("spectral")) r.spectral = int(v->integer(0, kMaxSpectralBins));
    if (auto v = f.find("area_samples")) r.area_samples = int(v->integer(0, 65536));
    if (auto v = f.find("ray_packets")) r.ray_packets = v->boolean();
    if (auto v = f.find("tessellation_px")) r.tessellation_px = float(v->number_in(kMinTessellationPx, kMaxTessellationPx));
    if (auto v = f.find("quality")) r.automatic_quality = v->one_of({"fixed", "auto"}) == "auto";
    if (auto v = f.find("target_error")) r.target_error = float(v->number_in(kMinTargetError, kMaxTargetError));
    if (r.automatic_quality && r.area_samples > 0)
      f.fail("area_samples and \"quality\": \"auto\" exclude each other (auto chooses every light's samples)");
  }

  // A numeric matrix from a JSON list of rows or from an {"$array": k} handed over beside it.
  NumericArray matrix(const JsonField& f, size_t cols) {
    NumericArray out;
    if (f.json().is_object() && f.has("$array")) {
      auto k = size_t(f.at("$array").integer(0, (long long)arrays.size() - 1));
      out = arrays[k].view();
      if (out.cols != cols)
        f.fail("must have shape (N, " + std::to_string(cols) + "), got (" + std::to_string(out.rows) +
               ", " + std::to_string(out.cols) + ")");
      for (size_t i = 0; i < out.size(); ++i)
        if (!std::isfinite(out[i]) || std::fabs(out[i]) > 1e30)
          f.fail("row " + std::to_string(i / cols) + " holds a value that is not a finite number");
      return out;
    }
    out.rows = f.size();
    out.cols = cols;
    for (size_t r = 0; r < out.rows; ++r) {
      auto row = f[r].numbers(cols);
      out.values.insert(out.values.end(), row.begin(), row.end());
    }
    return out;
  }

  Mesh inline_mesh(const JsonField& f) {
    Mesh m;
    NumericArray v = matrix(f.at("vertices"), 3);
    m.positions.reserve(v.rows);
    for (size_t i = 0; i < v.rows; ++i)
      m.positions.push_back(vec3(float(v[3 * i]), float(v[3 * i + 1]), float(v[3 * i + 2])));
    JsonField idx = f.at("indices");
    NumericArray t = matrix(idx, 3);
    m.triangles.reserve(t.rows);
    for (size_t i = 0; i < t.rows; ++i) {
      uvec3 tri;
      for (int k = 0; k < 3; ++k) {
        double x = t[3 * i + k];
        const auto at = [&] {  // (built only for the message: 12M indices at 4M triangles)
          return source + ": " + idx.path() + "[" + std::to_string(i) + "][" + std::to_string(k) + "]: ";
        };
        if (std::floor(x) != x) throw SceneError(at() + "a vertex index must be an integer, got " + show_number(x));
        if (x < 0.0 || x >= double(v.rows))
          throw SceneError(at() + "vertex index " + show_number(x) + " out of range (mesh has " +
                           std::to_string(v.rows) + " vertices)");
        tri[k] = uint32_t(x);
      }
      m.triangles.push_back(tri);
    }
    if (m.triangles.empty()) idx.fail("the mesh has no triangles");
    auto as_many_rows = [&](const JsonField& a, const NumericArray& rows) {  // (an empty one is no exception)
      if (rows.rows != v.rows)
        a.fail("must have as many rows as vertices (" + std::to_string(v.rows) + "), got " + std::to_string(rows.rows));
    };
    if (auto nf = f.find("normals")) {
      NumericArray n = matrix(*nf, 3);
      as_many_rows(*nf, n);
      m.normals.reserve(n.rows);
      for (size_t i = 0; i < n.rows; ++i) {
        vec3 nv(float(n[3 * i]), float(n[3 * i + 1]), float(n[3 * i + 2]));
        float len = glm::length(nv);
        m.normals.push_back(len > 0.0f ? nv / len : vec3(0.0f));
      }
    }
    if (auto uf = f.find("uvs")) {
      NumericArray u = matrix(*uf, 2);
      as_many_rows(*uf, u);
      m.uvs.reserve(u.rows);
      for (size_t i = 0; i < u.rows; ++i) m.uvs.push_back(vec2(float(u[2 * i]), float(u[2 * i + 1])));
    }
    m.validate(source + ": " + f.path());
    if (m.normals.empty()) m.compute_smooth_normals();
    m.shrink_to_fit();
    return m;
  }

  std::shared_ptr<Mesh> file_mesh(const JsonField& f) {
    fs::path p = f.string();
    if (p.is_relative()) p = base_dir / p;
    std::string key = p.lexically_normal().string();
    auto it = mesh_cache.find(key);
    if (it != mesh_cache.end()) return it->second;
    auto mesh = std::make_shared<Mesh>(load_obj(key, source + ": " + f.path().substr(0, f.path().size() - 5)));
    mesh->closed = encloses_volume(*mesh);
    mesh_cache[key] = mesh;
    return mesh;
  }

  // A glTF file as an object: its meshes with their materials, placed by the object's transform
  // (its camera and lights are not used).
  void gltf_object(const JsonField& f) {
    f.warn_unknown_keys({"type", "file", "transform", "shading", "name"}, scene.warnings);
    if (auto v = f.find("name")) v->string();
    JsonField file = f.at("file");
    fs::path p = file.string();
    if (p.is_relative()) p = base_dir / p;
    const mat4 placement = f.has("transform") ? parse_transform(f.at("transform"), scene.warnings) : mat4(1.0f);
    std::optional<ShadingMode> shading;
    if (auto v = f.find("shading")) shading = parse_shading_mode(v->one_of({"phong", "gouraud", "flat"}), v->path());
    Scene part;
    try {
      part = load_gltf(p.lexically_normal().string());
    } catch (const SceneError& e) {
      throw SceneError(file.source_prefix() + ": " + e.what());
    }
    scene.warnings.insert(scene.warnings.end(), part.warnings.begin(), part.warnings.end());
    const int first_material = int(scene.materials.size());
    scene.materials.insert(scene.materials.end(), part.materials.begin(), part.materials.end());
    for (Object& o : part.objects) {
      o.where = f.path();
      o.material += first_material;
      o.world_from_model = placement * o.world_from_model;
      if (shading) o.shading = shading;
      scene.objects.push_back(std::move(o));
    }
  }

  void object(const JsonField& f) {
    if (f.at("type").json() == "gltf") return gltf_object(f);
    Object o;
    o.where = f.path();
    if (auto v = f.find("name")) v->string();
    std::string type = f.at("type").one_of({"mesh", "sphere", "rectangle", "box", "gltf"});
    std::vector<const char*> common = {"type", "material", "transform", "two_sided", "name"};
    JsonField mat = f.at("material");
    auto it = material_index.find(mat.string());
    if (it == material_index.end()) mat.fail("no material named \"" + show_text(mat.string()) + "\" in \"materials\"");
    o.material = it->second;
    if (auto v = f.find("two_sided")) o.two_sided = v->boolean();
    if (auto v = f.find("shading")) o.shading = parse_shading_mode(v->one_of({"phong", "gouraud", "flat"}), v->path());
    if (auto v = f.find("transform")) o.world_from_model = parse_transform(*v, scene.warnings);
    std::shared_ptr<Mesh> mesh;
    if (type == "mesh") {
      f.warn_unknown_keys({"type", "material", "transform", "two_sided", "name", "shading", "file", "vertices",
                           "indices", "normals", "uvs"}, scene.warnings);
      if (f.has("file") && f.has("vertices")) f.fail("give either \"file\" or \"vertices\", not both");
      if (f.has("file")) mesh = file_mesh(f.at("file"));
      else if (f.has("vertices")) mesh = std::make_shared<Mesh>(inline_mesh(f));
      else f.fail("a mesh needs \"file\" (an OBJ path) or \"vertices\" and \"indices\"");
    } else if (type == "sphere") {
      f.warn_unknown_keys({"type", "material", "transform", "two_sided", "name", "shading", "center", "radius"}, scene.warnings);
      o.sphere.center = f.has("center") ? f.at("center").vec3_any() : vec3(0.0f);
      o.sphere.radius = float(f.at("radius").positive());
    } else {
      f.warn_unknown_keys({"type", "material", "transform", "two_sided", "name", "shading"}, scene.warnings);
      mesh = std::make_shared<Mesh>(type == "box" ? make_box() : make_rectangle());
    }
    if (type == "mesh" && !f.has("file")) mesh->closed = encloses_volume(*mesh);  // (file_mesh's are set once)
    if (type == "mesh" && std::none_of(mesh->triangles.begin(), mesh->triangles.end(), [&](const uvec3& t) {
          const dvec3 a(mesh->positions[t.x]), b(mesh->positions[t.y]), c(mesh->positions[t.z]);
          return glm::length(glm::cross(b - a, c - a)) > 0.0;
        }))
      scene.warnings.push_back(source + ": " + f.path() + ": every triangle has zero area: nothing of the mesh can be seen");
    const Material& material = scene.materials[size_t(o.material)];
    if (mesh && material.needs_tangent && !material.tangent_world && mesh->tangents.empty()) {
      if (mesh->uvs.empty())
        mat.fail("material \"" + material.name + "\" needs a tangent direction, and this mesh has no UVs "
                 "to take it from: give the material a \"tangent\"");
      mesh->compute_tangents();
    }
    o.mesh = mesh;
    scene.objects.push_back(std::move(o));
  }

  void fog(const JsonField& f) {
    f.warn_unknown_keys({"mode", "color", "colour", "start", "end", "density"}, scene.warnings);
    Fog& g = scene.fog;
    std::string mode = f.at("mode").one_of({"linear", "exp", "exp2"});
    g.mode = mode == "linear" ? Fog::Mode::linear : mode == "exp" ? Fog::Mode::exp : Fog::Mode::exp2;
    if (f.has("color") && f.has("colour")) f.fail("give \"color\" or \"colour\", not both");
    if (auto v = f.find("color")) g.colour = v->colour();
    if (auto v = f.find("colour")) g.colour = v->colour();
    const char* unused = g.mode == Fog::Mode::linear ? "density" : nullptr;
    if (unused && f.has(unused)) scene.warnings.push_back(source + ": fog.density: not used by linear fog, ignored");
    if (g.mode != Fog::Mode::linear)
      for (const char* k : {"start", "end"})
        if (f.has(k)) scene.warnings.push_back(source + ": fog." + k + ": not used by " + mode + " fog, ignored");
    if (g.mode == Fog::Mode::linear) {
      g.start = f.has("start") ? float(f.at("start").number_in(0.0, 1e30)) : 0.0f;
      JsonField end = f.at("end");
      g.end = float(end.number_in(0.0, 1e30));
      if (!(g.end > g.start)) end.fail("must be greater than fog.start (" + show_number(g.start) + ")");
    } else {
      g.density = float(f.at("density").number_in(0.0, 1e30));
    }
  }

  // An area light is also a surface of the scene: an emitting object, one-sided unless the
  // light is two-sided, that blocks the shadow rays of the other lights.
  void add_emitter(const AreaLight& a, int light_index) {
    Material m;
    m.name = "<lights[" + std::to_string(light_index) + "]>";
    m.model = Lambert{};
    m.kd = m.ks = m.ka = rgb(0.0f);
    m.emission = a.radiance;
    scene.materials.push_back(m);
    Object o;
    o.where = "lights[" + std::to_string(light_index) + "]";
    o.material = int(scene.materials.size()) - 1;
    o.two_sided = a.two_sided;
    o.world_from_model = a.world_from_light;
    o.emitter_light = light_index;
    if (a.shape == AreaLight::Shape::sphere) o.sphere = SphereShape{vec3(0.0f), 1.0f};  // tessellated per frame
    else o.mesh = std::make_shared<const Mesh>(make_area_light_mesh(a.shape, 128));
    scene.objects.push_back(std::move(o));
  }

  void load(const nlohmann::json& doc) {
    JsonField root(doc, "", source);
    root.warn_unknown_keys({"version", "camera", "image", "render", "ambient", "materials", "objects",
                            "lights", "fog", "name", "description"}, scene.warnings);
    if (auto v = root.find("version")) v->integer(1, 1);
    for (const char* key : {"name", "description"})
      if (auto v = root.find(key)) v->string();
    camera(root.at("camera"));
    if (auto v = root.find("image")) image(*v);
    if (auto v = root.find("render")) render(*v);
    if (auto v = root.find("ambient")) scene.ambient = v->colour();
    if (auto v = root.find("fog")) fog(*v);
    if (auto mats = root.find("materials")) {
      for (const std::string& name : mats->keys()) {
        if (name.find('\0') != std::string::npos)  // (as no object's "material" could name it)
          mats->fail("the name " + show_text(name) + " must not contain a NUL character");
        material_index[name] = int(scene.materials.size());
        scene.materials.push_back(parse_material(name, mats->at(name), scene.warnings, base_dir.string(), images));
      }
    }
    JsonField objs = root.at("objects");
    for (size_t i = 0; i < objs.size(); ++i) object(objs[i]);
    if (auto ls = root.find("lights"))
      for (size_t i = 0; i < ls->size(); ++i) {
        scene.lights.push_back(parse_light((*ls)[i], base_dir.string(), scene.warnings));
        scene.lights.back().where = "lights[" + std::to_string(i) + "]";
        if (const auto* a = std::get_if<AreaLight>(&scene.lights.back().model)) add_emitter(*a, int(i));
      }
    if (scene.lights.empty() && glm::length(scene.ambient) == 0.0f)
      scene.warnings.push_back(source + ": no lights and no ambient term: only emission will show");
    validate_render_settings(scene.render, source);
  }
};

}  // namespace

Scene load_scene(const nlohmann::json& doc, const std::string& source, const std::string& base_dir,
                 const ArrayTable& arrays, const ImageTable& images) {
  Loader loader{source, fs::path(base_dir.empty() ? "." : base_dir), arrays, images, Scene{}, {}, {}};
  loader.scene.source = source;
  loader.load(doc);
  return std::move(loader.scene);
}

// nlohmann::json keeps the last of an object's repeated keys without a word ({"fov_deg": 45,
// "fov_deg": 0}, two materials of one name): a repeated key is an error naming its path. Found
// by a SAX pass of its own before the document is parsed: a parser callback made nlohmann scan
// an object's members at the end of each of them, and 40,000 materials took 5.7 s to load.
struct RepeatedKeyFinder : nlohmann::json_sax<nlohmann::json> {
  struct Level {
    bool array;
    long index = -1;  // (arrays: the element being read)
    std::string key;  // (objects: the key being read)
    std::set<std::string> keys;
  };
  std::vector<Level> levels;
  std::string repeated;  // the path of the first repeated key ("" if none)

  std::string where() const {
    std::string w;
    for (const Level& l : levels) w += l.array ? "[" + std::to_string(l.index) + "]" : (w.empty() ? "" : ".") + l.key;
    return w;
  }
  bool element() {  // a value starts: the next element of an array
    if (!levels.empty() && levels.back().array) ++levels.back().index;
    return true;
  }
  bool null() override { return element(); }
  bool boolean(bool) override { return element(); }
  bool number_integer(number_integer_t) override { return element(); }
  bool number_unsigned(number_unsigned_t) override { return element(); }
  bool number_float(number_float_t, const string_t&) override { return element(); }
  bool string(string_t&) override { return element(); }
  bool binary(binary_t&) override { return element(); }
  bool start_object(std::size_t) override { return element(), levels.push_back({false}), true; }
  bool start_array(std::size_t) override { return element(), levels.push_back({true}), true; }
  bool end_object() override { return levels.pop_back(), true; }
  bool end_array() override { return levels.pop_back(), true; }
  bool key(string_t& k) override {
    Level& l = levels.back();
    l.key = k;
    if (l.keys.insert(k).second) return true;
    repeated = where();
    return false;  // (stops the pass)
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
    return false;  // (the document's own parse reports it)
  }
};

static nlohmann::json parse_without_repeated_keys(std::istream& in, const std::string& path) {
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  RepeatedKeyFinder finder;
  nlohmann::json::sax_parse(text, &finder);
  if (!finder.repeated.empty())
    throw SceneError(path + ": " + finder.repeated + ": the key appears twice in its object (JSON keeps one of them)");
  return nlohmann::json::parse(text);
}

Scene load_scene_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) {  // (a name too long, a loop of links, ...)
    throw SceneError(show_text(path) + ": cannot open the scene file (" + ec.message() + ")");
  }
  if (fs::is_directory(status)) throw SceneError(path + ": is a folder, not a scene file");
  if (fs::exists(status) && !fs::is_regular_file(status)) throw SceneError(path + ": is not a regular file");
  if (is_gltf_path(path)) return load_gltf(path);
  std::ifstream in(path);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  nlohmann::json doc;
  try {
    doc = parse_without_repeated_keys(in, path);
  } catch (const nlohmann::json::exception& e) {
    throw SceneError(path + ": not valid JSON: " + e.what());
  }
  return load_scene(doc, path, fs::path(path).parent_path().string());
}

}  // namespace lumen
