// Image output (image_io.h): the sRGB transfer curve, the NPY layout, PNG contents (tone-mapped
// too), EXR floats read back bit for bit through OpenEXR, and failures that leave no file behind.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfChromaticities.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStandardAttributes.h>
#include <stb/stb_image.h>  // Debian's libstb (already linked through lumen_core)
#include <unistd.h>

#include "lumen/errors.h"
#include "lumen/image_io.h"

using namespace lumen;
namespace fs = std::filesystem;

namespace {

class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lumen_image_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  // Files in the folder (to see that nothing, not even a temporary, was left behind).
  std::vector<std::string> listing() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_;
};

Image test_image(int w, int h) {
  Image img;
  img.width = w;
  img.height = h;
  for (int i = 0; i < w * h * 3; ++i) img.pixels.push_back(float(i) * 0.37f - 1.0f);
  return img;
}

std::vector<unsigned char> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

double srgb_reference(double c) {
  if (c <= 0.0031308) return 12.92 * c;
  return 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

}  // namespace

TEST(ImageIoSrgb, KeyValues) {
  EXPECT_EQ(linear_to_srgb8(0.0f), 0);
  EXPECT_EQ(linear_to_srgb8(1.0f), 255);
  EXPECT_EQ(linear_to_srgb8(0.0031308f), 10);  // 12.92 · 0.0031308 · 255 = 10.31
  EXPECT_EQ(linear_to_srgb8(0.5f), 188);       // (1.055 · 0.5^(1/2.4) - 0.055) · 255 = 187.52
  EXPECT_EQ(linear_to_srgb8(0.18f), 118);      // 117.65
  EXPECT_EQ(linear_to_srgb8(0.001f), 3);       // linear segment: 3.29
  EXPECT_EQ(linear_to_srgb8(2.0f), 255);
  EXPECT_EQ(linear_to_srgb8(1e30f), 255);
  EXPECT_EQ(linear_to_srgb8(std::numeric_limits<float>::infinity()), 255);
  EXPECT_EQ(linear_to_srgb8(-0.5f), 0);
  EXPECT_EQ(linear_to_srgb8(-0.0f), 0);
  EXPECT_EQ(linear_to_srgb8(-std::numeric_limits<float>::infinity()), 0);
  EXPECT_EQ(linear_to_srgb8(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(linear_to_srgb8(-std::numeric_limits<float>::quiet_NaN()), 0);
}

TEST(ImageIoSrgb, MatchesTheCurveAndIsMonotone) {
  int last = 0;
  for (int i = 0; i <= 100000; ++i) {
    float c = float(i) / 100000.0f;
    int v = linear_to_srgb8(c);
    ASSERT_GE(v, last) << c;
    ASSERT_LE(std::abs(v - int(std::lround(srgb_reference(c) * 255.0))), 1) << c;
    last = v;
  }
  EXPECT_EQ(last, 255);
  // Continuous at the junction of the two pieces.
  EXPECT_NEAR(srgb_reference(0.0031308), 12.92 * 0.0031308, 1e-6);
}

TEST_F(ImageIo, NpyHeaderAndData) {
  for (auto [w, h] : {std::pair{3, 2}, std::pair{17, 5}, std::pair{1, 1}, std::pair{640, 480}}) {
    Image img = test_image(w, h);
    fs::path p = dir_ / "out.npy";
    save_npy(img, p.string());
    std::vector<unsigned char> b = read_all(p);
    ASSERT_GE(b.size(), 10u);
    EXPECT_EQ(std::memcmp(b.data(), "\x93NUMPY", 6), 0);
    EXPECT_EQ(b[6], 1);  // format version 1.0
    EXPECT_EQ(b[7], 0);
    const size_t hlen = size_t(b[8]) | (size_t(b[9]) << 8);
    EXPECT_EQ((10 + hlen) % 64, 0u) << "header length " << hlen;
    ASSERT_GE(b.size(), 10 + hlen);
    std::string header(b.begin() + 10, b.begin() + 10 + long(hlen));
    EXPECT_EQ(header.back(), '\n');
    EXPECT_NE(header.find("'descr': '<f4'"), std::string::npos) << header;
    EXPECT_NE(header.find("'fortran_order': False"), std::string::npos) << header;
    const std::string shape = "'shape': (" + std::to_string(h) + ", " + std::to_string(w) + ", 3)";
    EXPECT_NE(header.find(shape), std::string::npos) << header;
    EXPECT_EQ(header.front(), '{');
    ASSERT_EQ(b.size() - 10 - hlen, img.pixels.size() * sizeof(float));
    EXPECT_EQ(std::memcmp(b.data() + 10 + hlen, img.pixels.data(), img.pixels.size() * sizeof(float)), 0);
    EXPECT_EQ(listing(), std::vector<std::string>{"out.npy"});
  }
}

// numpy itself reads the file back (skipped when python3 with numpy is not installed).
TEST_F(ImageIo, NpyLoadsInNumpy) {
  if (std::system("python3 -c 'import numpy' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no python3 with numpy";
  Image img = test_image(5, 4);
  fs::path p = dir_ / "np.npy";
  save_image(img, p.string());
  const std::string script =
      "import numpy as np, sys; a = np.load(sys.argv[1]); "
      "assert a.shape == (4, 5, 3) and a.dtype == np.float32, (a.shape, a.dtype); "
      "e = (np.arange(60, dtype=np.float32) * np.float32(0.37) - np.float32(1)).reshape(4, 5, 3); "
      "assert np.array_equal(a, e), (a, e)";
  const std::string cmd = "python3 -c \"" + script + "\" " + p.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
}

TEST_F(ImageIo, PngContents) {
  Image img;
  img.width = 4;
  img.height = 3;
  const float values[] = {0.0f, 0.5f, 1.0f, 0.0031308f, -1.0f, 7.0f, 0.18f, 0.001f};
  for (int i = 0; i < 4 * 3 * 3; ++i) img.pixels.push_back(values[i % 8]);
  fs::path p = dir_ / "out.png";
  save_png(img, p.string());
  std::vector<unsigned char> b = read_all(p);
  ASSERT_GE(b.size(), 24u);
  EXPECT_EQ(std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8), 0);
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load_from_memory(b.data(), int(b.size()), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 4);
  EXPECT_EQ(h, 3);
  EXPECT_EQ(n, 3);
  for (int i = 0; i < 4 * 3 * 3; ++i) EXPECT_EQ(px[i], linear_to_srgb8(values[i % 8])) << i;
  EXPECT_EQ(px[1], 188);  // row 0 at the top: the first pixel's green
  stbi_image_free(px);
  EXPECT_EQ(listing(), std::vector<std::string>{"out.png"});
}

TEST_F(ImageIo, ExtensionChoosesTheFormat) {
  Image img = test_image(2, 2);
  save_image(img, (dir_ / "a.png").string());
  save_image(img, (dir_ / "b.NPY").string());
  save_image(img, (dir_ / "c.PnG").string());
  save_image(img, (dir_ / "d.EXR").string());
  EXPECT_EQ(read_all(dir_ / "a.png")[1], 'P');
  EXPECT_EQ(read_all(dir_ / "b.NPY")[1], 'N');
  EXPECT_EQ(read_all(dir_ / "c.PnG")[1], 'P');
  const std::vector<unsigned char> exr_magic{0x76, 0x2f, 0x31, 0x01};  // OpenEXR's 20000630, little-endian
  const std::vector<unsigned char> exr = read_all(dir_ / "d.EXR");
  ASSERT_GE(exr.size(), 4u);
  EXPECT_EQ(std::vector<unsigned char>(exr.begin(), exr.begin() + 4), exr_magic);
  EXPECT_EQ(image_format("x.Exr"), ImageFormat::exr);
  EXPECT_EQ(image_format("dir.png/x.npy"), ImageFormat::npy);
}

// The EXR holds the floats exactly: 0, values > 1, tiny and huge ones, negatives, ±inf and NaN,
// as FLOAT R, G, B channels, row 0 at the top, with the sRGB chromaticities.
TEST_F(ImageIo, ExrRoundTripsTheFloatsExactly) {
  Image img;
  img.width = 7;
  img.height = 3;
  const float special[] = {0.0f, 1.0f, 1.5f, 23.0f, 1e-30f, 3e38f, -0.25f, 1e-40f,
                           std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()};
  for (int i = 0; i < 7 * 3 * 3; ++i) img.pixels.push_back(i < 10 ? special[i] : float(i) * 0.37f);
  const fs::path p = dir_ / "out.exr";
  save_exr(img, p.string());
  EXPECT_EQ(listing(), std::vector<std::string>{"out.exr"});

  Imf::InputFile in(p.string().c_str());
  const Imath::Box2i dw = in.header().dataWindow();
  ASSERT_EQ(dw.min.x, 0);
  ASSERT_EQ(dw.min.y, 0);
  ASSERT_EQ(dw.max.x, 6);
  ASSERT_EQ(dw.max.y, 2);
  const char* names[3] = {"R", "G", "B"};
  int channels = 0;
  for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it, ++channels)
    EXPECT_EQ(it.channel().type, Imf::FLOAT) << it.name();
  EXPECT_EQ(channels, 3);
  ASSERT_TRUE(Imf::hasChromaticities(in.header()));
  EXPECT_EQ(Imf::chromaticities(in.header()).white, Imath::V2f(0.3127f, 0.3290f));  // D65
  EXPECT_EQ(Imf::chromaticities(in.header()).red, Imath::V2f(0.64f, 0.33f));       // Rec. 709
  std::vector<float> back(img.pixels.size(), -7.0f);
  Imf::FrameBuffer frame;
  for (int c = 0; c < 3; ++c)
    frame.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(back.data() + c), 3 * sizeof(float),
                                      3 * sizeof(float) * 7));
  in.setFrameBuffer(frame);
  in.readPixels(0, 2);
  EXPECT_EQ(std::memcmp(back.data(), img.pixels.data(), back.size() * sizeof(float)), 0);
  EXPECT_EQ(back[3], 23.0f);
  EXPECT_EQ(back[5], 3e38f);
  EXPECT_TRUE(std::isnan(back[9]));
  EXPECT_EQ(back[7 * 3 * 3 - 1], 62.0f * 0.37f);  // the last pixel's blue, at the bottom right
}

// The PNG bytes in memory are the file's, and the tone curve reaches the pixels: 0.5 on the
// display scale is 188 (see KeyValues).
TEST_F(ImageIo, PngToneMapping) {
  Image img;
  img.width = 3;
  img.height = 1;
  img.pixels = {1.0f, 0.125f, 0.0f, 3.0f, 1e30f, std::numeric_limits<float>::quiet_NaN(), 0.5f, 0.18f, 7.0f};
  struct Case { ToneMapping t; std::vector<int> expected; };
  const Case cases[] = {
      {{}, {255, 99, 0, 255, 255, 0, 188, 118, 255}},
      {{0.0, ToneCurve::reinhard}, {188, 94, 0, 225, 255, 0, 156, 109, 240}},  // 1 → 1/2, 3 → 3/4
      {{2.0, ToneCurve::clamp}, {255, 188, 0, 255, 255, 0, 255, 221, 255}},    // 0.125 · 4 = 1/2
      {{-1.0, ToneCurve::clamp}, {188, 71, 0, 255, 255, 0, 137, 85, 255}},     // 1 / 2 = 1/2
      {{0.0, ToneCurve::aces}, {232, 115, 0, 250, 255, 0, 206, 141, 255}},     // 1 → 0.8038
  };
  for (const Case& c : cases) {
    const fs::path p = dir_ / "tm.png";
    save_png(img, p.string(), c.t);
    const std::vector<unsigned char> file = read_all(p);
    const std::vector<uint8_t> memory = encode_png(img, c.t);
    EXPECT_EQ(std::vector<uint8_t>(file.begin(), file.end()), memory);
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load_from_memory(memory.data(), int(memory.size()), &w, &h, &n, 3);
    ASSERT_NE(px, nullptr);
    ASSERT_EQ(w * h, 3);
    for (int i = 0; i < 9; ++i) {
      EXPECT_EQ(px[i], linear_to_srgb8(tone_map(img.pixels[i], c.t))) << tone_curve_name(c.t.curve) << " " << i;
      EXPECT_EQ(px[i], c.expected[i]) << tone_curve_name(c.t.curve) << " exposure " << c.t.exposure << " " << i;
    }
    stbi_image_free(px);
  }
}

TEST_F(ImageIo, MissingFolderThrowsAndLeavesNoFile) {
  Image img = test_image(2, 2);
  const fs::path missing = dir_ / "no" / "such" / "folder";
  for (const char* name : {"x.png", "x.npy", "x.exr"}) {
    const fs::path p = missing / name;
    try {
      if (p.extension() == ".png") save_png(img, p.string());
      else if (p.extension() == ".npy") save_npy(img, p.string());
      else save_exr(img, p.string());
      ADD_FAILURE() << "no error for " << p;
    } catch (const ImageWriteError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(p));
    EXPECT_FALSE(fs::exists(dir_ / "no")) << "the folder was created";
  }
  EXPECT_THROW(save_image(img, (missing / "y.png").string()), ImageWriteError);
  EXPECT_TRUE(listing().empty());
}

TEST_F(ImageIo, UnknownExtensionThrowsAndLeavesNoFile) {
  Image img = test_image(2, 2);
  for (const char* name : {"x.bmp", "x.tif", "x", "x.png.txt", "x.exr.gz"}) {
    try {
      save_image(img, (dir_ / name).string());
      ADD_FAILURE() << "no error for " << name;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(listing().empty());
}

// The target exists as a folder: the final rename fails; an ImageWriteError, the temporary is
// removed and the folder stays.
TEST_F(ImageIo, RenameFailureLeavesNoTemporary) {
  Image img = test_image(2, 2);
  fs::create_directory(dir_ / "taken.png");
  fs::create_directory(dir_ / "taken.png" / "inside");  // a non-empty folder cannot be replaced
  EXPECT_THROW(save_png(img, (dir_ / "taken.png").string()), ImageWriteError);
  EXPECT_EQ(listing(), std::vector<std::string>{"taken.png"});
  fs::create_directories(dir_ / "taken.exr" / "inside");
  EXPECT_THROW(save_exr(img, (dir_ / "taken.exr").string()), ImageWriteError);
  EXPECT_EQ(listing(), (std::vector<std::string>{"taken.exr", "taken.png"}));
  EXPECT_TRUE(fs::is_directory(dir_ / "taken.png" / "inside"));
}

// Overwriting an existing file replaces it whole.
TEST_F(ImageIo, OverwriteReplaces) {
  save_npy(test_image(8, 8), (dir_ / "o.npy").string());
  const auto big = fs::file_size(dir_ / "o.npy");
  save_npy(test_image(2, 1), (dir_ / "o.npy").string());
  EXPECT_LT(fs::file_size(dir_ / "o.npy"), big);
  EXPECT_EQ(fs::file_size(dir_ / "o.npy"), 128u + 2 * 1 * 3 * 4);
  EXPECT_EQ(listing(), std::vector<std::string>{"o.npy"});
}
