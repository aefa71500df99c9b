// Writing images, the format chosen by the extension (case-insensitive):
//   PNG: 8-bit sRGB, through stb_image_write (Debian's libstb-dev): each value tone-mapped
//        (tone_map.h: exposure, then clamp, Reinhard or ACES), then the IEC 61966-2-1 transfer
//        curve, rounded. The defaults (clamp, exposure 0) clamp to [0, 1].
//   NPY: the linear float32 (H, W, 3) array, as numpy.save writes it.
//   EXR: the linear float32 R, G, B channels (OpenEXR, Debian's libopenexr-dev), scanlines, ZIP
//        compression (lossless), with the chromaticities of linear sRGB (Rec. 709, D65).
// The linear formats ignore the tone mapping. The file appears only when complete (written
// beside it, then renamed); any failure is an ImageWriteError (errors.h) naming the path and the
// reason.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "renderer.h"
#include "tone_map.h"

namespace lumen {

enum class ImageFormat { png, npy, exr };
// The format of `path` by its extension; std::invalid_argument naming the path if unknown.
ImageFormat image_format(const std::string& path);
// Checks before a long render that `path` has a known extension and an existing folder.
void check_output_path(const std::string& path);

void save_image(const Image& image, const std::string& path, const ToneMapping& png = {});
void save_png(const Image& image, const std::string& path, const ToneMapping& t = {});
void save_npy(const Image& image, const std::string& path);
void save_exr(const Image& image, const std::string& path);

// The bytes of the PNG file save_png writes (for a notebook's inline image).
std::vector<uint8_t> encode_png(const Image& image, const ToneMapping& t = {});
// The sRGB transfer curve on [0, 1] and 8 bits; NaN and x ≤ 0 → 0, x ≥ 1 → 255.
uint8_t linear_to_srgb8(float linear);

}  // namespace lumen
