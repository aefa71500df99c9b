#include "texture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include <stb_image.h>

#include "errors.h"

namespace lumen {

static float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

Texture make_texture(int width, int height, const unsigned char* rgb8, bool srgb) {
  float table[256];
  for (int i = 0; i < 256; ++i) table[i] = srgb ? srgb_to_linear(float(i) / 255.0f) : float(i) / 255.0f;
  Texture t;
  Texture::Level base{width, height, std::vector<rgb>(size_t(width) * size_t(height))};
  for (size_t i = 0; i < base.texels.size(); ++i)
    base.texels[i] = rgb(table[rgb8[3 * i]], table[rgb8[3 * i + 1]], table[rgb8[3 * i + 2]]);
  t.levels.push_back(std::move(base));
  // The pyramid: each level half the size (rounded down) of the one below, each texel the mean
  // over the area it covers there (a box filter; on odd sides a texel covers 1.5 texels, so none
  // of the image is dropped and every level keeps the image's mean).
  while (t.levels.back().width > 1 || t.levels.back().height > 1) {
    const Texture::Level& src = t.levels.back();
    const int w = std::max(1, src.width / 2), h = std::max(1, src.height / 2);
    Texture::Level dst{w, h, std::vector<rgb>(size_t(w) * size_t(h), rgb(0.0f))};
    auto weights = [](int n_src, int n_dst) {  // [dst][src] coverage of each source texel
      std::vector<std::vector<std::pair<int, float>>> out(static_cast<size_t>(n_dst));
      const double r = double(n_src) / n_dst;
      for (int d = 0; d < n_dst; ++d)
        for (int s = int(std::floor(d * r)); s < std::min(n_src, int(std::ceil((d + 1) * r))); ++s) {
          double overlap = std::min(double(s + 1), (d + 1) * r) - std::max(double(s), d * r);
          if (overlap > 0.0) out[size_t(d)].push_back({s, float(overlap / r)});
        }
      return out;
    };
    const auto wx = weights(src.width, w), wy = weights(src.height, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        rgb sum(0.0f);
        for (auto [sy, ay] : wy[size_t(y)])
          for (auto [sx, ax] : wx[size_t(x)]) sum += (ax * ay) * src.texels[size_t(sy) * size_t(src.width) + size_t(sx)];
        dst.texels[size_t(y) * size_t(w) + size_t(x)] = sum;
      }
    t.levels.push_back(std::move(dst));
  }
  return t;
}

std::shared_ptr<Texture> load_texture(const std::string& path, const std::string& where, bool srgb) {
  std::error_code ec;  // (a regular file first: opening a FIFO would wait for a writer)
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw SceneError(where + ": \"" + path + "\" is not a regular file");
  if (!std::ifstream(path).good()) throw SceneError(where + ": cannot open the texture \"" + path + "\"");
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decode_texture(bytes, path, where, srgb);
}

std::shared_ptr<Texture> decode_texture(const std::vector<unsigned char>& bytes, const std::string& name,
                                        const std::string& where, bool srgb) {
  {  // PNG or JPEG by their signatures (stb would also take other formats, whatever the name)
    unsigned char magic[8] = {0};
    std::copy_n(bytes.begin(), std::min<size_t>(8, bytes.size()), magic);
    const bool png = magic[0] == 0x89 && magic[1] == 'P' && magic[2] == 'N' && magic[3] == 'G';
    const bool jpeg = magic[0] == 0xFF && magic[1] == 0xD8 && magic[2] == 0xFF;
    if (!png && !jpeg)
      throw SceneError(where + ": \"" + name + "\" does not decode as an image: not a PNG or JPEG file");
  }
  if (bytes.size() > size_t(std::numeric_limits<int>::max()))
    throw SceneError(where + ": \"" + name + "\" is larger than 2 GB");
  const int size = int(bytes.size());
  int w = 0, h = 0, n = 0;
  if (!stbi_info_from_memory(bytes.data(), size, &w, &h, &n))
    throw SceneError(where + ": \"" + name + "\" does not decode as an image: " +
                     (stbi_failure_reason() ? stbi_failure_reason() : "unknown"));
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
    throw SceneError(where + ": \"" + name + "\": image size " + std::to_string(w) + "x" + std::to_string(h) +
                     " out of range (each side 1 to 16384)");
  unsigned char* data = stbi_load_from_memory(bytes.data(), size, &w, &h, &n, 3);
  if (!data) {
    const char* why = stbi_failure_reason();
    throw SceneError(where + ": \"" + name + "\" does not decode as an image (PNG or JPEG): " + (why ? why : "unknown"));
  }
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384) {
    stbi_image_free(data);
    throw SceneError(where + ": \"" + name + "\": image size " + std::to_string(w) + "x" + std::to_string(h) + " out of range");
  }
  auto t = std::make_shared<Texture>(make_texture(w, h, data, srgb));
  stbi_image_free(data);
  return t;
}

rgb Texture::bilinear(const Level& level, vec2 uv) const {
  // Reduce the UVs first so that uv·size cannot overflow: one period for repeat, [-1, 2] for clamp.
  if (wrap == Wrap::repeat) uv -= glm::floor(uv);
  else uv = glm::clamp(uv, vec2(-1.0f), vec2(2.0f));
  // Texel centres at (i + 0.5)/width; v = 0 is the bottom row of the image.
  float x = uv.x * float(level.width) - 0.5f, y = (1.0f - uv.y) * float(level.height) - 0.5f;
  float fx = std::floor(x), fy = std::floor(y);
  float tx = x - fx, ty = y - fy;
  auto texel = [&](int i, int j) {
    if (wrap == Wrap::repeat) {
      i %= level.width;
      j %= level.height;
      if (i < 0) i += level.width;
      if (j < 0) j += level.height;
    } else {
      i = std::clamp(i, 0, level.width - 1);
      j = std::clamp(j, 0, level.height - 1);
    }
    return level.texels[size_t(j) * size_t(level.width) + size_t(i)];
  };
  // Keep the indices in int range for huge UVs (repeat is periodic anyway).
  auto wrap_index = [&](float v, int n) {
    return wrap == Wrap::repeat ? int(std::fmod(double(v), double(n))) : int(std::clamp(v, -1.0f, float(n)));
  };
  int i = wrap_index(fx, level.width), j = wrap_index(fy, level.height);
  return (1 - ty) * ((1 - tx) * texel(i, j) + tx * texel(i + 1, j)) + ty * ((1 - tx) * texel(i, j + 1) + tx * texel(i + 1, j + 1));
}

rgb Texture::sample(vec2 uv, float texels_per_sample) const {
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) return scale * levels[0].texels[0];
  if (filter == Filter::nearest) {
    const Level& l = levels[0];
    float u = wrap == Wrap::repeat ? uv.x - std::floor(uv.x) : std::clamp(uv.x, 0.0f, 1.0f);
    float v = wrap == Wrap::repeat ? uv.y - std::floor(uv.y) : std::clamp(uv.y, 0.0f, 1.0f);
    int i = std::min(l.width - 1, int(u * float(l.width))), j = std::min(l.height - 1, int((1.0f - v) * float(l.height)));
    return scale * l.texels[size_t(j) * size_t(l.width) + size_t(i)];
  }
  if (filter == Filter::bilinear || levels.size() == 1) return scale * bilinear(levels[0], uv);
  // log2 of the footprint; +inf (an edge-on surface) takes the coarsest level, NaN the finest.
  float lambda = texels_per_sample > 1.0f ? std::log2(texels_per_sample) : 0.0f;
  lambda = std::min(lambda, float(levels.size() - 1));
  int l0 = int(std::floor(lambda));
  int l1 = std::min(l0 + 1, int(levels.size()) - 1);
  float t = lambda - float(l0);
  return scale * ((1.0f - t) * bilinear(levels[size_t(l0)], uv) + t * bilinear(levels[size_t(l1)], uv));
}

}  // namespace lumen
