// Image textures for material colours (kd, ks): PNG or JPEG through stb_image (Debian's
// libstb-dev), decoded from sRGB to linear, with a mip-map pyramid (2x2 box filter per level,
// L. Williams, "Pyramidal parametrics", SIGGRAPH 1983) and nearest, bilinear or trilinear lookups;
// wrap modes repeat and clamp. UV (0, 0) is the image's bottom-left corner (OBJ's convention).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "types.h"

namespace lumen {

struct Texture {
  enum class Wrap { repeat, clamp };
  enum class Filter { nearest, bilinear, trilinear };
  struct Level {
    int width, height;
    std::vector<rgb> texels;  // row 0 at the top
  };
  std::vector<Level> levels;  // levels[0] is the image
  Wrap wrap = Wrap::repeat;
  Filter filter = Filter::trilinear;
  rgb scale{1.0f};

  // The colour at uv, for a footprint of `texels_per_sample` level-0 texels (the larger side
  // of the sample's footprint in texture space): it chooses the mip level, log2 of it.
  rgb sample(vec2 uv, float texels_per_sample) const;
  rgb bilinear(const Level& level, vec2 uv) const;
};

// From an 8-bit image in memory (rows from the top), decoded as sRGB or as linear values.
Texture make_texture(int width, int height, const unsigned char* rgb8, bool srgb);
// Throws SceneError naming `where` when the file is missing or does not decode.
std::shared_ptr<Texture> load_texture(const std::string& path, const std::string& where, bool srgb);
// From an encoded PNG or JPEG in memory; `name` says where the bytes come from, in messages.
std::shared_ptr<Texture> decode_texture(const std::vector<unsigned char>& bytes, const std::string& name,
                                        const std::string& where, bool srgb);

// Encoded images handed over beside a scene document (those embedded in a glTF file), referenced
// from a texture as {"$image": index} in place of a file name.
struct EncodedImage {
  std::string name;                  // for messages: "x.glb: images[0]"
  std::vector<unsigned char> bytes;  // PNG or JPEG
};
using ImageTable = std::vector<EncodedImage>;

}  // namespace lumen
