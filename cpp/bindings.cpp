// lumen_cpp._core: the thin pybind11 layer over the core library. Scenes in (a path, or a dict
// whose meshes may carry numpy arrays), images out as numpy arrays that own the C++ buffer (no
// copy), and back in to be written or encoded as PNG bytes (for notebooks). The GIL is released
// while rendering; Ctrl-C and the progress callback are served from the rendering thread every
// ~50 ms. SceneError → ValueError, RenderCancelled → KeyboardInterrupt (when Ctrl-C caused it).
#include <cstring>
#include <optional>
#include <vector>

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "lumen/brdf.h"
#include "lumen/errors.h"
#include "lumen/image_io.h"
#include "lumen/material_loader.h"
#include "lumen/renderer.h"
#include "lumen/scene_loader.h"

namespace py = pybind11;
using lumen::Scene;

namespace {

bool is_mesh_array_key(const std::string& path) {
  for (const char* key : {".vertices", ".indices", ".normals", ".uvs"}) {
    size_t n = std::strlen(key);
    if (path.size() >= n && path.compare(path.size() - n, n, key) == 0) return true;
  }
  return false;
}

// A Python str → UTF-8, or a SceneError naming `path` (a lone surrogate cannot be encoded).
std::string utf8_text(py::handle h, const std::string& path) {
  Py_ssize_t size = 0;
  const char* text = PyUnicode_AsUTF8AndSize(h.ptr(), &size);
  if (!text) {
    PyErr_Clear();
    throw lumen::SceneError(path + ": not valid text (it cannot be encoded as UTF-8: a lone surrogate?)");
  }
  return std::string(text, size_t(size));
}

// numpy's bool_: true or false, not a number (as Python's bool).
bool is_numpy_bool(py::handle h) {
  const py::handle t = py::type::of(h);
  return py::hasattr(t, "__module__") && std::string(py::str(t.attr("__module__"))) == "numpy" &&
         std::string(py::str(t.attr("__name__"))).rfind("bool", 0) == 0;
}

// The arrays handed over beside the JSON: the table the loader reads, and the numpy arrays whose
// buffers it borrows (alive until the scene is loaded).
struct HandedArrays {
  lumen::ArrayTable table;
  std::vector<py::array> alive;
};

// The element type the loader reads a numpy array's buffer in, if it can (native byte order).
std::optional<lumen::NumericArray::Type> borrowable_type(const py::array& a) {
  using T = lumen::NumericArray::Type;
  const py::dtype d = a.dtype();
  if (!d.attr("isnative").cast<bool>()) return std::nullopt;
  const char kind = d.kind();
  const auto size = d.itemsize();
  if (kind == 'f') return size == 8 ? std::optional(T::f64) : size == 4 ? std::optional(T::f32) : std::nullopt;
  if (kind == 'i') return size == 8 ? std::optional(T::i64) : size == 4 ? std::optional(T::i32) : std::nullopt;
  if (kind == 'u') return size == 8 ? std::optional(T::u64) : size == 4 ? std::optional(T::u32) : std::nullopt;
  return std::nullopt;
}

// A Python value → JSON. The 2-D numpy arrays of mesh data go to `arrays` without a trip
// through JSON, referenced as {"$array": k}: their buffers borrowed where the loader reads
// their type (a copy only where one is not contiguous), else converted to doubles. Any other
// array becomes a JSON list.
nlohmann::json to_json(py::handle h, HandedArrays& arrays, const std::string& path, int depth = 0) {
  // A scene is a few levels deep; a deeper (or cyclic) structure is refused before it overflows
  // the stack.
  if (depth > 64) throw lumen::SceneError(path + ": nested more than 64 levels deep (a cycle?)");
  if (h.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
  if (py::isinstance<py::array>(h)) {
    auto a = py::reinterpret_borrow<py::array>(h);
    if (a.ndim() == 2 && is_mesh_array_key(path)) {
      const char kind = a.dtype().kind();
      if (kind != 'i' && kind != 'u' && kind != 'f')
        throw lumen::SceneError(path + ": must be an array of integers or floats, got dtype " +
                                std::string(py::str(a.dtype())));
      lumen::NumericArray na;
      na.rows = size_t(a.shape(0));
      na.cols = size_t(a.shape(1));
      if (const auto type = borrowable_type(a)) {
        auto c = py::array::ensure(a, py::array::c_style);
        if (!c) throw lumen::SceneError(path + ": must be a numeric array");
        na.borrowed = c.data(), na.type = *type;
        arrays.alive.push_back(std::move(c));
      } else {
        auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
        if (!d) throw lumen::SceneError(path + ": must be a numeric array");
        na.values.assign(d.data(), d.data() + d.size());
      }
      arrays.table.push_back(std::move(na));
      return {{"$array", arrays.table.size() - 1}};
    }
    return to_json(a.attr("tolist")(), arrays, path, depth + 1);
  }
  if (py::isinstance<py::int_>(h)) {
    try {
      return h.cast<long long>();
    } catch (const py::cast_error&) {
    }
    double x = PyLong_AsDouble(h.ptr());  // beyond 64 bits: as a double, if it fits one
    if (x == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw lumen::SceneError(path + ": integer too large for a number");
    }
    return x;
  }
  if (py::isinstance<py::float_>(h) || py::hasattr(h, "__float__") && !py::isinstance<py::str>(h) &&
                                           !py::isinstance<py::dict>(h) && !py::isinstance<py::sequence>(h)) {
    if (is_numpy_bool(h)) return h.cast<bool>();
    try {
      return h.cast<double>();
    } catch (const std::exception&) {  // (its __float__ raised, or gave no float)
      PyErr_Clear();
      throw lumen::SceneError(path + ": cannot be read as a number (its __float__ fails): a " +
                              std::string(py::str(py::type::of(h).attr("__name__"))));
    }
  }
  if (py::isinstance<py::str>(h)) return utf8_text(h, path);
  if (py::isinstance<py::dict>(h)) {
    nlohmann::json obj = nlohmann::json::object();
    for (auto item : py::reinterpret_borrow<py::dict>(h)) {
      if (!py::isinstance<py::str>(item.first))
        throw lumen::SceneError(path + ": keys must be strings, got " + std::string(py::str(item.first)));
      std::string key = utf8_text(item.first, path.empty() ? "<key>" : path + ".<key>");
      obj[key] = to_json(item.second, arrays, path.empty() ? key : path + "." + key, depth + 1);
    }
    return obj;
  }
  if (py::isinstance<py::list>(h) || py::isinstance<py::tuple>(h)) {
    nlohmann::json arr = nlohmann::json::array();
    size_t i = 0;
    for (auto item : py::reinterpret_borrow<py::sequence>(h))
      arr.push_back(to_json(item, arrays, path + "[" + std::to_string(i++) + "]", depth + 1));
    return arr;
  }
  throw lumen::SceneError(path + ": cannot be given as a " +
                          std::string(py::str(py::type::of(h).attr("__name__"))));
}

Scene load_dict(const py::dict& d, const std::string& base_dir) {
  HandedArrays arrays;
  nlohmann::json doc;
  try {
    doc = to_json(d, arrays, "");
  } catch (const lumen::SceneError& e) {
    throw lumen::SceneError(std::string("<dict>: ") + e.what());
  }
  return lumen::load_scene(doc, "<dict>", base_dir, arrays.table);
}

py::array_t<float> to_numpy(lumen::Image&& image) {
  auto* owned = new lumen::PixelBuffer(std::move(image.pixels));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<lumen::PixelBuffer*>(p); });
  return py::array_t<float>({image.height, image.width, 3}, owned->data(), free_when_done);
}

py::dict stats_dict(const lumen::RenderStats& s) {
  py::dict d;
  d["ms_total"] = s.ms_total;
  d["ms_vertex"] = s.ms_vertex;
  d["ms_setup"] = s.ms_setup;
  d["ms_bvh"] = s.ms_bvh;
  d["bvh_built"] = s.bvh_built;
  d["bvh_refined"] = s.bvh_refined;
  d["bvh_quality"] = s.bvh_quality.empty() ? py::none() : py::object(py::str(s.bvh_quality));
  d["planar_occluders"] = s.planar_occluders;
  d["own_balls"] = s.own_balls;
  d["rays_past_own_ball"] = s.rays_past_own_ball;
  d["rays_decided_by_balls"] = s.rays_decided_by_balls;
  d["geometry_built"] = s.geometry_built;
  d["setup_built"] = s.setup_built;
  d["ms_tiles"] = s.ms_tiles;
  d["thread_ms_raster"] = s.thread_ms_raster;
  d["thread_ms_shade"] = s.thread_ms_shade;
  d["thread_ms_shadow_rays"] = s.thread_ms_shadow_rays;
  d["triangles"] = s.triangles;
  d["raster_triangles"] = s.raster_triangles;
  d["samples"] = s.samples;
  d["shadow_rays"] = s.shadow_rays;
  d["threads"] = s.threads;
  d["bytes_scene"] = s.bytes_scene;
  d["bytes_geometry"] = s.bytes_geometry;
  d["bytes_setup"] = s.bytes_setup;
  d["bytes_bvh"] = s.bytes_bvh;
  d["bytes_tiles"] = s.bytes_tiles;
  d["bytes_image"] = s.bytes_image;
  if (!s.choices.empty()) {
    d["choices"] = s.choices;
    d["ms_budget"] = s.ms_budget;
  }
  return d;
}

py::object render(const Scene& scene_in, std::optional<int> width, std::optional<int> height,
                  std::optional<int> spp, std::optional<std::string> shading, std::optional<bool> shadows,
                  std::optional<int> threads, std::optional<long long> seed, std::optional<int> spectral,
                  std::optional<int> area_samples, std::optional<bool> ray_packets,
                  py::object progress,
                  bool report) {
  lumen::share_render_cache(scene_in);  // the copy below shares it
  Scene scene = scene_in;               // overrides apply to this render only
  lumen::RenderSettings& r = scene.render;
  if (width) r.width = *width;
  if (height) r.height = *height;
  if (spp) r.spp = *spp;
  if (threads) r.threads = *threads;
  if (spectral) r.spectral = *spectral;
  if (area_samples) r.area_samples = *area_samples;
  if (ray_packets) r.ray_packets = *ray_packets;
  if (shadows) r.shadows = *shadows;
  if (seed) {
    if (*seed < 0 || *seed > (1LL << 53))
      throw lumen::SceneError("render(): render.seed: must be in [0, 2^53], got " + std::to_string(*seed));
    r.seed = uint64_t(*seed);
  }
  if (shading) r.shading = lumen::parse_shading_mode(*shading, "shading");
  lumen::validate_render_settings(r, "render()");

  bool interrupted = false;
  auto on_progress = [&](double fraction) -> bool {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) {  // Ctrl-C: stop the render, raise KeyboardInterrupt later
      PyErr_Clear();
      interrupted = true;
      return false;
    }
    if (!progress.is_none()) {
      py::object go_on = progress(fraction);
      if (go_on.is_none()) return true;
      const int truth = PyObject_IsTrue(go_on.ptr());  // (any false value cancels, as the docs say)
      if (truth < 0) throw py::error_already_set();
      if (truth == 0) return false;
    }
    return true;
  };
  lumen::RenderStats stats;
  lumen::Image image;
  try {
    py::gil_scoped_release release;
    image = lumen::render(scene, &stats, on_progress);
  } catch (const lumen::RenderCancelled&) {
    if (!interrupted) throw;
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  py::array_t<float> array = to_numpy(std::move(image));
  if (report) return py::make_tuple(array, stats_dict(stats));
  return std::move(array);
}

using Directions3 = py::array_t<float, py::array::c_style | py::array::forcecast>;

const lumen::vec3* as_vec3(const Directions3& a, const char* name, py::ssize_t n) {
  if (a.ndim() != 2 || a.shape(1) != 3 || (n >= 0 && a.shape(0) != n))
    throw std::invalid_argument(std::string("brdf: ") + name + " must have shape (N, 3)" +
                                (n >= 0 ? " with N = " + std::to_string(n) : std::string()));
  return reinterpret_cast<const lumen::vec3*>(a.data());
}

py::array_t<float> brdf(const py::dict& material, const Directions3& wi, const Directions3& wo,
                        const Directions3& n, std::optional<Directions3> tangent, int spectral) {
  HandedArrays unused;
  nlohmann::json doc = to_json(material, unused, "material");
  std::string source = "<material>";
  std::vector<std::string> warnings;
  lumen::Material m = lumen::parse_material("material", lumen::JsonField(doc, "material", source), warnings);
  for (const std::string& w : warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 2) != 0) throw py::error_already_set();
  if (spectral < 0 || spectral > lumen::kMaxSpectralBins)
    throw std::invalid_argument("brdf: spectral must be in [0, " + std::to_string(lumen::kMaxSpectralBins) + "]");
  const py::ssize_t count = wi.ndim() == 2 ? wi.shape(0) : -1;
  const lumen::vec3* pi = as_vec3(wi, "wi", -1);
  const lumen::vec3* po = as_vec3(wo, "wo", count);
  const lumen::vec3* pn = as_vec3(n, "n", count);
  const lumen::vec3* pt = tangent ? as_vec3(*tangent, "tangent", count) : nullptr;
  py::array_t<float> out({count, py::ssize_t(3)});
  auto* po_rgb = reinterpret_cast<lumen::rgb*>(out.mutable_data());
  {
    py::gil_scoped_release release;
    lumen::evaluate_brdf(m, pi, po, pn, pt, size_t(count), po_rgb, spectral);
  }
  return out;
}

using ImageArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

lumen::Image to_image(const ImageArray& a, const char* fn) {
  if (a.ndim() != 3 || a.shape(2) != 3 || a.shape(0) < 1 || a.shape(1) < 1) {
    std::string shape;
    for (py::ssize_t d = 0; d < a.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(a.shape(d));
    throw std::invalid_argument(std::string(fn) + ": expected an (H, W, 3) array of at least one pixel, got shape (" +
                                shape + (a.ndim() == 1 ? ",)" : ")"));
  }
  lumen::Image img;
  img.height = int(a.shape(0));
  img.width = int(a.shape(1));
  img.pixels.assign(a.data(), a.data() + a.size());
  return img;
}

lumen::ToneMapping to_tone_mapping(double exposure, const std::string& tonemap, const char* fn) {
  lumen::check_exposure(exposure, std::string(fn) + "(): exposure");
  return {exposure, lumen::parse_tone_curve(tonemap, std::string(fn) + "(): tonemap")};
}

void save(const ImageArray& a, const std::string& path, double exposure, const std::string& tonemap) {
  lumen::ToneMapping t = to_tone_mapping(exposure, tonemap, "save_image");
  lumen::Image img = to_image(a, "save_image");
  py::gil_scoped_release release;
  lumen::save_image(img, path, t);
}

py::bytes encode_png(const ImageArray& a, double exposure, const std::string& tonemap) {
  lumen::ToneMapping t = to_tone_mapping(exposure, tonemap, "encode_png");
  lumen::Image img = to_image(a, "encode_png");
  std::vector<uint8_t> png;
  {
    py::gil_scoped_release release;
    png = lumen::encode_png(img, t);
  }
  return py::bytes(reinterpret_cast<const char*>(png.data()), png.size());
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "lumen_cpp core: a CPU rasterizer for local illumination with Embree shadow rays";
  py::register_exception<lumen::RenderCancelled>(m, "RenderCancelled", PyExc_RuntimeError).doc() =
      "A render stopped because its progress callback returned a false value.";
  py::register_exception<lumen::ImageWriteError>(m, "ImageWriteError", PyExc_OSError).doc() =
      "An image could not be written (a missing folder, a full disk, ...); the file is not left half-written.";
  // Bad input → ValueError, its message decoded with U+FFFD for bytes that are not UTF-8 (a message
  // may quote the input's: pybind11's own translation then raised UnicodeDecodeError instead).
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      PyObject* message = PyUnicode_DecodeUTF8(what.data(), Py_ssize_t(what.size()), "replace");
      PyErr_SetObject(PyExc_ValueError, message);
      Py_XDECREF(message);
    }
  });
  m.attr("MAX_EXPOSURE_STOPS") = lumen::kMaxExposureStops;

  py::class_<Scene, std::shared_ptr<Scene>>(m, "Scene",
                                            "A loaded, validated scene (load_scene_file, load_scene_dict); read-only.")
      .def_property_readonly("source", [](const Scene& s) { return s.source; },
                             "The file it was loaded from, or \"<dict>\".")
      .def_property_readonly("width", [](const Scene& s) { return s.render.width; }, "image.width, in pixels.")
      .def_property_readonly("height", [](const Scene& s) { return s.render.height; }, "image.height, in pixels.")
      .def_property_readonly("spp", [](const Scene& s) { return s.render.spp; }, "render.spp, samples per pixel.")
      .def_property_readonly("warnings", [](const Scene& s) { return s.warnings; },
                             "The loader's warnings (unknown keys, ...), one string each.")
      .def_property_readonly("object_count", [](const Scene& s) { return s.objects.size(); },
                             "The number of objects.")
      .def_property_readonly("light_count", [](const Scene& s) { return s.lights.size(); },
                             "The number of lights.")
      .def_property_readonly("exposure", [](const Scene& s) { return s.tone_mapping.exposure; },
                             "image.exposure, in stops: a PNG multiplies the linear values by 2^exposure.")
      .def_property_readonly("tonemap", [](const Scene& s) { return lumen::tone_curve_name(s.tone_mapping.curve); },
                             "image.tonemap, the tone curve of a PNG: \"clamp\", \"reinhard\" or \"aces\".")
      .def("__repr__", [](const Scene& s) {
        return "<lumen_cpp.Scene " + s.source + ": " + std::to_string(s.objects.size()) + " objects, " +
               std::to_string(s.lights.size()) + " lights, " + std::to_string(s.render.width) + "x" +
               std::to_string(s.render.height) + ">";
      });

  m.def("load_scene_file", [](const std::string& path) { return std::make_shared<Scene>(lumen::load_scene_file(path)); },
        py::arg("path"),
        "Load and validate a scene file (.json, .gltf, .glb).\n\n"
        "path: the file; the relative paths inside it resolve against its folder.\n"
        "Raises ValueError naming the file and the JSON path of a bad value.");
  m.def("load_scene_dict", [](const py::dict& d, const std::string& base_dir) {
          return std::make_shared<Scene>(load_dict(d, base_dir));
        },
        py::arg("scene"), py::arg("base_dir"),
        "Load and validate a scene given as a dict, in the format of a JSON scene.\n\n"
        "scene: the dict; a mesh object may hold numpy arrays (vertices (N, 3), indices (M, 3),\n"
        "  normals (N, 3), uvs (N, 2)).\n"
        "base_dir: the folder that relative file paths in the dict resolve against.");
  m.def("render", &render, py::arg("scene"), py::kw_only(), py::arg("width") = py::none(),
        py::arg("height") = py::none(), py::arg("spp") = py::none(), py::arg("shading") = py::none(),
        py::arg("shadows") = py::none(), py::arg("threads") = py::none(), py::arg("seed") = py::none(),
        py::arg("spectral") = py::none(), py::arg("area_samples") = py::none(), py::arg("ray_packets") = py::none(),
        py::arg("progress") = py::none(), py::arg("report") = false,
        "Render a scene to a linear float32 (H, W, 3) array of radiance, row 0 at the top.\n\n"
        "scene: a loaded Scene.\n"
        "width, height: the image size in pixels; spp: samples per pixel; shading: \"flat\",\n"
        "  \"gouraud\" or \"phong\"; shadows: trace shadow rays; threads: 0 for all cores; seed: of\n"
        "  the sample patterns, 0 .. 2^53; spectral: wavelength bins, 0 for RGB; area_samples: points\n"
        "  per area light, 0 for each light's own; ray_packets: shadow rays in packets of 16.\n"
        "  Each replaces the scene's value for this render; None keeps it.\n"
        "progress: called with the fraction done (0 .. 1) about every 50 ms; a false return\n"
        "  cancels the render (RenderCancelled). Ctrl-C raises KeyboardInterrupt.\n"
        "report: also return a dict of the time per stage (ms), the counts and the memory kept\n"
        "  for the next frame (bytes).\n"
        "The GIL is released while rendering; the array owns the renderer's buffer (no copy).");
  m.def("brdf", &brdf, py::arg("material"), py::arg("wi"), py::arg("wo"), py::arg("n"),
        py::arg("tangent") = py::none(), py::arg("spectral") = 0,
        "The BRDF f(wi, wo) of a material, in 1/sr, linear RGB: an (N, 3) float32 array.\n\n"
        "material: a material as in a scene's \"materials\" ({\"model\": ..., ...}).\n"
        "wi, wo, n: (N, 3) arrays of unit directions: wi toward the light, wo toward the eye, n the\n"
        "  surface normal.\n"
        "tangent: (N, 3) tangents for the anisotropic model (ward), or None.\n"
        "spectral: wavelength bins, 0 for RGB (except the materials that need wavelengths).");
  m.def("check_output_path", &lumen::check_output_path, py::arg("path"),
        "Raise before a render if an image cannot be written there: ValueError for an unknown\n"
        "extension, ImageWriteError for a missing folder.\n\n"
        "path: the image to write (.png, .npy or .exr).");
  m.def("save_image", &save, py::arg("image"), py::arg("path"), py::arg("exposure") = 0.0,
        py::arg("tonemap") = "clamp",
        "Write an (H, W, 3) linear image; the extension of path chooses the format.\n\n"
        "image: the linear RGB values, (H, W, 3).\n"
        "path: .png (8-bit sRGB), .npy or .exr (float32, the linear values unchanged).\n"
        "exposure: PNG only, in stops: the values are multiplied by 2^exposure, |exposure| <= 64.\n"
        "tonemap: PNG only, the tone curve after the exposure: \"clamp\", \"reinhard\" or \"aces\".\n"
        "A failed write raises ImageWriteError (an OSError); the file appears only once complete.");
  m.def(
      "replay_shadow_rays",
      [](const Scene& scene, int repeats) {
        lumen::ShadowRayRate r;
        {
          py::gil_scoped_release release;
          r = lumen::replay_shadow_rays(scene, repeats);
        }
        py::dict d;
        d["rays"] = r.rays;
        d["seconds"] = r.seconds;
        d["threads"] = r.threads;
        return d;
      },
      py::arg("scene"), py::arg("repeats") = 3,
      "Embree's own rate on a frame's shadow rays: renders the scene once recording every shadow ray,\n"
      "then traces those rays alone again (rtcOccluded16, 16 consecutive rays per packet) on the\n"
      "render's threads.\n\n"
      "scene: a loaded Scene, rendered with its own settings.\n"
      "repeats: how many times the recorded rays are traced again; the fastest counts.\n"
      "Returns {rays, seconds (wall clock, the fastest of `repeats`), threads}.");
  m.def("encode_png", &encode_png, py::arg("image"), py::arg("exposure") = 0.0, py::arg("tonemap") = "clamp",
        "The bytes of the PNG that save_image writes for an (H, W, 3) linear image.\n\n"
        "image: the linear RGB values, (H, W, 3).\n"
        "exposure: in stops: the values are multiplied by 2^exposure, |exposure| <= 64.\n"
        "tonemap: the tone curve after the exposure: \"clamp\", \"reinhard\" or \"aces\".");
}
