#include "image_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>
#include <utility>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <stb_image_write.h>

#include "errors.h"

namespace lumen {
namespace fs = std::filesystem;

uint8_t linear_to_srgb8(float c) {
  if (!(c > 0.0f)) return 0;  // also NaN
  if (c >= 1.0f) return 255;
  float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
  return uint8_t(std::lround(s * 255.0f));
}

ImageFormat image_format(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".png") return ImageFormat::png;
  if (ext == ".npy") return ImageFormat::npy;
  if (ext == ".exr") return ImageFormat::exr;
  throw std::invalid_argument("cannot write \"" + path + "\": unknown image format \"" + ext +
                              "\" (use .png, .npy or .exr)");
}

// Writes through `write(tmp_path)`, then renames onto `path`, so a failed write leaves no file.
// `write` returns false (errno says why) or throws.
template <class Write>
static void write_atomically(const std::string& path, Write&& write) {
  fs::path target(path);
  fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  if (!fs::is_directory(dir))
    throw ImageWriteError("cannot write \"" + path + "\": folder \"" + dir.string() + "\" does not exist");
  fs::path tmp = dir / ("." + target.filename().string() + ".part");
  errno = 0;
  std::string why;
  try {
    if (!write(tmp.string())) why = errno ? std::strerror(errno) : "write failed";
  } catch (const std::exception& e) {
    why = e.what();
  }
  std::error_code ec;
  if (!why.empty()) {
    fs::remove(tmp, ec);
    throw ImageWriteError("cannot write \"" + path + "\": " + why);
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw ImageWriteError("cannot write \"" + path + "\": " + ec.message());
  }
}

// Writes the byte ranges one after the other to a new file; false (errno says why) on failure.
static bool write_file(const std::string& path, std::initializer_list<std::pair<const void*, size_t>> parts) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  bool ok = true;
  for (auto [data, size] : parts) ok = ok && std::fwrite(data, 1, size, f) == size;
  return (std::fclose(f) == 0) && ok;
}

std::vector<uint8_t> encode_png(const Image& image, const ToneMapping& t) {
  std::vector<uint8_t> srgb(image.pixels.size());
  for (size_t i = 0; i < srgb.size(); ++i) srgb[i] = linear_to_srgb8(tone_map(image.pixels[i], t));
  std::vector<uint8_t> png;
  auto append = [](void* out, void* data, int size) {
    auto& bytes = *static_cast<std::vector<uint8_t>*>(out);
    bytes.insert(bytes.end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  if (!stbi_write_png_to_func(append, &png, image.width, image.height, 3, srgb.data(), image.width * 3))
    throw ImageWriteError("cannot encode a " + std::to_string(image.width) + "x" +
                          std::to_string(image.height) + " PNG");
  return png;
}

void save_png(const Image& image, const std::string& path, const ToneMapping& t) {
  std::vector<uint8_t> png = encode_png(image, t);
  write_atomically(path, [&](const std::string& tmp) { return write_file(tmp, {{png.data(), png.size()}}); });
}

void save_npy(const Image& image, const std::string& path) {
  // NPY format 1.0: magic, version, little-endian header length, a Python dict literal padded
  // with spaces to a multiple of 64 bytes and ended by '\n', then the raw data.
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" +
                       std::to_string(image.height) + ", " + std::to_string(image.width) + ", 3), }";
  size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  const char magic[8] = {'\x93', 'N', 'U', 'M', 'P', 'Y', 1, 0};
  const uint8_t length_le[2] = {uint8_t(header.size() & 0xff), uint8_t(header.size() >> 8)};
  write_atomically(path, [&](const std::string& tmp) {
    return write_file(tmp, {{magic, 8}, {length_le, 2}, {header.data(), header.size()},
                            {image.pixels.data(), image.pixels.size() * sizeof(float)}});
  });
}

void save_exr(const Image& image, const std::string& path) {
  Imf::Header header(image.width, image.height);  // data window (0, 0)–(w−1, h−1), row 0 at the top
  header.compression() = Imf::ZIP_COMPRESSION;
  Imf::addChromaticities(header, Imf::Chromaticities());  // its defaults: Rec. 709 primaries, D65
  Imf::FrameBuffer frame;
  const size_t x_stride = 3 * sizeof(float), y_stride = x_stride * size_t(image.width);
  char* base = reinterpret_cast<char*>(const_cast<float*>(image.pixels.data()));  // only read
  const char* names[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
    frame.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), x_stride, y_stride));
  }
  write_atomically(path, [&](const std::string& tmp) {
    Imf::OutputFile file(tmp.c_str(), header);  // OpenEXR reports failures as exceptions
    file.setFrameBuffer(frame);
    file.writePixels(image.height);
    return true;
  });
}

void check_output_path(const std::string& path) {
  image_format(path);
  fs::path dir = fs::path(path).parent_path();
  if (!dir.empty() && !fs::is_directory(dir))
    throw ImageWriteError("cannot write \"" + path + "\": folder \"" + dir.string() + "\" does not exist");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw ImageWriteError("cannot write \"" + path + "\": it is a folder");
}

void save_image(const Image& image, const std::string& path, const ToneMapping& png) {
  check_output_path(path);
  switch (image_format(path)) {
    case ImageFormat::png: return save_png(image, path, png);
    case ImageFormat::npy: return save_npy(image, path);
    case ImageFormat::exr: return save_exr(image, path);
  }
}

}  // namespace lumen
